"""Small builders of export files for the tests of sheared.experiments."""

from __future__ import annotations

import math
from pathlib import Path

from sheared.experiments.trios_writer import StepTable, format_trios5

FIXTURES = Path(__file__).resolve().parent / "fixtures" / "trios"
ARES = FIXTURES / "test_frequency_sweep_tts_ARES.txt"
TRIOS4 = FIXTURES / "multi_technique.txt"

OSC_NAMES = [
    "Step time",
    "Angular frequency",
    "Oscillation strain",
    "Storage modulus",
    "Loss modulus",
    "Complex modulus",
    "Complex viscosity",
    "Dynamic viscosity",
    "Oscillation strain rate",
    "Status bits",
    "Date and time",
]
OSC_UNITS = ["s", "rad/s", "%", "Pa", "Pa", "Pa", "Pa.s", "Pa.s", "1/s", "", ""]


def osc_row(t: float, omega: float = 5.0, strain_percent: float = 1.0, gp: float = 10.0,
            gpp: float = 1000.0) -> list[str]:  # fmt: skip
    """A consistent oscillation data row (the identities hold)."""
    gs = math.hypot(gp, gpp)
    return [
        f"{t:g}",
        f"{omega:g}",
        f"{strain_percent:g}",
        f"{gp:.9g}",
        f"{gpp:.9g}",
        f"{gs:.9g}",
        f"{gs / omega:.9g}",
        f"{gpp / omega:.9g}",
        f"{strain_percent / 100 * omega:.9g}",
        "0xB6453",
        "6/26/2023 1:43:31 PM",
    ]


def osc_step(name: str = "Oscillation time", n: int = 3, **kw) -> StepTable:
    """An oscillation step of ``n`` consistent rows at 1 s intervals."""
    return StepTable(
        name, list(OSC_NAMES), list(OSC_UNITS), [osc_row(k + 1.0, **kw) for k in range(n)]
    )


def trios5_text(*steps: StepTable) -> str:
    """A small TRIOS 5 LIMS export holding ``steps``."""
    sections = {
        "Version": {"TA Instruments LIMS export format version": "0"},
        "Header": {"Document ID": "test"},
    }
    return format_trios5(sections, list(steps) or [osc_step()])


def line_of(text: str, needle: str, occurrence: int = 1) -> int:
    """1-based line of the ``occurrence``-th line starting with ``needle``."""
    seen = 0
    for number, line in enumerate(text.split("\n"), 1):
        if line.startswith(needle):
            seen += 1
            if seen == occurrence:
                return number
    raise AssertionError(f"{needle!r} not found")


def manifest_text(*entries: dict, patterns: str | None = None) -> str:
    """A manifest YAML with the given entries (defaults filled for the required keys)."""
    lines = ["manifest_version: 1"]
    if patterns is not None:
        lines.append(f"export_patterns: {patterns}")
    lines.append("exports:" if entries else "exports: []")
    for entry in entries:
        full = {
            "file": entry["file"],
            "sample": "test sample",
            "phi": 0.4,
            "eta0": 15.8,
            "temperature": 21.2,
            "particle_radius": 7.7e-6,
            **entry,
        }
        first = True
        for key, value in full.items():
            lines.append(f"  {'- ' if first else '  '}{key}: {value}")
            first = False
    return "\n".join(lines) + "\n"
