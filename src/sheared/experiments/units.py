"""Units of rheometer exports and their conversion to SI.

A unit string such as ``µN.m``, ``Pa.s²``, ``1/MPa``, ``N.m/rad`` or ``mrad/N.m`` is parsed into
a factor and an SI unit string (udunits/CF style: ``"N m"``, ``"Pa s2"``, ``"Pa-1"``), so that
``value_SI = factor * value``. Everything after a top-level ``/`` is the denominator, as TRIOS
writes it (``Pa/g.cm`` is Pa per g.cm); parentheses group.

Conventions:

* ``%`` is a fraction (factor 0.01, unit ``"1"``): a strain of 10 % becomes 0.1.
* ``g`` is gram-force, as on TA rheometers (torque in ``g.cm``, axial force in ``g``):
  1 g.cm = 9.80665e-5 N m.
* Angles become radians (``°`` -> ``rad``); ``Hz`` stays ``Hz``; ``min`` and ``h`` become ``s``.
* Temperatures in degrees Celsius stay in Celsius (``"degC"``, an SI derived unit): the paper and
  the manifest quote Celsius, and an affine shift would make ``1/K``-style compound units
  ambiguous. ``°C`` inside a compound unit is a temperature difference (factor 1).
* ``u``, ``µ`` (micro sign) and ``μ`` (Greek mu) all mean micro.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

# SI base dimensions tracked for sanity checks of columns: (m, kg, s, K). Radians count as
# dimensionless, as in SI, so rad/s and 1/s are both rates.
Dims = tuple[int, int, int, int]
DIMENSIONLESS: Dims = (0, 0, 0, 0)

_GRAM_FORCE = 9.80665e-3  # N

# symbol -> (factor to SI, SI symbol, dims, accepts an SI prefix)
_ATOMS: dict[str, tuple[float, str, Dims, bool]] = {
    "m": (1.0, "m", (1, 0, 0, 0), True),
    "g": (_GRAM_FORCE, "N", (1, 1, -2, 0), True),
    "s": (1.0, "s", (0, 0, 1, 0), True),
    "min": (60.0, "s", (0, 0, 1, 0), False),
    "h": (3600.0, "s", (0, 0, 1, 0), False),
    "N": (1.0, "N", (1, 1, -2, 0), True),
    "Pa": (1.0, "Pa", (-1, 1, -2, 0), True),
    "P": (0.1, "Pa s", (-1, 1, -1, 0), True),  # poise (cP = mPa s)
    "J": (1.0, "J", (2, 1, -2, 0), True),
    "rad": (1.0, "rad", DIMENSIONLESS, True),
    "°": (math.pi / 180.0, "rad", DIMENSIONLESS, False),
    "deg": (math.pi / 180.0, "rad", DIMENSIONLESS, False),
    "Hz": (1.0, "Hz", (0, 0, -1, 0), True),
    "K": (1.0, "K", (0, 0, 0, 1), False),
    "°C": (1.0, "degC", (0, 0, 0, 1), False),
    "degC": (1.0, "degC", (0, 0, 0, 1), False),
    "C": (1.0, "degC", (0, 0, 0, 1), False),
    "%": (0.01, "1", DIMENSIONLESS, False),
    "1": (1.0, "1", DIMENSIONLESS, False),
}

_PREFIXES = {
    "n": 1e-9,
    "u": 1e-6,
    "µ": 1e-6,
    "μ": 1e-6,
    "m": 1e-3,
    "c": 1e-2,
    "k": 1e3,
    "M": 1e6,
    "G": 1e9,
}

_SUPERSCRIPTS = str.maketrans("⁰¹²³⁴⁵⁶⁷⁸⁹⁻", "0123456789-")
_ATOM_RE = re.compile(r"^(?P<sym>[^\d^\-]+|1)(?:\^?(?P<exp>-?\d+))?$")


class UnitParseError(ValueError):
    """A unit string cannot be parsed; the message names the offending part."""


@dataclass(frozen=True)
class Unit:
    """A parsed unit.

    Attributes
    ----------
    text:
        The unit as written in the export (``""`` for none).
    factor:
        Multiply a value in this unit by ``factor`` to get it in ``si``.
    si:
        The SI unit in udunits/CF spelling (``"Pa s"``, ``"s-1"``, ``"1"``, ``"degC"``).
    dims:
        Exponents of (m, kg, s, K).
    """

    text: str
    factor: float
    si: str
    dims: Dims

    def to_si(self, values: np.ndarray | float) -> np.ndarray:
        """``values`` (in this unit) converted to SI, as float64."""
        return np.asarray(values, dtype=float) * self.factor


def parse_unit(text: str) -> Unit:
    """Parse a unit as written by TRIOS (or in brackets of a CSV header).

    Raises
    ------
    UnitParseError
        If a symbol is unknown or the expression is malformed.
    """
    cleaned = text.strip()
    if cleaned in ("", "-"):
        return Unit(text, 1.0, "1", DIMENSIONLESS)
    expr = cleaned.translate(_SUPERSCRIPTS).replace("·", ".").replace("*", ".")
    expr = re.sub(r"\s+", ".", expr)
    factor, exps, dims = _parse_quotient(expr, text)
    return Unit(text, factor, _si_string(exps), dims)


def _parse_quotient(expr: str, original: str) -> tuple[float, dict[str, int], Dims]:
    parts = _split_top(expr, "/", original)
    if len(parts) > 2:
        raise UnitParseError(f"unit '{original}': more than one '/' is ambiguous")
    factor, exps, dims = _parse_product(parts[0], original)
    if len(parts) == 2:
        f2, e2, d2 = _parse_product(parts[1], original)
        factor /= f2
        for sym, p in e2.items():
            exps[sym] = exps.get(sym, 0) - p
        dims = tuple(a - b for a, b in zip(dims, d2, strict=True))  # type: ignore[assignment]
    return factor, exps, dims


def _parse_product(expr: str, original: str) -> tuple[float, dict[str, int], Dims]:
    factor = 1.0
    exps: dict[str, int] = {}
    dims = [0, 0, 0, 0]
    for part in _split_top(expr, ".", original):
        if part.startswith("(") and part.endswith(")"):
            f, e, d = _parse_quotient(part[1:-1], original)
            power = 1
        else:
            f, e, d, power = _parse_atom(part, original)
        factor *= f**power
        for sym, p in e.items():
            exps[sym] = exps.get(sym, 0) + p * power
        for k in range(4):
            dims[k] += d[k] * power
    return factor, exps, (dims[0], dims[1], dims[2], dims[3])


def _split_top(expr: str, sep: str, original: str) -> list[str]:
    """Split at ``sep`` outside parentheses."""
    parts, depth, start = [], 0, 0
    for i, ch in enumerate(expr):
        if ch == "(":
            depth += 1
        elif ch == ")":
            depth -= 1
            if depth < 0:
                raise UnitParseError(f"unit '{original}': unbalanced parentheses")
        elif ch == sep and depth == 0:
            parts.append(expr[start:i])
            start = i + 1
    if depth:
        raise UnitParseError(f"unit '{original}': unbalanced parentheses")
    parts.append(expr[start:])
    if any(not p for p in parts):
        raise UnitParseError(f"unit '{original}': empty factor around '{sep}'")
    return parts


def _parse_atom(token: str, original: str) -> tuple[float, dict[str, int], Dims, int]:
    match = _ATOM_RE.match(token)
    if not match:
        raise UnitParseError(f"unit '{original}': cannot read '{token}'")
    sym, power = match["sym"], int(match["exp"] or 1)
    if sym in _ATOMS:
        factor, si, dims, _ = _ATOMS[sym]
    elif len(sym) > 1 and sym[0] in _PREFIXES and _ATOMS.get(sym[1:], (0, "", (), False))[3]:
        base_factor, si, dims, _ = _ATOMS[sym[1:]]
        factor = _PREFIXES[sym[0]] * base_factor
    else:
        raise UnitParseError(f"unit '{original}': unknown symbol '{sym}'")
    exps = {} if si == "1" else {s: 1 for s in si.split()}
    return factor, exps, dims, power


def _si_string(exps: dict[str, int]) -> str:
    words = [s if p == 1 else f"{s}{p}" for s, p in exps.items() if p != 0]
    return " ".join(words) or "1"
