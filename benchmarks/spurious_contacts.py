"""When the integrator makes its first contact in an absorbing state, at finer steps than
irreversibility_floor.py's long runs: the horizon up to which a run's contacts can be read as
physical.

Without attraction (Sr = inf) at gamma0 = 0.05 the exact dynamics keeps every gap of the
authors' phi = 0.40 seed state open, so the first contact is numerical. irreversibility_floor.py
runs 400 periods at 200, 100, 50 and 25 samples (steps) per period; this script extends the
series to finer steps and longer runs, to choose the step of runs that must stay contact-free
for thousands of periods (workflow/configs/paper.yaml).

Usage: NUMBA_NUM_THREADS=1 python benchmarks/spurious_contacts.py [--samples 400] [--periods 1200]
Writes results/benchmarks/spurious_contacts.{nc,pdf,png}.
"""

from __future__ import annotations

import argparse
import json
import math

import numpy as np
import xarray as xr
from _common import RESULTS, SEED_FILE_PHI40, machine, package_defaults, save_plot, warm_up
from irreversibility_floor import spurious_contacts

from sheared.netcdf import write_dataset
from sheared.provenance import global_attributes


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, nargs="+", default=[400])
    parser.add_argument("--periods", type=int, default=1200)
    parser.add_argument("--gamma0", type=float, default=0.05)
    parser.add_argument(
        "--cg-tolerance", type=float, default=None, help="CG residual (default: the package's)"
    )
    parser.add_argument("--name", default="spurious_contacts", help="result file name")
    args = parser.parse_args()
    integrator, _ = package_defaults("implicit")
    if args.cg_tolerance is not None:
        integrator["cg_tolerance"] = args.cg_tolerance
    warm_up()
    found = spurious_contacts(integrator, args.samples, args.periods, gamma0=args.gamma0)
    # Strain per step at the peak rate (time unit 1/(gamma0 omega), so a period is
    # 2 pi gamma0): the steps land on every sample, and dt_max caps them.
    per_step = [min(integrator["dt_max"], 2.0 * math.pi * args.gamma0 / n) for n in args.samples]
    ds = xr.Dataset(
        {
            **{k: v for k, v in found.items() if k != "long_samples"},
            "strain_per_step": (
                "long_samples",
                per_step,
                {"units": "1", "long_name": "strain per step at the peak rate"},
            ),
        },
        coords={"long_samples": found["long_samples"]},
        attrs=global_attributes(
            {
                "samples": args.samples,
                "periods": args.periods,
                "gamma0": args.gamma0,
                "integrator": integrator,
                "seed_file": SEED_FILE_PHI40.name,
            },
            "first spurious contact in an absorbing state against the step",
            extra={"machine": json.dumps(machine())},
        ),
    )
    write_dataset(ds, RESULTS / f"{args.name}.nc")
    plot(ds, args.periods, args.name)


def plot(ds: xr.Dataset, periods: int, name: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(4.2, 3.4))
    first = ds["long_first_contact_period"].values
    strain = 100 * ds["strain_per_step"].values
    seen = np.isfinite(first)
    ax.loglog(strain[seen], first[seen], "ko", label="first contact")
    ax.loglog(
        strain[~seen],
        np.full((~seen).sum(), periods),
        "k^",
        mfc="none",
        label="none within the run (run length)",
    )
    ax.set_xlabel("strain per step at the peak rate (%)")
    ax.set_ylabel("first period with a contact")
    ax.legend(fontsize=7)
    ax.set_title("absorbing state (Sr = inf), authors' phi = 0.40 seed", fontsize=8)
    fig.tight_layout()
    save_plot(fig, name)


if __name__ == "__main__":
    main()
