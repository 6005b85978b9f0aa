"""A parsed rheometer export: its steps and their converted columns.

:func:`sheared.experiments.exports.read_export` makes these; numeric columns are in SI
(:mod:`sheared.experiments.units`), the original names and units stay in the attributes.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import xarray as xr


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
