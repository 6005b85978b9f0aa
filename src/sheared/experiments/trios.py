"""Reader (and a minimal writer) of TA Instruments TRIOS text exports and plain CSV tables.

Supported layouts (detected from the content, never from the file name):

``trios5``
    TRIOS 5 "LIMS" export: bracketed header sections, then one ``[Step]`` block per step::

        [Step]
        Step name<TAB>Oscillation time (21.2 °C)
        Number of points<TAB>N
        Variables<TAB>Step time<TAB>Angular frequency<TAB>...
        Units<TAB>s<TAB>rad/s<TAB>...
        Data point<TAB>...            (N rows)

``trios4``
    Older TRIOS export: key/value header, then lower-case ``[step]`` blocks made of a bare
    step-name line, a column-name line, a units line and data rows, ended by a blank line.

``csv``
    One header row whose cells carry their unit in brackets (``Shear rate [1/s]``), then data
    rows; separator ``,``, ``;`` or tab; leading ``#`` lines are comments. One step, named after
    the file.

Every cell is read as text and converted column by column: numbers (empty cells become NaN),
hex status words (``0xB6453`` -> int, empty -> -1), dates and free text. Numeric columns are
converted to SI (:mod:`sheared.experiments.units`); the original name and unit stay in the
attributes. A cell that cannot be converted, an unknown unit, a "Number of points" that
disagrees with the rows, a duplicated step name or a row that belongs to no step raises an
:class:`~sheared.experiments.errors.ExperimentDataError` naming file, line and column: no row
is ever dropped silently.

On load, the rheometric identities (|G*| = sqrt(G'^2 + G''^2), eta* = |G*|/omega,
eta' = G''/omega, eta'' = G'/omega, strain rate = gamma0 omega, tan(delta) = G''/G',
stress amplitude = |G*| gamma0, viscosity = stress/shear rate) are checked row by row; a
violation beyond ``rtol`` issues an :class:`~sheared.experiments.errors.IdentityWarning` naming
the file and the rows.
"""

from __future__ import annotations

import csv
import datetime as _dt
import hashlib
import os
import re
import warnings
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import xarray as xr

from sheared.experiments import DEFAULT_RTOL, quantities
from sheared.experiments.errors import (
    DuplicateStepError,
    ExportFormatError,
    ExportValueError,
    IdentityWarning,
    IngestWarning,
    PointCountError,
    UnknownUnitError,
)
from sheared.experiments.units import UnitParseError, parse_unit

LAYOUTS = ("trios5", "trios4", "csv")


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
_CSV_HEADER_RE = re.compile(r"^(?P<name>.*?)\s*\[(?P<unit>[^\[\]]*)\]\s*$")


# --------------------------------------------------------------------------------------------
# data model


@dataclass
class Column:
    """One converted column of a step.

    ``values`` are in SI (``si_unit``) for numbers, int64 for status words (-1 where empty),
    ``datetime64[s]`` for dates (NaT where empty) and str otherwise.
    """

    name: str
    unit: str
    variable: str
    long_name: str
    kind: str
    si_unit: str
    values: np.ndarray


@dataclass
class Step:
    """One step (test segment) of an export.

    ``line`` is the line of the step header, ``names_line`` and ``units_line`` those of the
    column names and units, ``row_lines`` the line of every data row (all 1-based).
    """

    name: str
    index: int
    line: int
    names_line: int
    units_line: int
    declared_points: int | None
    row_lines: np.ndarray
    columns: list[Column]
    meta: dict[str, str] = field(default_factory=dict)

    @property
    def n_points(self) -> int:
        """Number of data rows."""
        return len(self.row_lines)

    def column(self, variable: str) -> Column | None:
        """The column with canonical variable name ``variable``, or None."""
        for col in self.columns:
            if col.variable == variable:
                return col
        return None

    def values(self, variable: str) -> np.ndarray | None:
        """SI values of column ``variable``, or None if the step has no such column."""
        col = self.column(variable)
        return None if col is None else col.values

    def to_dataset(self) -> xr.Dataset:
        """The step as a tidy dataset: one variable per column along dimension ``point``."""
        data_vars = {}
        for col in self.columns:
            attrs = {
                "long_name": col.long_name,
                "original_name": col.name,
                "original_units": col.unit,
                "kind": col.kind,
            }
            if col.kind != "datetime":
                attrs["units"] = col.si_unit
            data_vars[col.variable] = ("point", col.values, attrs)
        coords = {
            "point": ("point", np.arange(self.n_points), {"units": "1", "long_name": "data point"}),
            "source_line": (
                "point",
                self.row_lines,
                {"units": "1", "long_name": "line of the data row in the export"},
            ),
        }
        return xr.Dataset(
            data_vars, coords=coords, attrs={"step_name": self.name, "step_index": self.index}
        )


@dataclass
class Export:
    """A parsed export file: its layout, header key/values and steps."""

    path: Path
    layout: str
    sha256: str
    header: dict[str, str]
    steps: list[Step]

    def step(self, name: str) -> Step:
        """The step called ``name`` (KeyError if absent)."""
        for step in self.steps:
            if step.name == name:
                return step
        raise KeyError(name)

    def header_mentions(self, text: str) -> bool:
        """Whether any header value contains ``text`` (case-insensitive)."""
        needle = text.casefold()
        return any(needle in value.casefold() for value in self.header.values())


@dataclass
class _RawStep:
    name: str
    line: int
    names: list[str]
    names_line: int
    units: list[str]
    units_line: int
    declared: int | None = None
    declared_line: int = 0
    name_line: int = 0
    rows: list[tuple[int, list[str]]] = field(default_factory=list)
    meta: dict[str, str] = field(default_factory=dict)


# --------------------------------------------------------------------------------------------
# public entry points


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
    lines = _decode(raw, where).split("\n")
    if layout == "auto":
        layout = detect_layout(lines, where)
    elif layout not in LAYOUTS:
        raise ValueError(f"unknown layout {layout!r}; expected 'auto' or one of {LAYOUTS}")
    if layout == "trios5":
        header, raw_steps = _parse_trios5(lines, where)
    elif layout == "trios4":
        header, raw_steps = _parse_trios4(lines, where)
    else:
        header, raw_steps = _parse_csv(lines, where, path.stem)
    _check_duplicates(raw_steps, where)
    steps = [_convert_step(raw, i + 1, where) for i, raw in enumerate(raw_steps)]
    export = Export(path, layout, hashlib.sha256(raw).hexdigest(), header, steps)
    if check_identities:
        check_export_identities(export, rtol=rtol, display_name=where)
    return export


def detect_layout(lines: Sequence[str], where: str = "<export>") -> str:
    """The layout of an export given its lines (see module doc); ExportFormatError if none."""
    stripped = [line.strip() for line in lines]
    first = next((i for i, s in enumerate(stripped) if s), None)
    if first is None:
        raise ExportFormatError(where, 1, "-", "unknown export format: the file is empty")
    if "[Step]" in stripped or stripped[first] == "[Version]":
        return "trios5"
    if "[step]" in stripped:
        return "trios4"
    header = next((i for i, s in enumerate(stripped) if s and not s.startswith("#")), None)
    if header is not None and _csv_delimiter(lines[header]) is not None:
        return "csv"
    cell = _first_cell(lines[first])
    raise ExportFormatError(
        where,
        first + 1,
        cell,
        "unknown export format: not a TRIOS 5 LIMS export (no '[Step]' block), not a TRIOS 4 "
        "export (no '[step]' block) and not a CSV table with a header row of bracketed units "
        "such as 'Shear rate [1/s],Viscosity [Pa.s]'",
    )


# --------------------------------------------------------------------------------------------
# layouts


def _decode(raw: bytes, where: str) -> str:
    if raw.startswith((b"\xff\xfe", b"\xfe\xff")):
        text = raw.decode("utf-16")
    else:
        try:
            text = raw.decode("utf-8-sig")
        except UnicodeDecodeError as exc:
            line = raw[: exc.start].count(b"\n") + 1
            # exports saved by Windows tools are often in the ANSI code page ('°' = 0xB0)
            try:
                text = raw.decode("cp1252")
            except UnicodeDecodeError:
                raise ExportFormatError(
                    where,
                    line,
                    "-",
                    f"neither UTF-8 nor Windows-1252 text (byte {raw[exc.start]:#04x})",
                ) from exc
            warnings.warn(
                IngestWarning(
                    f"{where}:{line}: column '-': not UTF-8 (byte {raw[exc.start]:#04x}); "
                    "read as Windows-1252"
                ),
                stacklevel=3,
            )
    return text.replace("\r\n", "\n").replace("\r", "\n")


def _first_cell(line: str, width: int = 40) -> str:
    cell = re.split(r"[\t,;]", line.strip(), maxsplit=1)[0]
    return cell if len(cell) <= width else cell[: width - 3] + "..."


def _is_section(line: str) -> bool:
    s = line.strip()
    return s.startswith("[") and s.endswith("]")


def _cells(line: str) -> list[str]:
    return [c.strip() for c in line.split("\t")]


def _trim(cells: list[str]) -> list[str]:
    while cells and not cells[-1]:
        cells = cells[:-1]
    return cells


def _header_entry(header: dict[str, str], section: str, cells: list[str]) -> None:
    key = f"{section}/{cells[0]}" if section else cells[0]
    value = "\t".join(cells[1:]).strip()
    n = 2
    base = key
    while key in header:
        key = f"{base} ({n})"
        n += 1
    header[key] = value


def _parse_trios5(lines: list[str], where: str) -> tuple[dict[str, str], list[_RawStep]]:
    header: dict[str, str] = {}
    steps: list[_RawStep] = []
    section = ""
    i, n = 0, len(lines)
    while i < n:
        s = lines[i].strip()
        if not s:
            i += 1
            continue
        if s == "[Step]":
            step, i = _trios5_step(lines, i, where)
            steps.append(step)
            continue
        if _is_section(s):
            section = s[1:-1]
        elif steps:
            raise ExportFormatError(
                where, i + 1, _first_cell(s), "row outside any [Step] block after the first step"
            )
        else:
            _header_entry(header, section, _cells(lines[i]))
        i += 1
    if not steps:
        raise ExportFormatError(
            where, 1, "[Step]", "TRIOS 5 export without any [Step] block (no data)"
        )
    return header, steps


def _trios5_step(lines: list[str], start: int, where: str) -> tuple[_RawStep, int]:
    step = _RawStep(name="", line=start + 1, names=[], names_line=0, units=[], units_line=0)
    i, n = start + 1, len(lines)
    # key/value rows up to "Variables"
    while i < n:
        s = lines[i].strip()
        if not s:
            i += 1
            continue
        if _is_section(s):
            break
        cells = _cells(lines[i])
        key = cells[0]
        if key == "Variables":
            step.names = _trim(cells[1:])
            step.names_line = i + 1
            i += 1
            break
        if key == "Step name":
            step.name = "\t".join(cells[1:]).strip()
            step.name_line = i + 1
        elif key == "Number of points":
            step.declared_line = i + 1
            step.declared = _parse_count(cells[1] if len(cells) > 1 else "", where, i + 1)
        elif key in ("Units", "Data point"):
            raise ExportFormatError(
                where, i + 1, key, f"'{key}' row before the 'Variables' row of the step"
            )
        else:
            step.meta[key] = "\t".join(cells[1:]).strip()
        i += 1
    if not step.name_line:
        raise ExportFormatError(where, start + 1, "Step name", "[Step] block without a 'Step name'")
    if not step.names_line:
        raise ExportFormatError(
            where, start + 1, "Variables", f"step '{step.name}' has no 'Variables' row"
        )
    if not step.names:
        raise ExportFormatError(
            where, step.names_line, "Variables", f"step '{step.name}' lists no variables"
        )
    while i < n and not lines[i].strip():
        i += 1
    cells = _cells(lines[i]) if i < n else []
    if not cells or cells[0] != "Units":
        raise ExportFormatError(
            where,
            min(i, n - 1) + 1,
            "Units",
            f"step '{step.name}': expected the 'Units' row after 'Variables'",
        )
    step.units = cells[1:]
    step.units_line = i + 1
    i += 1
    while i < n:
        s = lines[i].strip()
        if not s:
            i += 1
            continue
        if _is_section(s):
            break
        cells = lines[i].split("\t")
        if cells[0].strip() != "Data point":
            raise ExportFormatError(
                where,
                i + 1,
                _first_cell(s),
                f"unexpected row in step '{step.name}': data rows start with 'Data point'",
            )
        step.rows.append((i + 1, [c.strip() for c in cells[1:]]))
        i += 1
    return step, i


def _parse_count(text: str, where: str, line: int) -> int:
    try:
        count = int(text.strip())
    except ValueError:
        raise ExportValueError(
            where, line, "Number of points", f"cannot parse {text!r} as a whole number"
        ) from None
    if count < 0:
        raise ExportValueError(where, line, "Number of points", f"negative count {count}")
    return count


def _parse_trios4(lines: list[str], where: str) -> tuple[dict[str, str], list[_RawStep]]:
    header: dict[str, str] = {}
    steps: list[_RawStep] = []
    section = ""
    between_steps = False
    i, n = 0, len(lines)
    while i < n:
        s = lines[i].strip()
        if not s:
            i += 1
            continue
        if s == "[step]":
            step, i = _trios4_step(lines, i, where)
            steps.append(step)
            between_steps = True
            continue
        if _is_section(s):
            section = s[1:-1]
            between_steps = False
        elif between_steps:
            # after a step's blank terminator only sections may follow: a row here would
            # otherwise be lost
            raise ExportFormatError(
                where,
                i + 1,
                _first_cell(s),
                f"row after the blank line that ended step '{steps[-1].name}' and outside any "
                "section (a data row separated from its step?)",
            )
        else:
            _header_entry(header, section, _cells(lines[i]))
        i += 1
    if not steps:
        raise ExportFormatError(where, 1, "[step]", "TRIOS 4 export without any [step] block")
    return header, steps


def _trios4_step(lines: list[str], start: int, where: str) -> tuple[_RawStep, int]:
    n = len(lines)

    def need(offset: int, what: str) -> list[str]:
        k = start + offset
        if k >= n or not lines[k].strip() or _is_section(lines[k]):
            raise ExportFormatError(
                where, min(k, n - 1) + 1, what, f"[step] block at line {start + 1} lacks its {what}"
            )
        return _cells(lines[k])

    name_cells = _trim(need(1, "step name"))
    if len(name_cells) != 1:
        raise ExportFormatError(
            where, start + 2, name_cells[0], "expected a bare step-name line after '[step]'"
        )
    names = _trim(need(2, "column-name line"))
    units = need(3, "units line")
    step = _RawStep(
        name=name_cells[0],
        line=start + 1,
        name_line=start + 2,
        names=names,
        names_line=start + 3,
        units=units,
        units_line=start + 4,
    )
    i = start + 4
    while i < n and lines[i].strip() and not _is_section(lines[i]):
        step.rows.append((i + 1, [c.strip() for c in lines[i].split("\t")]))
        i += 1
    return step, i


def _csv_delimiter(line: str) -> str | None:
    best, best_count = None, 1
    for delim in (",", ";", "\t"):
        cells = next(csv.reader([line], delimiter=delim))
        if len(cells) > best_count and any(_CSV_HEADER_RE.match(c) for c in cells):
            best, best_count = delim, len(cells)
    return best


def _parse_csv(
    lines: list[str], where: str, step_name: str
) -> tuple[dict[str, str], list[_RawStep]]:
    header: dict[str, str] = {}
    i, n = 0, len(lines)
    while i < n and (not lines[i].strip() or lines[i].lstrip().startswith("#")):
        text = lines[i].strip().lstrip("#").strip()
        if text:
            key, _, value = text.partition(":")
            header[key.strip() if value else f"comment {i + 1}"] = value.strip() or text
        i += 1
    if i == n:
        raise ExportFormatError(where, 1, "-", "CSV file without a header row")
    delim = _csv_delimiter(lines[i])
    if delim is None:
        raise ExportFormatError(
            where,
            i + 1,
            _first_cell(lines[i]),
            "CSV header row must name its units in brackets, e.g. 'Shear rate [1/s]'",
        )
    names, units = [], []
    for cell in next(csv.reader([lines[i]], delimiter=delim)):
        match = _CSV_HEADER_RE.match(cell.strip())
        names.append(match["name"].strip() if match else cell.strip())
        units.append(match["unit"].strip() if match else "")
    step = _RawStep(
        name=step_name,
        line=i + 1,
        name_line=i + 1,
        names=_trim(names),
        names_line=i + 1,
        units=units,
        units_line=i + 1,
    )
    for k in range(i + 1, n):
        if lines[k].strip():
            cells = next(csv.reader([lines[k]], delimiter=delim))
            step.rows.append((k + 1, [c.strip() for c in cells]))
    return header, [step]


# --------------------------------------------------------------------------------------------
# checks and conversion


def _check_duplicates(steps: Sequence[_RawStep], where: str) -> None:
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


def _convert_step(raw: _RawStep, index: int, where: str) -> Step:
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


# --------------------------------------------------------------------------------------------
# identities


def angular_frequency(step: Step) -> np.ndarray | None:
    """omega in rad/s: the angular-frequency column, else 2 pi times the frequency column."""
    omega = step.values("angular_frequency")
    if omega is None:
        freq = step.values("frequency")
        omega = None if freq is None else 2.0 * np.pi * freq
    return omega


def identity_residuals(step: Step) -> list[tuple[str, str, np.ndarray, np.ndarray]]:
    """The identities checkable on ``step``: (label, checked variable, stored, expected)."""
    gp, gpp = step.values("storage_modulus"), step.values("loss_modulus")
    gstar = step.values("complex_modulus")
    omega = angular_frequency(step)
    gamma0 = step.values("strain_amplitude")
    found: list[tuple[str, str, np.ndarray, np.ndarray]] = []

    def add(label: str, variable: str, expected: np.ndarray | None) -> None:
        stored = step.values(variable)
        if stored is not None and expected is not None:
            found.append((label, variable, stored, expected))

    have_moduli = gp is not None and gpp is not None
    if have_moduli:
        add("|G*| = sqrt(G'^2 + G''^2)", "complex_modulus", np.hypot(gp, gpp))
    magnitude = gstar if gstar is not None else (np.hypot(gp, gpp) if have_moduli else None)
    with np.errstate(divide="ignore", invalid="ignore"):
        if omega is not None:
            if magnitude is not None:
                add("eta* = |G*|/omega", "complex_viscosity", magnitude / omega)
            if gpp is not None:
                add("eta' = G''/omega", "dynamic_viscosity", gpp / omega)
            if gp is not None:
                add("eta'' = G'/omega", "out_of_phase_viscosity", gp / omega)
            if gamma0 is not None:
                add("strain rate = gamma0 omega", "strain_rate_amplitude", gamma0 * omega)
        if have_moduli:
            add("tan(delta) = G''/G'", "tan_delta", gpp / gp)
        if magnitude is not None and gamma0 is not None:
            add("stress amplitude = |G*| gamma0", "stress_amplitude", magnitude * gamma0)
        stress, rate = step.values("shear_stress"), step.values("shear_rate")
        if stress is not None and rate is not None:
            add("viscosity = stress/shear rate", "viscosity", stress / rate)
    return found


def check_export_identities(
    export: Export, *, rtol: float = DEFAULT_RTOL, display_name: str | None = None
) -> int:
    """Warn (IdentityWarning) about rows violating an identity; return the number of warnings.

    A row violates an identity when ``|stored - expected| > rtol * max(|stored|, |expected|)``;
    rows where either side is missing or not finite are not checked.
    """
    where = display_name or str(export.path)
    issued = 0
    for step in export.steps:
        for label, variable, stored, expected in identity_residuals(step):
            ok = np.isfinite(stored) & np.isfinite(expected)
            scale = np.maximum(np.abs(stored), np.abs(expected))
            bad = ok & (np.abs(stored - expected) > rtol * scale)
            if not bad.any():
                continue
            idx = np.flatnonzero(bad)
            k = int(idx[0])
            rel = abs(stored[k] - expected[k]) / scale[k]
            col = step.column(variable)
            lines = ", ".join(str(int(step.row_lines[j])) for j in idx[:10])
            more = f" and {len(idx) - 10} more" if len(idx) > 10 else ""
            warnings.warn(
                IdentityWarning(
                    f"{where}:{int(step.row_lines[k])}: column '{col.name if col else variable}': "
                    f"{label} violated in {len(idx)} of {int(ok.sum())} rows of step "
                    f"'{step.name}' (data point {k + 1}: stored {stored[k]:.6g}, expected "
                    f"{expected[k]:.6g}, relative difference {rel:.2g} > {rtol:g}); "
                    f"lines {lines}{more}"
                ),
                stacklevel=2,
            )
            issued += 1
    return issued


# --------------------------------------------------------------------------------------------
# writer


@dataclass
class StepTable:
    """A step to write: TRIOS column names, units and rows of already formatted cells."""

    name: str
    names: Sequence[str]
    units: Sequence[str]
    rows: Sequence[Sequence[str]]


def format_trios5(sections: Mapping[str, Mapping[str, str]], steps: Sequence[StepTable]) -> str:
    """Text of a TRIOS 5 LIMS export (``\\n`` line ends, tab separated, no trailing blank line).

    ``sections`` maps a bracketed section title (``"Header"``, ``"Sample"``, ...) to its
    key/value rows, written in order before the ``[Step]`` blocks.
    """
    out: list[str] = []
    for title, entries in sections.items():
        out.append(f"[{title}]")
        out.extend(f"{key}\t{value}" for key, value in entries.items())
    for step in steps:
        if len(step.names) != len(step.units):
            raise ValueError(
                f"step {step.name!r}: {len(step.names)} names, {len(step.units)} units"
            )
        out.append("[Step]")
        out.append(f"Step name\t{step.name}")
        out.append(f"Number of points\t{len(step.rows)}")
        out.append("Variables\t" + "\t".join(step.names))
        out.append("Units\t" + "\t".join(step.units))
        for row in step.rows:
            if len(row) != len(step.names):
                raise ValueError(f"step {step.name!r}: row of {len(row)} cells")
            out.append("Data point\t" + "\t".join(row))
    return "\n".join(out) + "\n"
