"""What particle inertia changes in the attraction onset (issue #13, experiment 3).

The authors run St = 0.005; the overdamped model keeps a contact-free state absorbing, so its
D^inf sits at the numerical floor and attraction alone has to close gaps, which takes ~240 Sr
periods (attraction_onset.py). With inertia the dynamics is irreversible by itself: particles
lag the flow reversal, collide and diffuse at Sr = inf. This runs the authors' phi seed (N =
500, gamma0 = 0.05, mu_c = 0.5; with --N, a seeded random packing of N spheres) with the
overdamped scheme (creep-free trapezoidal settings) and with the implicit-inertia scheme at St
= --st, at Sr = inf and the --sr values, for --periods periods each, and records per period the
active fraction f_a (particles with a contact, h < 0), the contacts per sample and the
stroboscopic MSD; per run the first contact period, the diffusivity D = MSD per period / (2 d)
over the last half (a_1^2 per period, d = 3) and its ratio to the Sr = inf run of the same
scheme, eta' and eta''.

Usage: NUMBA_NUM_THREADS=1 python benchmarks/inertia_onset.py [--periods 200]
  [--sr 100 10] [--st 0.005] [--phi 0.4] [--steps 100] [--N 500]
Writes results/benchmarks/inertia_onset.json and inertia_onset.pdf/png.
"""

from __future__ import annotations

import argparse
import math

import numpy as np
from _common import (
    RESULTS,
    active_per_period,
    machine,
    msd_per_period,
    run_or_reuse,
    save_plot,
    seed_run_config,
    warm_up,
    write_result,
)

RUNS = RESULTS / "inertia_onset"
GAMMA0 = 0.05
SAMPLES = 50


def overdamped(period_skipping: bool = False) -> dict:
    """The creep-free overdamped settings (docs/integrators.md, trapezoidal stepper), with or
    without envelope following of the contact-free periods."""
    integrator = {
        "scheme": "implicit",
        "stepper": "trapezoidal",
        "tolerance": 1.0,
        "dt_max": 1.0001 * 2 * math.pi * GAMMA0 / SAMPLES,
        "cg_tolerance": 1e-9,
    }
    if period_skipping:
        integrator["period_skipping"] = {"enabled": True}
    return integrator


def inertial(st: float, steps: int) -> dict:
    return {
        "scheme": "implicit_inertial",
        "St": st,
        "stepper": "heun",
        "tolerance": 1.0,
        "dt_max": 1.0001 * 2 * math.pi * GAMMA0 / steps,
        "cg_tolerance": 1e-8,
    }


def _nan_to_none(values) -> list:
    """A JSON list with null where a period was extrapolated."""
    return [None if math.isnan(v) else float(v) for v in np.asarray(values, dtype=float)]


def summarise(ds, name: str, sr: str, cpu: float) -> dict:
    per = int(ds.attrs["samples_per_period"])
    periods = ds.sizes["sample"] // per
    fraction, onset = active_per_period(ds)
    # Extrapolated periods (period skipping) hold NaN frames and stresses: averages below run
    # over the simulated periods only, and the MSD only over steps between two simulated frames.
    extrapolated = ds.period_extrapolated.values.astype(bool)
    fraction = np.where(extrapolated, np.nan, fraction)
    msd = msd_per_period(ds)
    half = len(msd) // 2
    contacts = ds.n_contacts.values.reshape(periods, per).mean(axis=1)
    contacts = np.where(extrapolated, np.nan, contacts)
    # skipna=False: an extrapolated sample's NaN contributions must not sum to a zero stress
    shear = ds.stress.sel(component="xy").sum("contribution", skipna=False).values
    phase = float(ds.attrs["omega"]) * ds.time.values
    late = slice(half * per, None)
    any_contact = np.flatnonzero(fraction > 0)
    return {
        "name": name,
        "Sr": sr,
        "periods": periods,
        "first_contact_period": int(any_contact[0] + 1) if any_contact.size else None,
        "onset_after_contact_free_period": None if math.isnan(onset) else float(onset),
        "active_fraction": _nan_to_none(fraction),
        "active_fraction_late": float(np.nanmean(fraction[half:])),
        "contacts_per_sample": _nan_to_none(contacts),
        "msd_per_period": _nan_to_none(msd),
        "diffusivity_late": float(np.nanmean(msd[half:]) / 6.0),
        "eta_prime_late": float(2 * np.nanmean(shear[late] * np.cos(phase[late]))),
        "eta_double_prime_late": float(2 * np.nanmean(shear[late] * np.sin(phase[late]))),
        "periods_extrapolated": int(extrapolated.sum()),
        "periods_extrapolated_late": int(extrapolated[half:].sum()),
        "cpu_s_per_period": cpu / periods,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--periods", type=int, default=200)
    parser.add_argument("--sr", type=float, nargs="+", default=[100.0, 10.0])
    parser.add_argument("--st", type=float, default=0.005)
    parser.add_argument("--phi", type=float, choices=[0.4, 0.5], default=0.4)
    parser.add_argument("--steps", type=int, default=100, help="inertial steps per period")
    parser.add_argument(
        "--N",
        type=int,
        default=500,
        help="500: the authors' seed; otherwise a seeded random packing of N spheres",
    )
    parser.add_argument("--schemes", default="inertial,overdamped")
    parser.add_argument(
        "--taper",
        type=float,
        default=0.02,
        help="lubrication_taper of the inertial runs (0 = the authors' jump at h_outer, whose "
        "crossings kick the inertial velocities: at 100 steps per period the MSD is then 1.7 "
        "times Verlet's, against 1.0 with the taper; the overdamped runs always use 0.02)",
    )
    parser.add_argument(
        "--period-skipping",
        action="store_true",
        help="envelope following of the overdamped runs' contact-free periods "
        "(integrator.period_skipping; onsets as brute force's, benchmarks/long_runs.py)",
    )
    parser.add_argument(
        "--merge",
        default="",
        help="an earlier result file of this script (same phi, N, packing, gamma0, St, steps, "
        "taper, samples) whose runs of the schemes not run now are kept in the output, with "
        "its machine record under merged_from",
    )
    parser.add_argument("--name", default="inertia_onset", help="result file name")
    parser.add_argument(
        "--no-control",
        action="store_true",
        help="skip the Sr = inf runs (another process makes them; ratios are then not given)",
    )
    args = parser.parse_args()
    warm_up()
    srs = ([] if args.no_control else ["inf"]) + [f"{v:g}" for v in args.sr]
    runs = []
    for scheme in args.schemes.split(","):
        integrator = (
            inertial(args.st, args.steps)
            if scheme == "inertial"
            else overdamped(args.period_skipping)
        )
        taper = 0.02 if scheme == "overdamped" else args.taper
        for sr in srs:
            value = "inf" if sr == "inf" else float(sr)
            config = seed_run_config(
                value, GAMMA0, args.periods, integrator, SAMPLES, args.phi, args.N
            )
            config["lubrication_taper"] = taper
            tag = f"{scheme}_phi{args.phi}_Sr{sr}_P{args.periods}" + (
                f"_N{args.N}" if args.N != 500 else ""
            )
            if scheme == "overdamped" and args.period_skipping:
                tag += "_skip"
            if scheme == "inertial":
                tag += f"_St{args.st}_n{args.steps}" + (
                    f"_taper{args.taper:g}" if args.taper else ""
                )
            ds, cpu = run_or_reuse(RUNS, tag, config)
            row = summarise(ds, scheme, sr, cpu)
            print(
                f"{tag}: first contact {row['first_contact_period']}, f_a(late) "
                f"{row['active_fraction_late']:.4f}, D(late) {row['diffusivity_late']:.3e}, "
                f"eta' {row['eta_prime_late']:.4f}, eta'' {row['eta_double_prime_late']:.4f}",
                flush=True,
            )
            runs.append(row)
    merged_from = None
    if args.merge:
        runs, merged_from = merge_runs(args, runs)
    for row in runs:
        control = next((r for r in runs if r["name"] == row["name"] and r["Sr"] == "inf"), None)
        if control is None:
            row["diffusivity_ratio"] = row["active_fraction_ratio"] = None
            continue
        d_inf = control["diffusivity_late"]
        row["diffusivity_ratio"] = row["diffusivity_late"] / d_inf if d_inf > 0 else None
        f_inf = control["active_fraction_late"]
        row["active_fraction_ratio"] = row["active_fraction_late"] / f_inf if f_inf > 0 else None
    write_result(
        args.name,
        {
            "description": __doc__.splitlines()[0],
            "phi": args.phi,
            "N": args.N,
            "packing": "authors' seed" if args.N == 500 else "random, seed 2, min gap 0.01",
            "gamma0": GAMMA0,
            "St": args.st,
            "inertial_steps_per_period": args.steps,
            "inertial_lubrication_taper": args.taper,
            "samples_per_period": SAMPLES,
            "overdamped_period_skipping": args.period_skipping,
            "runs": runs,
            "merged_from": merged_from,
            "machine": machine(),
        },
    )
    plot(runs, args.name)


def merge_runs(args: argparse.Namespace, runs: list[dict]) -> tuple[list[dict], dict]:
    """The runs of ``args.merge`` whose scheme was not run now, before ``runs``; refuses a file
    made with other settings (their runs would not be comparable)."""
    import hashlib
    import json
    from pathlib import Path

    path = Path(args.merge)
    data = json.loads(path.read_text())
    expected = {
        "phi": args.phi,
        "N": args.N,
        "gamma0": GAMMA0,
        "St": args.st,
        "inertial_steps_per_period": args.steps,
        "inertial_lubrication_taper": args.taper,
        "samples_per_period": SAMPLES,
    }
    for key, value in expected.items():
        if data.get(key) != value:
            raise SystemExit(
                f"{path}: {key} = {data.get(key)!r}, this run has {value!r}; not merged"
            )
    now = {row["name"] for row in runs}
    kept = [row for row in data["runs"] if row["name"] not in now]
    record = {
        "file": str(path),
        "sha256": hashlib.sha256(path.read_bytes()).hexdigest(),
        "schemes": sorted({row["name"] for row in kept}),
        "machine": data.get("machine"),
    }
    return kept + runs, record


def plot(runs: list[dict], name: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6), constrained_layout=True)
    for row in runs:
        style = "-" if row["name"] == "inertial" else "--"
        label = f"{row['name']}, Sr {row['Sr']}"
        periods = np.arange(1, row["periods"] + 1)
        fraction = np.array(row["active_fraction"], dtype=float)  # None (extrapolated) -> NaN
        msd = np.array(row["msd_per_period"], dtype=float)
        axes[0].plot(periods, fraction, style, label=label)
        axes[1].semilogy(periods[1:], np.maximum(msd[1:], 1e-20), style)
    axes[0].set_xlabel("period")
    axes[0].set_ylabel("active fraction f_a (contact in the period)")
    axes[1].set_xlabel("period")
    axes[1].set_ylabel("stroboscopic MSD per period (a_1^2)")
    axes[0].legend(fontsize=7)
    fig.suptitle("inertia (St > 0) against the overdamped model: contacts and diffusion")
    save_plot(fig, name)


if __name__ == "__main__":
    main()
