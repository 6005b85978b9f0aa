"""Figures 1-5 from small synthetic products: PDF + PNG with their metadata, one style."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from sheared.experiments import SYNTHETIC_LABEL
from sheared.figures import FIGURES, figure_module, make_figure
from sheared.figures.style import (
    STYLE,
    figure_metadata,
    read_figure_metadata,
    save_figure,
    use_style,
)


def _inputs(products, name):
    return {
        "fig1": {"oscillatory": products["exp_oscillatory"], "steady": products["exp_steady"]},
        "fig2": {
            "oscillatory": products["oscillatory"],
            "steady": products["steady"],
            "rheology": products["rheology"],
            "hamaker": products["hamaker"],
            "master_curve": products["master_curve"],
        },
        "fig3": {"budget": products["budget"]},
        "fig4": {
            "microstructure": products["microstructure"],
            "fits": products["micro_fits"],
            "snapshot": products["cluster_snapshot"],
        },
        "fig5": {"phase_diagram": products["phase_diagram"], "hamaker": products["hamaker"]},
        "fig6": {"run_length": products["run_length"]},
    }[name]


@pytest.mark.parametrize("name", FIGURES)
def test_figure_writes_pdf_and_png_with_metadata(products, tmp_path, name):
    inputs = _inputs(products, name)
    paths, _ = make_figure(name, inputs, tmp_path / name, rule=name, config_sha256="abc123", dpi=60)
    assert [p.name for p in paths] == [f"{name}.pdf", f"{name}.png"]
    pdf = paths[0]
    assert pdf.read_bytes().startswith(b"%PDF")
    # vector output: text stays text (embedded fonts), not a bitmap of the figure
    assert b"/Font" in pdf.read_bytes()
    for path in paths:
        meta = read_figure_metadata(path)
        assert meta["rule"] == name
        assert meta["config_sha256"] == "abc123"
        assert meta["inputs"] == [str(v) for v in inputs.values()]
    assert not list(tmp_path.glob("*.part")), "temporary files left behind"


def _texts(fig):
    return [t for ax in fig.axes for t in ax.findobj(lambda a: hasattr(a, "get_text"))]


@pytest.mark.parametrize("name", ["fig1", "fig2"])
def test_synthetic_data_are_labelled_on_the_figure(products, name):
    import matplotlib.pyplot as plt

    fig = figure_module(name).build(**_inputs(products, name))
    try:
        labels = [
            t.get_text().replace("\n", " ") for t in _texts(fig) if t.get_gid() == "data-label"
        ]
        assert any(SYNTHETIC_LABEL in text for text in labels), labels
    finally:
        plt.close(fig)


def test_fig2_says_why_experiments_are_missing(products, tmp_path):
    import matplotlib.pyplot as plt

    ham = xr.load_dataset(products["hamaker"])
    ham["hamaker_ok"] = ham["hamaker_ok"] * 0
    path = tmp_path / "hamaker.nc"
    ham.to_netcdf(path)
    inputs = {**_inputs(products, "fig2"), "hamaker": path}
    fig = figure_module("fig2").build(**inputs)
    try:
        notes = [t.get_text() for t in _texts(fig) if t.get_gid() == "note"]
        assert any("no Hamaker constant" in n.replace("\n", " ") for n in notes), notes
    finally:
        plt.close(fig)


def test_fig3_draws_at_most_ten_cases_os_then_ss(products):
    from sheared.figures.fig3 import select_cases

    budget = xr.load_dataset(products["budget"])
    order = select_cases(budget, max_cases=10)
    protocols = list(budget["protocol"].values[order])
    assert len(order) == min(10, budget.sizes["case"])
    assert protocols == sorted(protocols, key=lambda p: p != "oscillatory")
    fewer = select_cases(budget, max_cases=4)
    assert len(fewer) == 4 and fewer[0] == order[0] and fewer[-1] == order[-1]


def test_every_axis_is_labelled(products):
    import matplotlib.pyplot as plt

    for name in FIGURES:
        fig = figure_module(name).build(**_inputs(products, name))
        try:
            # colour bars and frameless holders of a legend are not axes of data
            main_axes = [ax for ax in fig.axes if ax.get_label() != "<colorbar>" and ax.axison]
            for ax in main_axes:
                if ax.get_xlabel() == "" and ax.get_ylabel() == "":
                    # insets and twin panels may share labels; they must still show data
                    assert ax.has_data(), f"{name}: an unlabelled empty axes"
                else:
                    assert ax.get_xlabel(), f"{name}: axes without an x label"
        finally:
            plt.close(fig)


def test_save_figure_refuses_incomplete_metadata(tmp_path):
    import matplotlib.pyplot as plt

    with use_style():
        fig, _ = plt.subplots()
    with pytest.raises(ValueError, match="lacks"):
        save_figure(fig, tmp_path / "x", metadata={"rule": "r"})
    assert not list(tmp_path.iterdir())


def test_one_style_for_all_figures():
    import matplotlib as mpl

    with use_style():
        assert mpl.rcParams["font.family"] == [STYLE["font.family"]]
        assert mpl.rcParams["pdf.fonttype"] == 42
    meta = figure_metadata("fig9", "h", ["a.nc"])
    assert set(meta) == {"rule", "config_sha256", "inputs", "options", "sheared_version"}


def test_cli_options_are_the_inputs_each_figure_declares(capsys):
    from sheared.cli import main
    from sheared.figures import PRODUCTS

    for name in FIGURES:
        module = figure_module(name)
        assert set(module.INPUTS.values()) <= set(PRODUCTS), name
        with pytest.raises(SystemExit):
            main(["figure", name, "--help"])
        text = capsys.readouterr().out
        for option in module.INPUTS:
            assert f"--{option.replace('_', '-')}" in text, (name, option)


def test_figure_cli_writes_the_files(products, tmp_path):
    from sheared.cli import main

    stem = tmp_path / "fig5"
    status = main(
        [
            "figure",
            "fig5",
            "--phase-diagram",
            str(products["phase_diagram"]),
            "--hamaker",
            str(products["hamaker"]),
            "-o",
            str(stem),
            "--formats",
            "png",
            "--rule",
            "fig5",
            "--config-sha256",
            "f00",
        ]
    )
    assert status == 0
    assert read_figure_metadata(f"{stem}.png")["config_sha256"] == "f00"
    missing = ["--phase-diagram", str(tmp_path / "nope.nc"), "--hamaker", str(tmp_path / "no")]
    assert main(["figure", "fig5", *missing, "-o", "x"]) == 2


def test_png_is_not_blank(products, tmp_path):
    from PIL import Image

    (png,), _ = make_figure(
        "fig3",
        _inputs(products, "fig3"),
        tmp_path / "f",
        rule="fig3",
        config_sha256="x",
        formats=["png"],
        dpi=50,
    )
    pixels = np.asarray(Image.open(png).convert("L"), dtype=float)
    assert pixels.std() > 10
