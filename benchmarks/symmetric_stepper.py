"""Creep of the absorbing state against the stepper: Heun against the trapezoidal rule.

Without attraction (Sr = inf) at gamma0 = 0.05 the exact dynamics from the authors' seed is
periodic, so any displacement between stroboscopic frames is numerical. The error that matters
is a creep (ballistic in the number of periods n), not a diffusion, so the floor is reported as
the relative mean-square displacement over n periods, MSD(n), with its growth exponent, and
the per-period step from the fit MSD(n) = (v n)^2. The same runs give eta' (the cost of the
taper and of the stepper in accuracy) and the CPU time per period.

A setting is STEPPER:SAMPLES:CG:TAPER (steps land on every sample, one step per sample).

Usage: NUMBA_NUM_THREADS=1 python benchmarks/symmetric_stepper.py [--periods 200] [--phi 0.4]
  [--settings heun:200:1e-7:0 trapezoidal:50:1e-9:0.02 ...] [--name NAME]
Writes results/benchmarks/NAME.json (default NAME: symmetric_stepper).
"""

from __future__ import annotations

import argparse
import math

import numpy as np
from _common import package_defaults, seed_run_config, timed_run, warm_up, write_result

from sheared.analysis.diffusion import stroboscopic_displacements

DEFAULT_SETTINGS = [
    "heun:200:1e-7:0",
    "heun:200:1e-7:0.02",
    "trapezoidal:50:1e-9:0.02",
    "trapezoidal:50:1e-10:0.02",
    "trapezoidal:50:1e-9:0",
    "trapezoidal:100:1e-9:0.02",
]


def relative_msd(ds, skip: int) -> np.ndarray:
    """MSD(n) / a_1^2 between frame ``skip`` and frame skip + n, the mean drift removed."""
    steps = stroboscopic_displacements(ds)["steps"].values[skip:]
    cumulative = np.cumsum(steps, axis=0)
    cumulative -= cumulative.mean(axis=1, keepdims=True)
    return np.mean(np.sum(cumulative**2, axis=2), axis=1)


def eta_prime(ds) -> float:
    """Storage-free viscosity eta' = <sigma_xy cos(omega t)> / (gamma0 omega / 2)-normalised."""
    stress = ds.stress.sel(component="xy").sum("contribution").values
    phase = ds.attrs["omega"] * ds.time.values
    keep = slice(1, None)
    return float(2 * np.mean(stress[keep] * np.cos(phase[keep])))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--settings", nargs="+", default=DEFAULT_SETTINGS)
    parser.add_argument("--periods", type=int, default=200)
    parser.add_argument("--phi", type=float, default=0.4, choices=[0.4, 0.5])
    parser.add_argument("--skip", type=int, default=3, help="transient periods left out")
    parser.add_argument("--name", default="symmetric_stepper")
    args = parser.parse_args()
    default, _ = package_defaults("implicit")
    warm_up()
    gamma0 = 0.05
    period = 2 * math.pi * gamma0
    cases = []
    for text in args.settings:
        stepper, samples, cg, taper = text.split(":")
        samples, cg, taper = int(samples), float(cg), float(taper)
        integrator = {
            **default,
            "stepper": stepper,
            "cg_tolerance": cg,
            "tolerance": 1.0,
            "dt_max": 1.0001 * period / samples,
        }
        config = seed_run_config("inf", gamma0, args.periods, integrator, samples, phi=args.phi)
        config["lubrication_taper"] = taper
        cpu, ds = timed_run(config)
        msd = relative_msd(ds, args.skip)
        n = np.arange(1, msd.size + 1)
        fit = slice(msd.size // 10, None)
        exponent = float(np.polyfit(np.log(n[fit]), np.log(msd[fit]), 1)[0])
        speed = float(np.sqrt(np.mean(msd[fit] / n[fit] ** 2)))
        case = {
            "setting": text,
            "stepper": stepper,
            "samples_per_period": samples,
            "cg_tolerance": cg,
            "lubrication_taper": taper,
            "periods": args.periods,
            "cpu_s_per_period": cpu / args.periods,
            "msd_1": float(msd[0]),
            "msd_last": float(msd[-1]),
            "msd_last_n": int(n[-1]),
            "msd_growth_exponent": exponent,
            "creep_per_period_a1": speed,
            "msd_extrapolated_1000": (speed * 1000) ** 2,
            "eta_prime": eta_prime(ds),
            "max_active_fraction": float(ds.active.values.astype(bool).mean(axis=1).max()),
            "min_gap": float(ds.min_gap.values.min()),
        }
        cases.append(case)
        print({k: case[k] for k in ("setting", "cpu_s_per_period", "msd_last",
                                    "msd_growth_exponent", "creep_per_period_a1", "eta_prime",
                                    "max_active_fraction")}, flush=True)  # fmt: skip
    write_result(
        args.name,
        {"phi": args.phi, "gamma0": gamma0, "Sr": "inf", "skip": args.skip, "cases": cases},
    )


if __name__ == "__main__":
    main()
