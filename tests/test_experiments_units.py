"""Unit parsing and conversion to SI of rheometer export units."""

from __future__ import annotations

import math

import pytest

from sheared.experiments.units import UnitParseError, parse_unit


@pytest.mark.parametrize(
    ("text", "factor", "si"),
    [
        ("%", 0.01, "1"),
        ("Pa", 1.0, "Pa"),
        ("kPa", 1e3, "Pa"),
        ("MPa", 1e6, "Pa"),
        ("Pa.s", 1.0, "Pa s"),
        ("Pa s", 1.0, "Pa s"),
        ("Pa·s", 1.0, "Pa s"),
        ("mPa.s", 1e-3, "Pa s"),
        ("cP", 1e-3, "Pa s"),
        ("rad/s", 1.0, "rad s-1"),
        ("1/s", 1.0, "s-1"),
        ("s^-1", 1.0, "s-1"),
        ("Hz", 1.0, "Hz"),
        ("s", 1.0, "s"),
        ("min", 60.0, "s"),
        ("g.cm", 9.80665e-5, "N m"),  # gram-force centimetre
        ("uN.m", 1e-6, "N m"),
        ("µN.m", 1e-6, "N m"),  # micro sign U+00B5, as TRIOS writes it
        ("μN.m", 1e-6, "N m"),  # Greek mu U+03BC
        ("mN.m", 1e-3, "N m"),
        ("°C", 1.0, "degC"),
        ("C", 1.0, "degC"),
        ("°", math.pi / 180.0, "rad"),
        ("µm", 1e-6, "m"),
        ("mm", 1e-3, "m"),
        ("N", 1.0, "N"),
        ("1/MPa", 1e-6, "Pa-1"),
        ("N.m/rad", 1.0, "N m rad-1"),
        ("Pa.s²", 1.0, "Pa s2"),
        ("1/K", 1.0, "K-1"),
        ("mrad/N.m", 1e-3, "rad N-1 m-1"),
        ("µN.m/(rad/s)", 1e-6, "N m rad-1 s"),
        ("", 1.0, "1"),
    ],
)
def test_known_units(text, factor, si):
    unit = parse_unit(text)
    assert unit.factor == pytest.approx(factor, rel=1e-12)
    assert unit.si == si
    assert unit.text == text


def test_conversion_of_values():
    assert parse_unit("%").to_si([10.0, 1.0]).tolist() == pytest.approx([0.1, 0.01])
    assert parse_unit("min").to_si(2.5) == pytest.approx(150.0)
    assert parse_unit("g.cm").to_si(0.108450026649023) == pytest.approx(1.0635314e-5, rel=1e-7)
    assert parse_unit("MPa").to_si(0.01836746484375) == pytest.approx(18367.46484375)


def test_dimensions_distinguish_quantities():
    assert parse_unit("Pa.s").dims == parse_unit("cP").dims == (-1, 1, -1, 0)
    assert parse_unit("g.cm").dims == parse_unit("uN.m").dims == (2, 1, -2, 0)
    assert parse_unit("rad/s").dims == parse_unit("1/s").dims == parse_unit("Hz").dims
    assert parse_unit("Pa").dims != parse_unit("Pa.s").dims


@pytest.mark.parametrize(
    ("text", "problem"),
    [
        ("furlong", "unknown symbol 'furlong'"),
        ("xPa", "unknown symbol 'xPa'"),
        ("Pa//s", "empty factor"),
        ("m/s/s", "more than one '/'"),
        ("(Pa", "unbalanced parentheses"),
    ],
)
def test_bad_units_are_named(text, problem):
    with pytest.raises(UnitParseError, match=problem):
        parse_unit(text)
