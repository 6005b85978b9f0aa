"""The export columns the pipeline knows, by TRIOS name, with their kind and expected dimensions.

Columns not listed here are still read (numbers, status words or text, decided from their unit
and cells) and kept under a name derived from the original; the listed ones get a canonical
variable name, a long name and a check that their unit fits the quantity.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from sheared.experiments.units import DIMENSIONLESS, Dims

STRESS: Dims = (-1, 1, -2, 0)
VISCOSITY: Dims = (-1, 1, -1, 0)
TIME: Dims = (0, 0, 1, 0)
RATE: Dims = (0, 0, -1, 0)
TORQUE: Dims = (2, 1, -2, 0)
FORCE: Dims = (1, 1, -2, 0)
LENGTH: Dims = (1, 0, 0, 0)
TEMPERATURE: Dims = (0, 0, 0, 1)


@dataclass(frozen=True)
class Quantity:
    """A known column: canonical variable name, long name, kind and allowed dimensions.

    ``kind`` is ``"number"``, ``"status"`` (hex status words), ``"datetime"`` or ``"text"``.
    """

    name: str
    long_name: str
    kind: str = "number"
    dims: tuple[Dims, ...] = ()
    example_unit: str = ""


# TRIOS name, variable, long name, dimensions, example unit (for error messages)
_NUMBERS = [
    ("Run time", "run_time", "time since the start of the run", TIME, "s"),
    ("Step time", "step_time", "time since the start of the step", TIME, "s"),
    ("Time", "time", "time", TIME, "s"),
    ("Temperature", "temperature", "sample temperature", TEMPERATURE, "°C"),
    ("Angular frequency", "angular_frequency", "angular frequency omega", RATE, "rad/s"),
    ("Frequency", "frequency", "oscillation frequency", RATE, "Hz"),
    ("Oscillation strain", "strain_amplitude", "strain amplitude gamma0", DIMENSIONLESS, "%"),
    (
        "Oscillation strain (cmd)",
        "strain_amplitude_command",
        "commanded strain amplitude",
        DIMENSIONLESS,
        "%",
    ),
    ("Oscillation stress", "stress_amplitude", "stress amplitude", STRESS, "Pa"),
    ("Storage modulus", "storage_modulus", "storage modulus G'", STRESS, "Pa"),
    ("Loss modulus", "loss_modulus", "loss modulus G''", STRESS, "Pa"),
    ("Complex modulus", "complex_modulus", "complex modulus |G*|", STRESS, "Pa"),
    ("Complex viscosity", "complex_viscosity", "complex viscosity |eta*|", VISCOSITY, "Pa.s"),
    ("Dynamic viscosity", "dynamic_viscosity", "eta' = G''/omega", VISCOSITY, "Pa.s"),
    (
        "Out of phase component of η*",
        "out_of_phase_viscosity",
        "eta'' = G'/omega",
        VISCOSITY,
        "Pa.s",
    ),
    ("Phase angle", "phase_angle", "phase angle delta", DIMENSIONLESS, "°"),
    ("Tan(delta)", "tan_delta", "loss tangent tan(delta) = G''/G'", DIMENSIONLESS, ""),
    (
        "Oscillation strain rate",
        "strain_rate_amplitude",
        "strain-rate amplitude gamma0 omega",
        RATE,
        "1/s",
    ),
    ("Oscillation torque", "oscillation_torque", "torque amplitude", TORQUE, "g.cm"),
    ("Torque", "torque", "torque", TORQUE, "g.cm"),
    ("Shear rate", "shear_rate", "shear rate", RATE, "1/s"),
    ("Stress", "shear_stress", "shear stress", STRESS, "Pa"),
    ("Viscosity", "viscosity", "steady-shear viscosity", VISCOSITY, "Pa.s"),
    (
        "Normal stress difference N1",
        "first_normal_stress_difference",
        "first normal stress difference N1",
        STRESS,
        "Pa",
    ),
    ("Normal stress", "normal_stress", "normal stress", STRESS, "Pa"),
    ("Axial force", "axial_force", "axial force", FORCE, "N"),
    ("Gap", "gap", "gap", LENGTH, "mm"),
]
# TRIOS name, variable, long name, kind
_OTHERS = [
    ("Status bits", "status_bits", "instrument status word", "status"),
    ("Status bits 2", "status_bits_2", "second instrument status word", "status"),
    ("Date and time", "date_time", "date and time of the point", "datetime"),
    ("Torque transducer", "torque_transducer", "torque transducer", "text"),
    ("Normal transducer", "normal_transducer", "normal-force transducer", "text"),
    ("Termination reason", "termination_reason", "termination reason of the point", "text"),
]
#: Other spellings of a TRIOS name (other software versions, hand-made CSV files).
ALIASES = {
    "Out of phase component of eta*": "Out of phase component of η*",
    "First normal stress difference": "Normal stress difference N1",
    "N1": "Normal stress difference N1",
}

_TABLE: list[tuple[str, Quantity]] = [
    (trios, Quantity(var, long, "number", (dims,), unit))
    for trios, var, long, dims, unit in _NUMBERS
] + [(trios, Quantity(var, long, kind)) for trios, var, long, kind in _OTHERS]


def _key(name: str) -> str:
    return re.sub(r"\s+", " ", name.strip()).casefold()


_BY_NAME = {_key(name): quantity for name, quantity in _TABLE}
_BY_NAME.update({_key(alias): _BY_NAME[_key(target)] for alias, target in ALIASES.items()})


def lookup(column_name: str) -> Quantity | None:
    """The known quantity of an export column (case and spacing insensitive), or None."""
    return _BY_NAME.get(_key(column_name))


def variable_name(column_name: str) -> str:
    """A netCDF-safe variable name for a column the pipeline does not know."""
    slug = re.sub(r"[^0-9A-Za-z]+", "_", column_name.strip()).strip("_").lower()
    return f"col_{slug or 'unnamed'}"


#: Columns each protocol needs. Each entry lists alternatives; the first is the one named in
#: errors. ``frequency`` (Hz) stands in for a missing angular frequency.
REQUIRED = {
    "oscillation": (
        ("step_time", "time"),
        ("angular_frequency", "frequency"),
        ("strain_amplitude",),
        ("storage_modulus",),
        ("loss_modulus",),
    ),
    "steady_shear": (("shear_rate",), ("viscosity", "shear_stress")),
}

#: The TRIOS column name of each canonical quantity, for error messages.
TRIOS_NAME = {quantity.name: name for name, quantity in _TABLE}
