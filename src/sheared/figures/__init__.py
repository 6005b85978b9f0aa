"""The paper's figures, one module each (``fig1`` ... ``fig5``), in one style (:mod:`.style`).

Each module defines ``INPUTS`` (option name -> the product it reads), ``DESCRIPTION`` and
``build(**inputs) -> matplotlib.figure.Figure``. :func:`make_figure` builds one and writes it
with :func:`sheared.figures.style.save_figure` (PDF and PNG, metadata naming the rule, the
config hash and the inputs); ``sheared figure figN`` is its command line.
"""

from __future__ import annotations

import importlib
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from types import ModuleType

#: Figure names, in the paper's order.
FIGURES = ("fig1", "fig2", "fig3", "fig4", "fig5")


def figure_module(name: str) -> ModuleType:
    """The module drawing figure ``name`` (imported on demand: matplotlib is slow to load)."""
    if name not in FIGURES:
        raise ValueError(f"unknown figure {name!r}; expected one of {', '.join(FIGURES)}")
    return importlib.import_module(f"sheared.figures.{name}")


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
) -> list[Path]:
    """Draw figure ``name`` from ``inputs`` and write ``<stem>.<format>``; return the paths."""
    from sheared.figures.style import figure_metadata, save_figure

    module = figure_module(name)
    missing = sorted(set(module.INPUTS) - set(inputs))
    extra = sorted(set(inputs) - set(module.INPUTS))
    if missing or extra:
        raise ValueError(f"{name}: missing inputs {missing}, unexpected inputs {extra}")
    fig = module.build(**{k: inputs[k] for k in module.INPUTS}, **dict(options or {}))
    meta = figure_metadata(rule, config_sha256, [inputs[k] for k in module.INPUTS])
    return save_figure(fig, stem, formats=formats, dpi=dpi, metadata=meta)
