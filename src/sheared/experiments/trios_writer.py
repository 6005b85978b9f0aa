"""A minimal writer of TRIOS 5 LIMS text exports (the synthetic demonstration set, tests)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass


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
