"""statadj.io.render: the Markdown tables and figure files shared by every report."""

import pytest

from statadj.io.render import md_table, pyplot, save_figure


def test_md_table_header_rule_and_rows():
    lines = md_table(["solver", "µs", "ok"], [["e47", "1.0", "yes"]], align="lr")
    assert lines == ["| solver | µs | ok |", "|---|---:|---|", "| e47 | 1.0 | yes |"]


def test_md_table_default_is_left_aligned_and_takes_no_rows():
    assert md_table(["a", "b"], []) == ["| a | b |", "|---|---|"]


@pytest.mark.parametrize("align", ["lrr", "lx"])
def test_md_table_rejects_a_bad_align(align):
    with pytest.raises(ValueError, match="'l' or 'r'"):
        md_table(["a", "b"], [], align=align)


def test_md_table_rejects_a_row_of_the_wrong_width():
    with pytest.raises(ValueError, match="a row has 1 cells, the header 2"):
        md_table(["a", "b"], [["only"]])


def test_save_figure_writes_a_png_and_closes_the_figure(tmp_path):
    plt = pyplot()
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    path = save_figure(fig, tmp_path / "f.png", tight=True)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert fig.number not in plt.get_fignums()
