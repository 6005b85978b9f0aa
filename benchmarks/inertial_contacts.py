"""Contacts and stroboscopic displacements of the inertial reference scheme in a state that the
overdamped limit keeps absorbing.

The authors' scheme (velocity Verlet, St = 0.005) and the overdamped implicit scheme run the
same state: the authors' phi = 0.40 seed at gamma0 = 0.05, mu_c = 0.5, 30 periods (20 at
Sr = 100). Cases: Verlet at dt = 1e-6 (published) with Sr = inf, 1 and 100; Verlet at dt = 5e-7
with Sr = 1 (is what Verlet does converged in dt?); implicit with Sr = inf and Sr = 1. Per
run: the active fraction per period (particles with a contact during the period), the first
period with a contact and the stroboscopic MSD per period.

A Verlet period costs ~21 s at dt = 1e-6, so the whole set is about 45 CPU minutes. Runs are
kept in results/benchmarks/inertial_contacts/ and reused when the run file's recorded config
equals the requested one in every key the run's scheme uses (the implicit-only integrator
keys of a Verlet run, and the progress bar, do not count), so the summary can be rebuilt
cheaply.

Usage: NUMBA_NUM_THREADS=1 python benchmarks/inertial_contacts.py
Writes results/benchmarks/inertial_contacts.nc.
"""

from __future__ import annotations

import json

import numpy as np
import xarray as xr
from _common import (
    RESULTS,
    active_per_period,
    machine,
    msd_per_period,
    package_defaults,
    run_or_reuse,
    seed_run_config,
    warm_up,
)

from sheared.netcdf import write_dataset
from sheared.provenance import global_attributes

RUNS = RESULTS / "inertial_contacts"


def cases() -> dict[str, dict]:
    implicit, _ = package_defaults("implicit")
    verlet = {"scheme": "verlet", "dt": 1e-6, "St": 0.005}
    return {
        "verlet_Sr_inf": ("inf", 30, verlet),
        "verlet_Sr1": (1.0, 30, verlet),
        "verlet_Sr100": (100.0, 20, verlet),
        "verlet_dt5e-7_Sr1": (1.0, 30, {**verlet, "dt": 5e-7}),
        "implicit_Sr_inf": ("inf", 30, implicit),
        "implicit_Sr1": (1.0, 30, implicit),
    }


def main() -> None:
    warm_up()
    names = list(cases())
    longest = max(periods for _, periods, _ in cases().values())
    active = np.full((len(names), longest), np.nan)
    msd = np.full((len(names), longest), np.nan)
    first = np.full(len(names), np.nan)
    versions = {}
    for k, (name, (sr, periods, integrator)) in enumerate(cases().items()):
        ds, _ = run_or_reuse(RUNS, name, seed_run_config(sr, 0.05, periods, integrator, 50))
        fa, first[k] = active_per_period(ds)
        active[k, :periods] = fa
        msd[k, :periods] = msd_per_period(ds)
        versions[name] = ds.attrs.get("sheared_version", "unknown")
        print(
            f"{name}: first contact {first[k]}, f_a(last 10) {np.mean(fa[-10:]):.4f}, "
            f"MSD per period (last 5) {np.mean(msd[k, periods - 5 : periods]):.2e}",
            flush=True,
        )
    out = xr.Dataset(
        {
            "active_fraction": (
                ("case", "period"),
                active,
                {"units": "1", "long_name": "fraction of particles with a contact in the period"},
            ),
            "msd_per_period": (
                ("case", "period"),
                msd,
                {"units": "a_1^2", "long_name": "stroboscopic mean-square displacement per period"},
            ),
            "first_contact_period": (
                "case",
                first,
                {"units": "1", "long_name": "first period with a contact (NaN: none)"},
            ),
        },
        coords={
            "case": ("case", names, {"units": "1", "long_name": "integrator and Sr"}),
            "period": ("period", np.arange(1, longest + 1), {"units": "1", "long_name": "period"}),
        },
        attrs=global_attributes(
            {"cases": {n: [str(c[0]), c[1], c[2]] for n, c in cases().items()}},
            "contacts of the inertial and the overdamped scheme in an absorbing state",
            extra={"machine": json.dumps(machine()), "run_versions": json.dumps(versions)},
        ),
    )
    write_dataset(out, RESULTS / "inertial_contacts.nc")


if __name__ == "__main__":
    main()
