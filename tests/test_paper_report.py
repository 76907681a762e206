"""The paper-reproduction report (issue 9, item 7): one command writes the page and its
figures, with every table and figure of the paper it regenerates and the results it does
not reproduce."""
from __future__ import annotations

import pytest

from validation import paper


@pytest.mark.integration
@pytest.mark.slow
def test_one_command_writes_the_page_and_the_figures(tmp_path):
    assert paper.main(["--out", str(tmp_path)]) == 0
    page = (tmp_path / "paper.md").read_text(encoding="utf-8")
    for heading in ("Table 1", "Table 3", "Table 4", "Fig. 13", "Fig. 14", "Fig. 15",
                    "What this model does not reproduce"):
        assert f"## {heading}" in page
    for figure in ("table1_profiles.png", "fig13_stiffness.png", "fig14_slow_surge.png",
                   "fig15_wave_surge.png"):
        assert (tmp_path / figure).stat().st_size > 20_000
        assert f"({figure})" in page
    assert "without-nc" in page and page.count("xfail") >= 1
