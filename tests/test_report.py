"""Every figure is in the Snakemake report with a caption file."""

from __future__ import annotations

import re


def test_every_figure_has_a_caption(repo_root):
    captions = repo_root / "workflow" / "report"
    for n in range(1, 6):
        text = (captions / f"fig{n}.rst").read_text()
        assert len(text.split()) > 15, f"fig{n}.rst is too short to be a caption"
        assert not re.search(r"(?<!`)\|[^|`]+\|(?!`)", text), (
            f"fig{n}.rst: bare |...| is RST syntax"
        )
    common = (repo_root / "workflow" / "rules" / "common.smk").read_text()
    assert 'caption=f"../report/{name}.rst"' in common
