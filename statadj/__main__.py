"""``python -m statadj``: the same as the ``statadj`` console script."""

import sys

from statadj.cli import main

sys.exit(main())
