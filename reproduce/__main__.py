"""``python -m reproduce --out DIR``: write DIR/paper.md and DIR/figures/*.png."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from reproduce.report import write_report


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m reproduce", description=__doc__)
    parser.add_argument("--out", type=Path, default=Path("results"), help="output folder")
    args = parser.parse_args(argv)
    start = time.perf_counter()
    written = write_report(args.out)
    for path in written:
        print(path)
    print(f"{len(written)} files in {time.perf_counter() - start:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
