#!/usr/bin/env python3
"""Generate the synthetic demonstration data set (synthetic demonstration data, not the seed
paper's measurements) as TA Instruments TRIOS 5 LIMS text exports.

Usage (from the repository root, with the package installed)::

    python data/experiments/generate_synthetic.py            # rewrite data/experiments/*.txt
    python data/experiments/generate_synthetic.py --check    # fail if the files are stale
    python data/experiments/generate_synthetic.py -o /tmp/x  # write elsewhere

The model (equations in data/README.md, parameters in synthetic_model.yaml):

* steady shear: eta_R = (1 - phi/phi_max)^(-[eta] phi_max) (Krieger-Dougherty), independent of
  the rate; N1 = n1_ratio(phi) * eta_R eta0 gdot, negative and linear in the rate;
* oscillation, steady state: eta'_R = P(phi) [1 + (r_c/r)^n]^(alpha(phi)/n) with r = gamma0
  omega and P = plateau_ratio * eta_R: a power law ~ r^-alpha below the onset r_c and a
  rate-independent plateau above it; eta''_R = loss_ratio * eta'_R;
* slow evolution: both multiplied by 1 + amplitude * exp(-gamma_tot/g_relax(gamma0)), with
  gamma_tot = 4 gamma0 n_cyc and g_relax = gamma_relax (gamma0/gamma0_ref)^exponent;
* measurement noise: Gaussian, from numpy's default_rng(seed), drawn in a fixed order, so the
  output is byte-for-byte deterministic.

Every derived column (|G*|, eta*, eta', eta'', tan(delta), phase angle, strain rate, stress,
torque) is computed from the noisy G', G'' and strain, so the rheometric identities hold as on
a real instrument. Recovering A ~ 4e-19 J from these files checks the pipeline, not the
physics: the onset was put into the model (onset_rate = 92.5 1/s).
"""

from __future__ import annotations

import argparse
import datetime as dt
import math
import sys
from pathlib import Path

import numpy as np
import yaml

from sheared.experiments.trios_writer import StepTable, format_trios5

HERE = Path(__file__).resolve().parent
GRAM_FORCE_CM = 9.80665e-5  # N m per g.cm

OSC_COLUMNS = [
    ("Run time", "s"),
    ("Step time", "s"),
    ("Temperature", "°C"),
    ("Angular frequency", "rad/s"),
    ("Oscillation strain", "%"),
    ("Oscillation stress", "Pa"),
    ("Oscillation torque", "g.cm"),
    ("Storage modulus", "Pa"),
    ("Loss modulus", "Pa"),
    ("Complex modulus", "Pa"),
    ("Complex viscosity", "Pa.s"),
    ("Dynamic viscosity", "Pa.s"),
    ("Out of phase component of η*", "Pa.s"),
    ("Phase angle", "°"),
    ("Tan(delta)", ""),
    ("Oscillation strain rate", "1/s"),
    ("Status bits", ""),
    ("Date and time", ""),
]
STEADY_COLUMNS = [
    ("Run time", "s"),
    ("Step time", "s"),
    ("Temperature", "°C"),
    ("Shear rate", "1/s"),
    ("Stress", "Pa"),
    ("Viscosity", "Pa.s"),
    ("Normal stress difference N1", "Pa"),
    ("Torque", "g.cm"),
    ("Status bits", ""),
    ("Date and time", ""),
]
STATUS_WORD = "0x1A453"


def num(value: float) -> str:
    """A cell as TRIOS writes it, shortened to 6 significant digits to keep the files small."""
    return f"{value:.6G}"


def trios_datetime(when: dt.datetime) -> str:
    """'6/26/2023 1:43:31 PM': TRIOS's US date format, without zero padding."""
    hour = when.hour % 12 or 12
    half = "AM" if when.hour < 12 else "PM"
    return f"{when.month}/{when.day}/{when.year} {hour}:{when.minute:02d}:{when.second:02d} {half}"


def krieger_dougherty(phi: float, model: dict) -> float:
    """Steady-shear relative viscosity eta_R(phi) of the model."""
    s = model["steady"]
    return (1.0 - phi / s["phi_max"]) ** (-s["intrinsic_viscosity"] * s["phi_max"])


def steady_state_eta_prime_r(phi: float, rate: np.ndarray | float, model: dict) -> np.ndarray:
    """Steady-state eta'_R(phi, r = gamma0 omega) of the model (no transient, no noise)."""
    o = model["oscillation"]
    plateau = o["plateau_ratio"] * krieger_dougherty(phi, model)
    n = o["sharpness"]
    ratio = o["onset_rate"] / np.asarray(rate, dtype=float)
    return plateau * (1.0 + ratio**n) ** (o["alpha"][phi] / n)


def relaxation_strain(gamma0: float, model: dict) -> float:
    """g_relax(gamma0): accumulated strain of the slow evolution."""
    t = model["oscillation"]["transient"]
    return t["gamma_relax"] * (gamma0 / t["gamma0_ref"]) ** t["exponent"]


def stress_constant(model: dict) -> float:
    """Pa per N m of a cone and plate: 3 / (2 pi R^3)."""
    radius = model["geometry"]["cone_diameter"] / 2.0
    return 3.0 / (2.0 * math.pi * radius**3)


class Clock:
    """Run time and wall-clock date of the synthetic test, advanced step by step."""

    def __init__(self, start: str) -> None:
        self.start = dt.datetime.fromisoformat(start)
        self.run_time = 0.0

    def date(self, run_time: float) -> str:
        return trios_datetime(self.start + dt.timedelta(seconds=round(run_time)))


def steady_step(phi: float, model: dict, rng: np.random.Generator, clock: Clock) -> StepTable:
    """The steady-rate sweep of one sample."""
    s, noise = model["steady"], model["noise"]
    eta0, temp = model["fluid"]["eta0"], model["fluid"]["temperature"]
    rates = np.geomspace(
        s["shear_rates"]["first"], s["shear_rates"]["last"], s["shear_rates"]["points"]
    )
    eta_r = krieger_dougherty(phi, model)
    rows = []
    for k, rate in enumerate(rates):
        step_time = (k + 1) * s["point_duration"]
        visc = eta0 * eta_r * (1.0 + noise["viscosity"] * rng.standard_normal())
        stress = visc * rate
        n1 = s["n1_ratio"][phi] * eta0 * eta_r * rate + noise["n1_absolute"] * rng.standard_normal()
        temperature = temp + noise["temperature_absolute"] * rng.standard_normal()
        run_time = clock.run_time + step_time
        torque = stress / stress_constant(model) / GRAM_FORCE_CM
        values = [run_time, step_time, temperature, rate, stress, visc, n1, torque]
        rows.append([*map(num, values), STATUS_WORD, clock.date(run_time)])
    clock.run_time += len(rates) * s["point_duration"]
    return StepTable(
        f"Flow sweep ({temp:.1f} °C)",
        [c for c, _ in STEADY_COLUMNS],
        [u for _, u in STEADY_COLUMNS],
        rows,
    )


def time_sweep_step(
    index: int,
    phi: float,
    gamma0: float,
    omega: float,
    model: dict,
    rng: np.random.Generator,
    clock: Clock,
) -> StepTable:
    """One oscillatory time sweep at (phi, gamma0, omega)."""
    o, noise = model["oscillation"], model["noise"]
    eta0, temp = model["fluid"]["eta0"], model["fluid"]["temperature"]
    clock.run_time += o["preshear"]["duration"]
    times = o["duration"] * np.arange(1, o["points"] + 1) / o["points"]
    gamma_tot = 4.0 * gamma0 * omega * times / (2.0 * math.pi)
    evolution = 1.0 + o["transient"]["amplitude"] * np.exp(
        -gamma_tot / relaxation_strain(gamma0, model)
    )
    eta_p = steady_state_eta_prime_r(phi, gamma0 * omega, model) * evolution
    eta_pp = o["loss_ratio"] * eta_p
    rows = []
    for k, step_time in enumerate(times):
        g2 = eta0 * omega * eta_p[k] * (1.0 + noise["loss_modulus"] * rng.standard_normal())
        g1 = eta0 * omega * eta_pp[k] * (1.0 + noise["storage_modulus"] * rng.standard_normal())
        strain = gamma0 * (1.0 + noise["strain"] * rng.standard_normal())
        temperature = temp + noise["temperature_absolute"] * rng.standard_normal()
        gstar = math.hypot(g1, g2)
        stress = gstar * strain
        run_time = clock.run_time + step_time
        torque = stress / stress_constant(model) / GRAM_FORCE_CM
        phase = math.degrees(math.atan2(g2, g1))
        values = [run_time, step_time, temperature, omega, 100.0 * strain, stress, torque, g1, g2]
        values += [gstar, gstar / omega, g2 / omega, g1 / omega, phase, g2 / g1, strain * omega]
        rows.append([*map(num, values), STATUS_WORD, clock.date(run_time)])
    clock.run_time += o["duration"]
    name = f"Oscillation time - {index}: {100 * gamma0:g} %, {omega:g} rad/s ({temp:.1f} °C)"
    return StepTable(name, [c for c, _ in OSC_COLUMNS], [u for _, u in OSC_COLUMNS], rows)


def header(phi: float, model: dict, steps: list[StepTable]) -> dict[str, dict[str, str]]:
    """Header sections of a TRIOS 5 LIMS export, carrying the synthetic-data label."""
    label, o = model["label"], model["oscillation"]
    geom = model["geometry"]
    start = dt.datetime.fromisoformat(model["start_time"])
    rates = model["steady"]["shear_rates"]
    procedure = {
        "Step 1": f"Flow sweep: shear rate {rates['first']:g} to {rates['last']:g} 1/s, "
        f"{rates['points']} points, logarithmic, {model['steady']['point_duration']:g} s per point"
    }
    for k, step in enumerate(steps[1:], 2):
        procedure[f"Step {k}"] = (
            f"Conditioning-Sample: preshear {o['preshear']['rate']:g} 1/s for "
            f"{o['preshear']['duration']:g} s; then {step.name.split(' (')[0]}, duration "
            f"{o['duration']:g} s, {o['points']} points"
        )
    return {
        "Version": {"TA Instruments LIMS export format version": "0"},
        "Header": {
            "Document ID": label,
            "File path": f"synthetic_phi{round(100 * phi)}.txt",
            "Instrument serial number": "synthetic",
            "Instrument name": "synthetic ARES-G2",
            "Logged-in user at run start": "data/experiments/generate_synthetic.py",
            "Run date": f"{start.month}/{start.day}/{start.year}",
        },
        "Sample": {
            "Name": f"{label}: phi = {100 * phi:g} % spheres in a Newtonian fluid",
            "Operator": "generate_synthetic.py",
            "Project": "sheared",
            "Notes": (
                f"{label}. Generated from data/experiments/synthetic_model.yaml (seed "
                f"{model['seed']}); recovering A ~ 4e-19 J from it checks the pipeline, not "
                "the physics."
            ),
            "File name": f"synthetic_phi{round(100 * phi)}.txt",
        },
        "Geometry": {},
        "Geometry: Standard": {
            "Name": f"{1000 * geom['cone_diameter']:g} mm cone and plate (synthetic)",
            "Diameter": f"{1000 * geom['cone_diameter']:.1f} mm",
            "Cone angle": f"{geom['cone_angle']:g} rad",
            "Material": "synthetic",
        },
        "Procedure": {"Procedure name": "synthetic demonstration: flow sweep and time sweeps"},
        "Procedure: Steps": procedure,
        "Parameters": {},
        "Parameters: File Parameters": {
            "Name": label,
            "Instrument type": "AresG2",
            "Trios version": "none (written by generate_synthetic.py)",
            "Run date": trios_datetime(start),
        },
    }


def generate(model: dict) -> dict[str, str]:
    """File name -> text of every synthetic export."""
    rng = np.random.default_rng(model["seed"])
    o = model["oscillation"]
    files = {}
    for phi in model["volume_fractions"]:
        clock = Clock(model["start_time"])
        steps = [steady_step(phi, model, rng, clock)]
        index = 1
        for omega in o["angular_frequencies"]:
            for gamma0 in o["amplitudes"]:
                steps.append(time_sweep_step(index, phi, gamma0, omega, model, rng, clock))
                index += 1
        files[f"synthetic_phi{round(100 * phi)}.txt"] = format_trios5(
            header(phi, model, steps), steps
        )
    return files


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--model", type=Path, default=HERE / "synthetic_model.yaml")
    parser.add_argument("-o", "--output-dir", type=Path, default=HERE)
    parser.add_argument(
        "--check", action="store_true", help="compare with the files on disk instead of writing"
    )
    args = parser.parse_args(argv)
    model = yaml.safe_load(args.model.read_text(encoding="utf-8"))
    files = generate(model)
    stale = []
    for name, text in files.items():
        path = args.output_dir / name
        data = text.encode("utf-8")
        if args.check:
            if not path.is_file() or path.read_bytes() != data:
                stale.append(name)
            continue
        args.output_dir.mkdir(parents=True, exist_ok=True)
        path.write_bytes(data)
        print(f"wrote {path} ({len(data) / 1024:.0f} KiB)")
    if stale:
        print(f"stale synthetic files: {', '.join(stale)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
