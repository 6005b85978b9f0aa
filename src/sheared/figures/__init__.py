"""The paper's figures, one module each (``fig1`` ... ``fig5``), and ``fig6`` ("what sets
Sr_c", the run-length analysis of issue 13), in one style (:mod:`.style`).

Figures only plot: every number they show is in a workflow product. Each module defines

* ``INPUTS``: option name -> the key in :data:`PRODUCTS` of the product it reads (the
  workflow's one ``figure`` rule maps each key to its file, workflow/rules/figures.smk);
* ``CONFIG_OPTIONS``: keys of the workflow config's ``figures`` section passed to ``build``
  as keyword arguments (for example the P(n) fit's drawing criteria), possibly empty;
* ``DESCRIPTION``, one line for ``--help``;
* ``build(**inputs, **options) -> matplotlib.figure.Figure``.

:func:`make_figure` builds one, checks its layout (:mod:`.layout`) and writes it with
:func:`sheared.figures.style.save_figure` (PDF and PNG, metadata naming the rule, the config
hash and the inputs); ``sheared figure figN`` is its command line. To add a figure: write its
module, add its name to :data:`FIGURES` and its caption to workflow/report/<name>.rst; a
product not yet in :data:`PRODUCTS` needs an entry here and in figures.smk.
"""

from __future__ import annotations

import importlib
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from types import ModuleType

#: Figure names, in the paper's order (the workflow draws every one of them).
FIGURES = ("fig1", "fig2", "fig3", "fig4", "fig5", "fig6")

#: The workflow products a figure may read: key -> what it is (and the command writing it).
PRODUCTS = {
    "experiments_oscillatory": "ingested oscillatory time sweeps (sheared ingest)",
    "experiments_steady": "ingested steady-shear data (sheared ingest)",
    "master_curve": "experimental master curve (sheared ingest)",
    "oscillatory_table": "oscillatory viscosity table (sheared aggregate viscosity)",
    "steady_table": "steady viscosity table (sheared aggregate viscosity)",
    "budget": "stress budget (sheared aggregate budget)",
    "microstructure_table": "microstructure table (sheared aggregate microstructure)",
    "rheology_fits": "rheology fits (sheared fit rheology)",
    "microstructure_fits": "microstructure fits (sheared fit microstructure)",
    "cluster_snapshot": "clusters of one run at one frame (sheared cluster-snapshot)",
    "hamaker": "Hamaker product (sheared hamaker)",
    "phase_diagram": "phase-diagram product (sheared phase-diagram)",
    "run_length": "onset-period law and Sr_c against run length (sheared run-length)",
}


def figure_module(name: str) -> ModuleType:
    """The module drawing figure ``name`` (imported on demand: it imports matplotlib when it
    draws, not when imported)."""
    if name not in FIGURES:
        raise ValueError(f"unknown figure {name!r}; expected one of {', '.join(FIGURES)}")
    module = importlib.import_module(f"sheared.figures.{name}")
    unknown = sorted(set(module.INPUTS.values()) - set(PRODUCTS))
    if unknown:
        raise ValueError(f"sheared.figures.{name}: INPUTS name unknown products {unknown}")
    return module


def figure_inputs(name: str) -> dict[str, str]:
    """Option name -> product key of figure ``name`` (its module's ``INPUTS``)."""
    return dict(figure_module(name).INPUTS)


def figure_config_options(name: str) -> tuple[str, ...]:
    """The keys of the config's ``figures`` section that figure ``name`` reads."""
    return tuple(getattr(figure_module(name), "CONFIG_OPTIONS", ()))


def build_figure(
    name: str,
    inputs: Mapping[str, str | os.PathLike[str]],
    options: Mapping[str, object] | None = None,
):
    """Draw figure ``name`` from ``inputs`` (option name -> file) in the project's style."""
    from sheared.figures.style import use_style

    module = figure_module(name)
    missing = sorted(set(module.INPUTS) - set(inputs))
    extra = sorted(set(inputs) - set(module.INPUTS))
    if missing or extra:
        raise ValueError(f"{name}: missing inputs {missing}, unexpected inputs {extra}")
    options = dict(options or {})
    unknown = sorted(set(options) - set(figure_config_options(name)))
    if unknown:
        raise ValueError(f"{name}: unknown options {unknown}")
    with use_style():
        return module.build(**{k: inputs[k] for k in module.INPUTS}, **options)


def make_figure(
    name: str,
    inputs: Mapping[str, str | os.PathLike[str]],
    stem: str | os.PathLike[str],
    *,
    rule: str,
    config_sha256: str,
    formats: Sequence[str] = ("pdf", "png"),
    dpi: int = 200,
    options: Mapping[str, object] | None = None,
) -> tuple[list[Path], list]:
    """Draw figure ``name`` from ``inputs`` and write ``<stem>.<format>``; return the paths
    and the layout problems found (:func:`sheared.figures.layout.layout_problems`)."""
    from sheared.figures.layout import layout_problems
    from sheared.figures.style import figure_metadata, save_figure, use_style

    module = figure_module(name)
    fig = build_figure(name, inputs, options)
    with use_style():  # fonts are resolved when drawing: check what will be saved
        problems = layout_problems(fig)
    meta = figure_metadata(rule, config_sha256, [inputs[k] for k in module.INPUTS], options)
    return save_figure(fig, stem, formats=formats, dpi=dpi, metadata=meta), problems


def redraw_from_metadata(png: str | os.PathLike[str], workdir: str | os.PathLike[str] = "."):
    """Draw again the figure a workflow wrote as ``png``, from the inputs and options its
    metadata records (paths relative to ``workdir``, the workflow's working directory);
    returns (name, figure)."""
    from sheared.figures.style import read_figure_metadata

    name = Path(png).stem
    meta = read_figure_metadata(png)
    options = list(figure_inputs(name))
    if len(options) != len(meta["inputs"]):
        raise ValueError(f"{png}: {len(meta['inputs'])} inputs recorded, {name} reads {options}")
    inputs = {opt: Path(workdir) / path for opt, path in zip(options, meta["inputs"], strict=True)}
    return name, build_figure(name, inputs, meta.get("options", {}))
