"""Numerical irreversibility floor: stroboscopic mean-square displacement caused by
integration error in an absorbing (reversible) state, against the integrator setting.

Without attraction (Sr = inf) at gamma0 = 0.05, far below the collision threshold
gamma0_c ~ 0.8, a frictional suspension at phi = 0.40 falls into an absorbing state: after a
transient, particles return to the same place every period, so any stroboscopic displacement
is numerical. That floor must lie far below physical irreversible displacements, or the paper's
irreversibility could be an artefact. Two physical references run alongside: the attractive
case (Sr = 1, same gamma0), and the collision-driven irreversible state at gamma0 = 1 (above the
critical amplitude), whose displacements set the scale of a genuine diffusivity. N = 500,
authors' seed state.

Usage: NUMBA_NUM_THREADS=1 python benchmarks/irreversibility_floor.py [--periods 8] [--quick]
Writes results/benchmarks/irreversibility_floor.{nc,pdf,png}.
"""

from __future__ import annotations

import argparse
import json
import warnings

import numpy as np
import xarray as xr
from _common import (
    RESULTS,
    active_per_period,
    machine,
    msd_per_period,
    package_defaults,
    save_plot,
    seed_run_config,
    timed_run,
    warm_up,
)

from sheared.netcdf import write_dataset
from sheared.provenance import global_attributes


def long_absorbing_runs(
    settings: list[tuple[dict, int]], periods: int, gamma0: float, dim: str
) -> dict:
    """Long absorbing runs (Sr = inf, ``gamma0``), one per (integrator, samples per period) of
    ``settings``: any contact is numerical, because the exact dynamics keeps every gap of the
    seed state. Eight periods cannot show this: at 50 samples per period the first spurious
    contact comes after ~25 periods, at 100 after ~220, and the active fraction then grows.
    Returns the results as dataset variables over ``dim`` (one entry per setting)."""
    first = np.full(len(settings), np.nan)
    final_active = np.full(len(settings), np.nan)
    late_msd = np.full(len(settings), np.nan)
    cpu = np.full(len(settings), np.nan)
    for k, (integrator, samples) in enumerate(settings):
        cpu[k], ds = timed_run(seed_run_config("inf", gamma0, periods, integrator, samples))
        active, first[k] = active_per_period(ds)
        final_active[k] = active[-10:].mean()
        late_msd[k] = msd_per_period(ds)[-20:].mean()
        print(
            f"absorbing, {periods} periods, {samples} samples, CG "
            f"{integrator['cg_tolerance']:g}: first contact {first[k]}, "
            f"f_a {final_active[k]:.4f}, late MSD {late_msd[k]:.2e}",
            flush=True,
        )
    return {
        "long_first_contact_period": (
            dim,
            first,
            {"units": "1", "long_name": "first period with a (spurious) contact; NaN: none"},
        ),
        "long_final_active_fraction": (
            dim,
            final_active,
            {"units": "1", "long_name": "active fraction over the last 10 periods"},
        ),
        "long_late_msd": (
            dim,
            late_msd,
            {"units": "a_1^2", "long_name": "MSD per period over the last 20 periods"},
        ),
        "long_cpu_seconds": (dim, cpu, {"units": "s", "long_name": "CPU time of the long run"}),
    }


def spurious_contacts(integrator: dict, densities: list[int], periods: int) -> dict:
    """:func:`long_absorbing_runs` at gamma0 = 0.05 for each sampling density, with the
    density as the coordinate ``long_samples``."""
    dim = "long_samples"
    return {
        dim: (dim, densities, {"units": "1", "long_name": "samples per period of the long runs"}),
        **long_absorbing_runs([(integrator, n) for n in densities], periods, 0.05, dim),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--periods", type=int, default=8)
    parser.add_argument("--transient", type=int, default=3, help="periods discarded")
    parser.add_argument(
        "--long-periods",
        type=int,
        default=400,
        help="length of the long absorbing runs that look for spurious contacts",
    )
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    warm_up()
    # Sweeps of the tolerance, the sampling density (the steps land on every sample) and the CG
    # residual, each around the shipped default; the physical references run at the default.
    default, sampling = package_defaults("implicit")
    default_samples = sampling["per_period"]

    def name_of(samples: int, tol: float, cg: float) -> str:
        return f"implicit_s{samples}_tol{tol:g}_cg{cg:.0e}"

    grid = {(default_samples, t, default["cg_tolerance"]) for t in (1.0, 0.5, 0.2, 0.1, 0.05)}
    grid |= {(n, default["tolerance"], default["cg_tolerance"]) for n in (25, 50, 200)}
    grid |= {(default_samples, default["tolerance"], cg) for cg in (1e-4, 1e-5, 1e-6)}
    grid.add((200, 0.1, 1e-5))  # the default before the sampling density was benchmarked
    settings = {
        name_of(n, t, cg): {
            "integrator": {**default, "tolerance": t, "cg_tolerance": cg},
            "samples": n,
        }
        for n, t, cg in sorted(grid, key=lambda g: (-g[0], -g[1], -g[2]))
    }
    default_name = name_of(default_samples, default["tolerance"], default["cg_tolerance"])
    if args.quick:
        settings = {default_name: settings[default_name]}
    else:
        settings["verlet_dt1e-6"] = {
            "integrator": {"scheme": "verlet", "dt": 1e-6, "St": 0.005},
            "samples": 200,
        }
    cases = {
        "absorbing_Sr_inf": ("inf", 0.05),
        "attractive_Sr1": (1.0, 0.05),
        "collisional_gamma0_1": ("inf", 1.0),
    }
    names = list(settings)
    msd = np.full((len(cases), len(names), args.periods), np.nan)
    cpu = np.full((len(cases), len(names)), np.nan)
    for c, (sr, gamma0) in enumerate(cases.values()):
        for s, name in enumerate(names):
            if c > 0 and name != default_name:
                continue  # the physical references need one integrator only
            config = seed_run_config(
                sr,
                gamma0,
                args.periods,
                settings[name]["integrator"],
                settings[name]["samples"],
            )
            cpu[c, s], ds = timed_run(config)
            msd[c, s] = msd_per_period(ds)
            print(list(cases)[c], name, cpu[c, s], msd[c, s], flush=True)
    late = msd[:, :, args.transient :]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # settings not run for a case are NaN
        floor = np.nanmean(late, axis=2)
    long_runs = spurious_contacts(
        default, [200] if args.quick else [200, 100, 50, 25], args.long_periods
    )
    ds = xr.Dataset(
        {
            **long_runs,
            "msd_per_period": (
                ("case", "setting", "period"),
                msd,
                {"units": "a_1^2", "long_name": "stroboscopic mean-square displacement per period"},
            ),
            "late_msd": (
                ("case", "setting"),
                floor,
                {
                    "units": "a_1^2",
                    "long_name": f"mean MSD per period after {args.transient} transient periods",
                },
            ),
            "gamma0": (
                "case",
                [g for _, g in cases.values()],
                {"units": "1", "long_name": "strain amplitude"},
            ),
            "cpu_seconds": (
                ("case", "setting"),
                cpu,
                {"units": "s", "long_name": "CPU time of the run"},
            ),
        },
        coords={
            "case": ("case", list(cases), {"units": "1", "long_name": "case"}),
            "setting": ("setting", names, {"units": "1", "long_name": "integrator setting"}),
            "period": (
                "period",
                np.arange(1, args.periods + 1),
                {"units": "1", "long_name": "period"},
            ),
        },
        attrs=global_attributes(
            {
                "settings": settings,
                "default_setting": default_name,
                "cases": {k: list(v) for k, v in cases.items()},
                "periods": args.periods,
                "transient": args.transient,
                "long_periods": args.long_periods,
            },
            "numerical irreversibility floor",
            extra={"machine": json.dumps(machine())},
        ),
    )
    reference = names.index(default_name)
    ratio = {
        f"{n} / {case}": float(floor[0, s] / floor[c, reference])
        for s, n in enumerate(names)
        for c, case in enumerate(cases)
        if c > 0
    }
    ds.attrs["floor_over_physical"] = json.dumps(ratio)
    write_dataset(ds, RESULTS / "irreversibility_floor.nc")
    print("floor / physical (Sr = 1) MSD per period:", json.dumps(ratio, indent=2))

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5, 3.6))
    for s, name in enumerate(names):
        ax.semilogy(
            ds.period,
            np.maximum(msd[0, s], 1e-16),
            "o-",
            ms=3,
            label=f"absorbing (Sr = inf, gamma0 = 0.05), {name}",
        )
    ax.semilogy(ds.period, msd[1, reference], "k^-", label=f"Sr = 1 (physical), {default_name}")
    ax.semilogy(
        ds.period, msd[2, reference], "kv-", label=f"gamma0 = 1 (collisional), {default_name}"
    )
    ax.set_xlabel("period")
    ax.set_ylabel(r"stroboscopic MSD per period ($a_1^2$)")
    ax.legend(fontsize=6)
    fig.tight_layout()
    save_plot(fig, "irreversibility_floor")


if __name__ == "__main__":
    main()
