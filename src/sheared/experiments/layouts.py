"""The three text layouts of an export, detected and split into raw steps of text cells.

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

Parsing stops at the text: every cell stays a string (converted by
:mod:`sheared.experiments.columns`). A row that belongs to no step, a broken block or an
undecodable byte raises an :class:`~sheared.experiments.errors.ExportFormatError` naming file,
line and column.
"""

from __future__ import annotations

import csv
import re
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field

from sheared.experiments.errors import ExportFormatError, ExportValueError, IngestWarning

LAYOUTS = ("trios5", "trios4", "csv")

_CSV_HEADER_RE = re.compile(r"^(?P<name>.*?)\s*\[(?P<unit>[^\[\]]*)\]\s*$")


@dataclass
class RawStep:
    """One step as read from the text: names, units and rows of stripped cells (1-based lines)."""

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


def decode(raw: bytes, where: str) -> str:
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


def parse_trios5(lines: list[str], where: str) -> tuple[dict[str, str], list[RawStep]]:
    header: dict[str, str] = {}
    steps: list[RawStep] = []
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


def _trios5_step(lines: list[str], start: int, where: str) -> tuple[RawStep, int]:
    step = RawStep(name="", line=start + 1, names=[], names_line=0, units=[], units_line=0)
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


def parse_trios4(lines: list[str], where: str) -> tuple[dict[str, str], list[RawStep]]:
    header: dict[str, str] = {}
    steps: list[RawStep] = []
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


def _trios4_step(lines: list[str], start: int, where: str) -> tuple[RawStep, int]:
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
    step = RawStep(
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


def parse_csv(lines: list[str], where: str, step_name: str) -> tuple[dict[str, str], list[RawStep]]:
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
    step = RawStep(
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
