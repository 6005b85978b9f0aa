"""The implicit-inertia scheme against the reference integrator (velocity Verlet at its
converged dt) on the quantities inertia produces.

Cases (``--cases`` phi:St:Sr[:N[:taper[:pre]]]): the authors' seeds (N = 500, mu_c = 0.5)
or seeded random packings of N spheres, gamma0 = 0.05, ``--periods`` periods (default 20),
with the authors' lubrication cutoff (a jump at h_outer, taper 0) or a tapered one; ``pre`` > 0
starts both schemes from the packing after that many strain units of overdamped steady shear,
a state with contacts every period (the only way to compare contact rates within 20 periods:
neither scheme makes a contact from the fresh packings in that time). The default set covers
phi = 0.40 and 0.50, St = 0.005 and 0.01, Sr = inf and 10 on the authors' seeds, and N = 100
packings with and without the taper and pre-sheared (a Verlet period costs ~21 s at N = 500
and ~4 s at N = 100 on an idle core, 50-65 s and ~10 s at load 2-4). Per case the reference
(verlet, dt = 1e-6) and the implicit_inertial scheme at a ladder of steps per period (the
work-precision curve; the compared setting is ``--compare`` steps per period). Quantities
(all after the first ``--skip`` periods, the start-up transient from affine velocities):
eta' and eta'' (projection of the total shear stress), the stroboscopic MSD per period, the
active fraction f_a (particles with a contact in the period) and the contacts per sample,
the worst per-period energy imbalance; the CPU seconds per period of both, measured in the same
run (reused runs keep the CPU seconds they were measured with, see _common.run_or_reuse).

Usage: NUMBA_NUM_THREADS=1 python benchmarks/inertia.py [--cases 0.4:0.005:inf,0.5:0.01:10:100:0.02]
Writes results/benchmarks/inertia.json and inertia.pdf/png (error against CPU per period).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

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

RUNS = RESULTS / "inertia"
GAMMA0 = 0.05
SAMPLES = 50
DEFAULT_CASES = (
    "0.4:0.005:inf,0.5:0.005:inf,0.4:0.005:10,0.4:0.01:inf,0.5:0.01:10,"
    "0.4:0.005:inf:100,0.4:0.005:inf:100:0.02,0.4:0.005:10:100:0.02:3"
)
#: the issue's agreement targets (relative errors)
TARGETS = {
    "eta_prime": 0.002,
    "eta_double_prime": 0.05,
    "msd_per_period": 0.20,
    "active_fraction": 0.20,
    "contacts_per_sample": 0.20,
}


def verlet() -> dict:
    return {"scheme": "verlet", "dt": 1e-6}


def implicit_inertial(steps_per_period: int, stepper: str, cg_tolerance: float = 1e-8) -> dict:
    # tolerance 1 leaves dt_max in charge: a fixed number of equal steps per period
    return {
        "scheme": "implicit_inertial",
        "stepper": stepper,
        "tolerance": 1.0,
        "dt_max": 1.0001 * 2 * math.pi * GAMMA0 / steps_per_period,
        "cg_tolerance": cg_tolerance,
    }


def case_run_config(
    sr, phi: float, n: int, taper: float, periods: int, integrator: dict, pre: int = 0
) -> dict:
    """N = 500: the authors' seed at ``phi``; otherwise a seeded random packing of N spheres
    (smallest gap 0.01, packing seed 2). ``taper``: lubrication_taper (0 = the authors' jump
    of the lubrication cutoff). ``pre`` > 0: start instead from that packing after ``pre``
    strain units of overdamped steady shear at the same Hamaker constant (sheared.preshear),
    made once and shared by both schemes, so that they start from one contact-rich state."""
    config = seed_run_config(sr, GAMMA0, periods, integrator, SAMPLES, phi, n)
    config["lubrication_taper"] = taper
    if pre:
        config["initial"] = {"packing": "file", "file": str(pre_sheared_seed(config, pre))}
        config.pop("seed", None)
    return config


def pre_sheared_seed(config: dict, strain: int) -> Path:
    """The seed file of ``config``'s packing after ``strain`` units of overdamped steady shear
    (kept in the runs folder, named by the steady run's config hash)."""
    from sheared.packing import Packing, write_seed_file
    from sheared.preshear import pre_shear_config
    from sheared.provenance import config_sha256
    from sheared.simulation import load_run_config, simulate

    overdamped = {**config, "integrator": {"scheme": "implicit"}}
    overdamped["initial"] = {**config["initial"], "pre_shear_strain": strain}
    steady = load_run_config(pre_shear_config(load_run_config(overdamped)))
    path = RUNS / f"preshear_{config_sha256(steady)[:12]}.dat"
    if not path.exists():
        import xarray as xr

        RUNS.mkdir(parents=True, exist_ok=True)
        run = path.with_suffix(".nc")
        simulate(steady, run)
        with xr.open_dataset(run) as ds:
            packing = Packing(
                positions=ds.final_position.values.copy(),
                radii=ds.radius.values.copy(),
                box_length=float(ds.attrs["box_length"]),
            )
        write_seed_file(packing, path)
    return path


def measure(ds, skip: int) -> dict:
    """The compared quantities of one run, and the standard errors of the per-period ones."""
    per = int(ds.attrs["samples_per_period"])
    shear = ds.stress.sel(component="xy").sum("contribution").values
    phase = float(ds.attrs["omega"]) * ds.time.values
    keep = slice(skip * per, None)
    eta1 = 2 * np.mean(shear[keep] * np.cos(phase[keep]))
    eta2 = 2 * np.mean(shear[keep] * np.sin(phase[keep]))
    msd = msd_per_period(ds)[skip:]
    fraction, onset = active_per_period(ds)
    fraction = fraction[skip:]
    contacts = ds.n_contacts.values[keep]
    imbalance = np.abs(ds.energy_imbalance.values)

    def sem(x):
        return float(np.std(x, ddof=1) / math.sqrt(len(x))) if len(x) > 1 else math.nan

    return {
        "eta_prime": float(eta1),
        "eta_double_prime": float(eta2),
        "msd_per_period": float(np.mean(msd)),
        "msd_per_period_sem": sem(msd),
        "active_fraction": float(np.mean(fraction)),
        "active_fraction_sem": sem(fraction),
        "contacts_per_sample": float(np.mean(contacts)),
        "first_contact_period": None if math.isnan(onset) else float(onset),
        "energy_imbalance_worst": float(np.nanmax(imbalance)),
        "max_overlap": float(ds.max_overlap.max()),
    }


def relative_error(value: float, reference: float) -> float:
    """|value - reference| / |reference|; 0 when both are zero (e.g. no contacts in either)."""
    if reference == 0:
        return 0.0 if value == 0 else math.inf
    return abs(value - reference) / abs(reference)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--cases",
        default=DEFAULT_CASES,
        help="phi:St:Sr[:N[:taper[:pre]]],... (Sr may be inf; N = 500 the authors' seed; pre: "
        "strain units of overdamped steady pre-shear of the start, shared by both schemes)",
    )
    parser.add_argument("--periods", type=int, default=20)
    parser.add_argument("--skip", type=int, default=2)
    parser.add_argument(
        "--ladder", default="50,100,200,400", help="steps per period (at least the samples, 50)"
    )
    parser.add_argument("--compare", type=int, default=400)
    parser.add_argument(
        "--timing-periods",
        type=int,
        default=1,
        help="periods of the back-to-back cost measurement (0: none)",
    )
    parser.add_argument(
        "--timing-case",
        default="0.4:0.005:inf",
        help="the case (as in --cases) of the back-to-back cost measurement",
    )
    parser.add_argument(
        "--preconditioners",
        default="incomplete_cholesky,block_jacobi",
        help="implicit_inertial preconditioners of the back-to-back cost measurement; the "
        "cases use the first",
    )
    parser.add_argument("--stepper", default="heun")
    parser.add_argument(
        "--cg-tolerance", type=float, default=1e-8, help="implicit_inertial's cg_tolerance"
    )
    parser.add_argument(
        "--predict-slides",
        choices=("on", "off"),
        default="off",
        help="implicit_inertial's predict_slides in the cases (on: runs named *_predict)",
    )
    args = parser.parse_args()
    warm_up()
    ladder = [int(v) for v in args.ladder.split(",")]
    # the cases' own CPU seconds were measured whenever their runs were made, on a machine
    # that may have been loaded differently: the cost comparison is this one, back to back
    preconditioners = args.preconditioners.split(",")
    variant = "_predict" if args.predict_slides == "on" else ""
    timing = (
        back_to_back_cost(
            args.timing_periods,
            ladder,
            args.stepper,
            parse_case(args.timing_case),
            preconditioners,
            args.cg_tolerance,
        )
        if args.timing_periods > 0
        else None
    )
    print(f"back-to-back cost: {timing}", flush=True)
    results = []
    for spec in args.cases.split(","):
        phi, st, sr, n, taper, pre = parse_case(spec)
        sr_s = spec.split(":")[2]
        tag = (
            f"phi{phi}_St{st}_Sr{sr_s}_P{args.periods}"
            + (f"_N{n}" if n != 500 else "")
            + (f"_taper{taper:g}" if taper else "")
            + (f"_pre{pre}" if pre else "")
        )

        def case_config(integrator, sr=sr, phi=phi, n=n, taper=taper, pre=pre):
            return case_run_config(sr, phi, n, taper, args.periods, integrator, pre)

        config = case_config({**verlet(), "St": st})
        ds, cpu = run_or_reuse(RUNS, f"verlet_{tag}", config)
        reference = measure(ds, args.skip)
        reference["cpu_s_per_period"] = cpu / args.periods
        print(f"{tag} verlet: {reference}", flush=True)
        rows = []
        for steps in ladder:
            integrator = {
                **implicit_inertial(steps, args.stepper, args.cg_tolerance),
                "St": st,
                "preconditioner": preconditioners[0],
                "predict_slides": args.predict_slides == "on",
            }
            config = case_config(integrator)
            name = f"implicit_{args.stepper}{steps}{variant}_{tag}"
            ds, cpu = run_or_reuse(RUNS, name, config)
            row = measure(ds, args.skip)
            row["steps_per_period"] = steps
            row["cpu_s_per_period"] = cpu / args.periods
            row["relative_error"] = {
                key: relative_error(row[key], reference[key]) for key in TARGETS
            }
            row["speedup"] = reference["cpu_s_per_period"] / row["cpu_s_per_period"]
            rows.append(row)
            print(f"{tag} implicit {steps}: {row}", flush=True)
        compared = next((r for r in rows if r["steps_per_period"] == args.compare), rows[-1])
        table = [
            {
                "quantity": key,
                "verlet": reference[key],
                "implicit_inertial": compared[key],
                "relative_error": compared["relative_error"][key],
                "target": target,
                "within_target": compared["relative_error"][key] <= target,
                # a quantity that is zero in both runs (no contact in either) agrees trivially:
                # it is not a test of the scheme
                "tested": not (reference[key] == 0 and compared[key] == 0),
            }
            for key, target in TARGETS.items()
        ]
        results.append(
            {
                "phi": phi,
                "St": st,
                "Sr": sr_s,
                "N": n,
                "packing": ("authors' seed" if n == 500 else "random, seed 2, min gap 0.01")
                + (f", after {pre} strain units of overdamped steady shear" if pre else ""),
                "lubrication_taper": taper,
                "periods": args.periods,
                "skip": args.skip,
                "reference": reference,
                "ladder": rows,
                "compared_steps_per_period": compared["steps_per_period"],
                "table": table,
                "cpu_s_per_period_verlet": reference["cpu_s_per_period"],
                "cpu_s_per_period_implicit": compared["cpu_s_per_period"],
                # from the runs' own CPU seconds (see cost_back_to_back for the fair one)
                "speedup": compared["speedup"],
            }
        )
        # after every case: a long benchmark leaves what it has measured
        write_result(
            "inertia",
            {
                "description": __doc__.splitlines()[0],
                "gamma0": GAMMA0,
                "samples_per_period": SAMPLES,
                "stepper": args.stepper,
                "cg_tolerance": args.cg_tolerance,
                "preconditioner": preconditioners[0],
                "predict_slides": args.predict_slides,
                "targets": TARGETS,
                "cases": results,
                "cases_requested": args.cases,
                "cost_back_to_back": timing,
                "machine": machine(),
            },
        )
        plot(results)


def parse_case(spec: str) -> tuple:
    """(phi, St, Sr, N, taper, pre) of a case "phi:St:Sr[:N[:taper[:pre]]]"."""
    parts = spec.split(":")
    if not 3 <= len(parts) <= 6:
        raise SystemExit(f"case {spec!r}: expected phi:St:Sr[:N[:taper[:pre]]]")
    phi_s, st_s, sr_s, n_s, taper_s, pre_s = parts + ["500", "0", "0"][len(parts) - 3 :]
    sr = "inf" if sr_s == "inf" else float(sr_s)
    return float(phi_s), float(st_s), sr, int(n_s), float(taper_s), int(pre_s)


def back_to_back_cost(
    periods: int,
    ladder: list[int],
    stepper: str,
    case: tuple,
    preconditioners: list[str],
    cg_tolerance: float,
) -> dict:
    """CPU seconds per period of Verlet (dt = 1e-6) and of implicit_inertial at each ladder
    setting and preconditioner, run one after the other from the start of ``case``
    (parse_case), with the load average before and after."""
    import os
    import time

    from sheared.simulation import simulate

    phi, st, sr, n, taper, pre = case
    out = {
        "periods": periods,
        "case": {"phi": phi, "St": st, "Sr": str(sr), "N": n, "lubrication_taper": taper,
                 "pre_shear_strain": pre},
        "load_before": os.getloadavg(),
    }  # fmt: skip
    scratch = RUNS / "timing"
    scratch.mkdir(parents=True, exist_ok=True)
    settings = {"verlet": {**verlet(), "St": st}}
    for steps in ladder:
        for pc in preconditioners:
            suffix = "" if pc == preconditioners[0] else f"_{pc}"
            settings[f"implicit_{stepper}{steps}{suffix}"] = {
                **implicit_inertial(steps, stepper, cg_tolerance),
                "St": st,
                "preconditioner": pc,
            }
    for name, integrator in settings.items():
        config = case_run_config(sr, phi, n, taper, periods, integrator, pre)
        path = scratch / f"{name}.nc"
        path.unlink(missing_ok=True)
        start = time.process_time()
        simulate(config, path)
        out[f"cpu_s_per_period_{name}"] = (time.process_time() - start) / periods
    out["load_after"] = os.getloadavg()
    reference = out["cpu_s_per_period_verlet"]
    for name in settings:
        if name != "verlet":
            out[f"speedup_{name}"] = reference / out[f"cpu_s_per_period_{name}"]
    return out


def plot(results: list[dict]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    keys = ("eta_double_prime", "msd_per_period", "active_fraction")
    fig, axes = plt.subplots(1, len(keys), figsize=(11, 3.4), constrained_layout=True)
    for ax, key in zip(axes, keys, strict=True):
        for case in results:
            cost = [r["cpu_s_per_period"] for r in case["ladder"]]
            err = [max(r["relative_error"][key], 1e-4) for r in case["ladder"]]
            label = (
                f"phi {case['phi']}, St {case['St']}, Sr {case['Sr']}, N {case['N']}, "
                f"taper {case['lubrication_taper']:g}"
            )
            ax.loglog(cost, err, "o-", label=label)
            ax.axvline(case["reference"]["cpu_s_per_period"], ls=":", color="grey")
        ax.axhline(TARGETS[key], ls="--", color="k", lw=0.8)
        ax.set_xlabel("CPU per period (s)")
        ax.set_ylabel(f"relative error of {key} vs Verlet")
    axes[0].legend(fontsize=7)
    fig.suptitle("implicit_inertial against Verlet (dt = 1e-6); dotted: Verlet's cost")
    save_plot(fig, "inertia")


if __name__ == "__main__":
    main()
