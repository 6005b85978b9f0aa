"""The layout check (sheared.figures.layout) and every figure held to it.

* known answers: small figures with one defect each, which the check must name, and their
  repaired versions, which it must pass;
* the real figures, drawn by their modules from the synthetic sweep of the test products;
* the real figures of a workflow run: with ``SHEARED_WORKFLOW_DIR`` set to a finished
  workflow's working directory (.ci/run sets it to the end-to-end run of the CI config), each
  ``results/figures/<fig>.png`` is drawn again from the inputs its metadata records.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from sheared.figures import FIGURES, build_figure, figure_module, redraw_from_metadata
from sheared.figures.fig4 import pn_fit_drawable
from sheared.figures.layout import format_problems, layout_problems
from sheared.figures.style import use_style

WORKFLOW_DIR = os.environ.get("SHEARED_WORKFLOW_DIR")


def _kinds(fig) -> list[str]:
    with use_style():
        return [p.kind for p in layout_problems(fig)]


@pytest.fixture
def plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    yield plt
    plt.close("all")


def test_overlapping_texts_are_caught(plt):
    fig, ax = plt.subplots()
    ax.set_xlabel("x")
    ax.text(0.5, 0.5, "first label", transform=ax.transAxes)
    ax.text(0.52, 0.5, "second label", transform=ax.transAxes)
    assert "text overlap" in _kinds(fig)
    ax.texts[1].set_position((0.5, 0.2))
    assert "text overlap" not in _kinds(fig)


def test_text_over_a_spine_or_outside_the_figure_is_caught(plt):
    fig, ax = plt.subplots()
    t = ax.text(0.95, 0.5, "a long note over the right spine", transform=ax.transAxes)
    assert "text over spine" in _kinds(fig)
    t.set_position((1.5, 0.5))  # beyond the figure's edge
    assert "text over spine" in _kinds(fig)
    t.set_position((0.05, 0.5))
    assert "text over spine" not in _kinds(fig)


def test_a_legend_or_note_on_data_is_caught(plt):
    fig, ax = plt.subplots()
    x = np.linspace(0.0, 1.0, 50)
    ax.plot(x, np.where(x < 0.5, 0.95, 0.5), "o-", label="data")  # along the top, then middle
    ax.set_ylim(0.0, 1.0)
    ax.legend(loc="upper left")
    ax.text(0.5, 0.5, "note", transform=ax.transAxes)
    kinds = _kinds(fig)
    assert "legend over data" in kinds and "text over data" in kinds
    ax.legend(loc="lower right")
    ax.texts[0].set_position((0.1, 0.2))
    kinds = _kinds(fig)
    assert "legend over data" not in kinds and "text over data" not in kinds


def test_a_log_axis_needs_two_labelled_ticks(plt):
    fig, ax = plt.subplots()
    ax.plot([2.0, 8.0], [2.0, 8.0], "o")
    ax.set_yscale("log")
    ax.set_ylim(1.5, 9.0)  # no power of ten in view: matplotlib labels nothing
    ax.yaxis.set_minor_formatter(plt.NullFormatter())
    assert "log ticks" in _kinds(fig)
    from sheared.figures.style import plain_log_ticks

    plain_log_ticks(ax)
    assert "log ticks" not in _kinds(fig)


def test_series_drawn_alike_are_caught(plt):
    fig, ax = plt.subplots()
    ax.plot([1, 2], [1, 2], "o", color="k", label="phi = 40%")
    b = ax.plot([1, 2], [2, 3], "o", color="k", label="phi = 50%")[0]
    assert "indistinguishable series" in _kinds(fig)
    b.set_marker("s")
    assert "indistinguishable series" not in _kinds(fig)


def test_every_panel_needs_its_letter(plt):
    fig, (a, b) = plt.subplots(1, 2)
    a.set_title("(a) first")
    b.set_title("second")
    assert "panel letter" in _kinds(fig)
    b.set_title("(b) second", loc="left")
    b.set_title("")
    assert "panel letter" not in _kinds(fig)


def test_pn_fit_is_drawn_only_on_enough_sizes():
    n = np.arange(2, 14)
    two_sizes = np.where(n <= 3, 5, 0)
    criteria = {"min_decades": 1.0, "min_sizes": 4}
    assert pn_fit_drawable(n, two_sizes, 2, criteria) == (
        "too few clusters to fit (10 clusters, sizes n = 2, 3)"
    )
    # twelve sizes, but 2..13 spans 0.81 of a decade
    assert pn_fit_drawable(n, np.ones_like(n), 2, criteria).startswith("too few clusters")
    wide = np.arange(2, 30)
    assert pn_fit_drawable(wide, np.ones_like(wide), 2, criteria) == ""
    # n_min comes from the fit: sizes below it do not count
    assert pn_fit_drawable(wide, np.ones_like(wide), 5, criteria).startswith("too few")


def _inputs(products, name):
    alias = {
        "experiments_oscillatory": "exp_oscillatory",
        "experiments_steady": "exp_steady",
        "oscillatory_table": "oscillatory",
        "steady_table": "steady",
        "rheology_fits": "rheology",
        "microstructure_table": "microstructure",
        "microstructure_fits": "micro_fits",
    }
    inputs = figure_module(name).INPUTS
    return {opt: products[alias.get(key, key)] for opt, key in inputs.items()}


@pytest.mark.parametrize("name", FIGURES)
def test_figures_pass_the_layout_check(products, name, plt):
    fig = build_figure(name, _inputs(products, name))
    with use_style():
        problems = layout_problems(fig)
    assert not problems, format_problems(name, problems)


def test_fig4_says_why_the_pn_fit_is_not_drawn(products, plt):
    fig = build_figure("fig4", _inputs(products, "fig4"), {"pn_fit": {"min_decades": 3.0}})
    texts = [ax.get_title(loc="left").replace("\n", " ") for ax in fig.axes]
    assert any("too few clusters to fit (" in t for t in texts), texts
    fig = build_figure("fig4", _inputs(products, "fig4"), {"pn_fit": {"min_decades": 0.5}})
    labels = [line.get_label() for ax in fig.axes for line in ax.get_lines()]
    assert any(label.startswith("$n^{-s}$, s = ") and "±" in label for label in labels)


@pytest.mark.skipif(not WORKFLOW_DIR, reason="needs SHEARED_WORKFLOW_DIR (a finished run)")
@pytest.mark.parametrize("name", FIGURES)
def test_workflow_figures_pass_the_layout_check(name, plt):
    png = Path(WORKFLOW_DIR) / "results" / "figures" / f"{name}.png"
    assert png.is_file(), f"{png}: not drawn by the workflow"
    _, fig = redraw_from_metadata(png, WORKFLOW_DIR)
    with use_style():
        problems = layout_problems(fig)
    assert not problems, format_problems(name, problems)
