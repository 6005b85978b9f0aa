"""Converting the text cells of raw steps into typed columns, checking the table's shape.

Every cell is read as text and converted column by column: numbers (empty cells become NaN),
hex status words (``0xB6453`` -> int, empty -> -1), dates and free text. Numeric columns are
converted to SI (:mod:`sheared.experiments.units`). A cell that cannot be converted, an unknown
unit, a "Number of points" that disagrees with the rows or a duplicated step name raises an
:class:`~sheared.experiments.errors.ExperimentDataError` naming file, line and column.
"""

from __future__ import annotations

import datetime as _dt
import re
from collections.abc import Iterable, Sequence

import numpy as np

from sheared.experiments import quantities
from sheared.experiments.errors import (
    DuplicateStepError,
    ExportFormatError,
    ExportValueError,
    PointCountError,
    UnknownUnitError,
)
from sheared.experiments.export_model import Column, Step
from sheared.experiments.layouts import RawStep
from sheared.experiments.units import UnitParseError, parse_unit

_NUMBER_RE = re.compile(
    r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?|[+-]?(?:nan|inf|infinity)", re.IGNORECASE
)
_HEX_RE = re.compile(r"0[xX][0-9A-Fa-f]+|\d+")
_DATE_FORMATS = (
    "%m/%d/%Y %I:%M:%S %p",
    "%m/%d/%Y %H:%M:%S",
    "%Y-%m-%d %H:%M:%S",
    "%Y-%m-%dT%H:%M:%S",
    "%d.%m.%Y %H:%M:%S",
)


def check_unique_step_names(steps: Sequence[RawStep], where: str) -> None:
    seen: dict[str, int] = {}
    for step in steps:
        if step.name in seen:
            raise DuplicateStepError(
                where,
                step.name_line,
                "Step name",
                f"duplicated step '{step.name}' (first defined at line {seen[step.name]})",
            )
        seen[step.name] = step.name_line


def convert_step(raw: RawStep, index: int, where: str) -> Step:
    if raw.declared is not None and raw.declared != len(raw.rows):
        rows = raw.rows
        span = f" (lines {rows[0][0]}-{rows[-1][0]})" if rows else ""
        raise PointCountError(
            where,
            raw.declared_line,
            "Number of points",
            f"step '{raw.name}' declares {raw.declared} points but has {len(rows)} data rows{span}",
        )
    seen: dict[str, int] = {}
    for k, name in enumerate(raw.names):
        if not name:
            raise ExportFormatError(
                where, raw.names_line, f"#{k + 1}", f"step '{raw.name}': column {k + 1} has no name"
            )
        if name in seen:
            raise ExportFormatError(
                where,
                raw.names_line,
                name,
                f"step '{raw.name}': column name repeated (columns {seen[name] + 1} and {k + 1})",
            )
        seen[name] = k
    width = len(raw.names)
    extra_units = [u for u in raw.units[width:] if u]
    if extra_units:
        raise ExportFormatError(
            where,
            raw.units_line,
            f"#{width + 1}",
            f"step '{raw.name}': {len(raw.units)} units for {width} columns",
        )
    units = list(raw.units[:width]) + [""] * max(0, width - len(raw.units))
    table: list[list[str]] = [[] for _ in range(width)]
    for line, cells in raw.rows:
        if len(cells) < width:
            raise ExportFormatError(
                where,
                line,
                raw.names[len(cells)],
                f"step '{raw.name}': row has {len(cells)} cells for {width} columns",
            )
        if any(cells[width:]):
            raise ExportFormatError(
                where,
                line,
                f"#{width + 1}",
                f"step '{raw.name}': row has {len(cells)} cells for {width} columns",
            )
        for k in range(width):
            table[k].append(cells[k])
    row_lines = np.array([line for line, _ in raw.rows], dtype=np.int64)
    columns = [
        _convert_column(raw.names[k], units[k], table[k], row_lines, raw.units_line, where)
        for k in range(width)
    ]
    # Aliases, or names differing only in punctuation ('G*/sin(delta)', 'G*.sin(delta)'), can
    # map two columns onto one variable name: keep both, distinctly.
    used: set[str] = set()
    for col in columns:
        base, n = col.variable, 2
        if base in used and quantities.lookup(col.name) is not None:
            base = quantities.variable_name(col.name)
        candidate = base
        while candidate in used:
            candidate = f"{base}_{n}"
            n += 1
        col.variable = candidate
        used.add(candidate)
    return Step(
        name=raw.name,
        index=index,
        line=raw.line,
        names_line=raw.names_line,
        units_line=raw.units_line,
        declared_points=raw.declared,
        row_lines=row_lines,
        columns=columns,
        meta=raw.meta,
    )


def _convert_column(
    name: str,
    unit_text: str,
    cells: list[str],
    row_lines: np.ndarray,
    units_line: int,
    where: str,
) -> Column:
    known = quantities.lookup(name)
    variable = known.name if known else quantities.variable_name(name)
    long_name = known.long_name if known else name
    if known is not None and known.kind != "number":
        kind = known.kind
    elif known is not None or unit_text.strip():
        kind = "number"
    else:
        kind = _infer_kind(cells)
    if kind == "number":
        try:
            unit = parse_unit(unit_text)
        except UnitParseError as exc:
            raise UnknownUnitError(where, units_line, name, str(exc)) from None
        if known is not None and known.dims and unit.dims not in known.dims:
            raise UnknownUnitError(
                where,
                units_line,
                name,
                f"unit '{unit_text}' does not fit a {known.long_name} "
                f"(expected e.g. '{known.example_unit}')",
            )
        if known is not None and known.name == "angular_frequency" and "Hz" in unit.si:
            raise UnknownUnitError(
                where, units_line, name, f"unit '{unit_text}' is a frequency; expected rad/s"
            )
        values = np.empty(len(cells))
        for k, cell in enumerate(cells):
            if not cell:
                values[k] = np.nan
            elif _NUMBER_RE.fullmatch(cell):
                values[k] = float(cell)
            else:
                hint = " (decimal comma?)" if re.fullmatch(r"[+-]?\d+,\d+", cell) else ""
                raise ExportValueError(
                    where, int(row_lines[k]), name, f"cannot parse {cell!r} as a number{hint}"
                )
        return Column(name, unit_text, variable, long_name, kind, unit.si, unit.to_si(values))
    if kind == "status":
        status = np.full(len(cells), -1, dtype=np.int64)
        for k, cell in enumerate(cells):
            if cell:
                if not _HEX_RE.fullmatch(cell):
                    raise ExportValueError(
                        where, int(row_lines[k]), name, f"cannot parse {cell!r} as a status word"
                    )
                status[k] = int(cell, 16) if cell[:2].lower() == "0x" else int(cell)
        return Column(name, unit_text, variable, long_name, kind, "1", status)
    if kind == "datetime":
        dates = _parse_dates(cells)
        if dates is not None:
            return Column(name, unit_text, variable, long_name, kind, "", dates)
        kind = "text"
    return Column(name, unit_text, variable, long_name, kind, "1", np.array(cells, dtype=str))


def _infer_kind(cells: Iterable[str]) -> str:
    filled = [c for c in cells if c]
    if all(_NUMBER_RE.fullmatch(c) for c in filled):
        return "number"
    if all(c[:2].lower() == "0x" and _HEX_RE.fullmatch(c) for c in filled):
        return "status"
    return "text"


def _parse_dates(cells: Sequence[str]) -> np.ndarray | None:
    out = np.full(len(cells), np.datetime64("NaT"), dtype="datetime64[s]")
    for fmt in _DATE_FORMATS:
        try:
            for k, cell in enumerate(cells):
                if cell:
                    out[k] = np.datetime64(_dt.datetime.strptime(cell, fmt), "s")
        except ValueError:
            continue
        return out
    return None
