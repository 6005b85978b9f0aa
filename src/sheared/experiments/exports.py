"""Reading a TA Instruments TRIOS text export or a plain CSV table (:func:`read_export`).

The layout (TRIOS 5, TRIOS 4 or bracketed-units CSV, :mod:`sheared.experiments.layouts`) is
detected from the content; the cells are converted column by column to SI
(:mod:`sheared.experiments.columns`); the rheometric identities are checked on load
(:mod:`sheared.experiments.identities`). No row is ever dropped silently.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

from sheared.experiments import DEFAULT_RTOL
from sheared.experiments.columns import check_unique_step_names, convert_step
from sheared.experiments.errors import ExportFormatError
from sheared.experiments.export_model import Export
from sheared.experiments.identities import check_export_identities
from sheared.experiments.layouts import (
    LAYOUTS,
    decode,
    detect_layout,
    parse_csv,
    parse_trios4,
    parse_trios5,
)


def read_export(
    path: str | os.PathLike[str],
    layout: str = "auto",
    *,
    check_identities: bool = True,
    rtol: float = DEFAULT_RTOL,
    display_name: str | None = None,
) -> Export:
    """Read a TRIOS 5, TRIOS 4 or bracketed-units CSV export.

    Parameters
    ----------
    path:
        The export file.
    layout:
        ``"auto"`` (detect from the content) or one of :data:`LAYOUTS`.
    check_identities:
        Check the rheometric identities row by row (warnings, see module doc).
    rtol:
        Relative tolerance of those checks.
    display_name:
        How the file is named in messages (default: the path as given).

    Returns
    -------
    Export
        All steps with every column converted (numbers in SI units).
    """
    path = Path(path)
    where = display_name or str(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise ExportFormatError(where, 1, "-", f"cannot read file: {exc.strerror}") from exc
    lines = decode(raw, where).split("\n")
    if layout == "auto":
        layout = detect_layout(lines, where)
    elif layout not in LAYOUTS:
        raise ValueError(f"unknown layout {layout!r}; expected 'auto' or one of {LAYOUTS}")
    if layout == "trios5":
        header, raw_steps = parse_trios5(lines, where)
    elif layout == "trios4":
        header, raw_steps = parse_trios4(lines, where)
    else:
        header, raw_steps = parse_csv(lines, where, path.stem)
    check_unique_step_names(raw_steps, where)
    steps = [convert_step(raw, i + 1, where) for i, raw in enumerate(raw_steps)]
    export = Export(path, layout, hashlib.sha256(raw).hexdigest(), header, steps)
    if check_identities:
        check_export_identities(export, rtol=rtol, display_name=where)
    return export
