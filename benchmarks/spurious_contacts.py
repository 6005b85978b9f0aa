"""When the integrator makes its first contact in an absorbing state, against the step and the
CG residual: the horizon up to which a run's contacts can be read as physical.

Without attraction (Sr = inf) at gamma0 = 0.05 the exact dynamics keeps every gap of the
authors' phi = 0.40 seed state open (Stokes flow is reversible and no pair touches), so the
first contact is numerical. irreversibility_floor.py runs 400 periods at 200, 100, 50 and 25
samples (steps) per period at the default CG residual; this script runs longer and varies the
residual too, to choose the settings of runs that must stay contact-free for a thousand
periods (workflow/configs/paper.yaml).

A setting is SAMPLES:CG_RESIDUAL (the implicit steps land on every sample; dt_max caps them).

Usage: NUMBA_NUM_THREADS=1 python benchmarks/spurious_contacts.py
  [--settings 200:1e-5 400:1e-5 200:1e-7 50:1e-7] [--periods 1000] [--name NAME]
Writes results/benchmarks/NAME.{nc,pdf,png} (default NAME: spurious_contacts).
"""

from __future__ import annotations

import argparse
import json

import numpy as np
import xarray as xr
from _common import RESULTS, SEED_FILE_PHI40, machine, package_defaults, save_plot, warm_up
from irreversibility_floor import long_absorbing_runs

from sheared.dimensionless import implicit_strain_per_step
from sheared.netcdf import write_dataset
from sheared.provenance import global_attributes


def setting(text: str) -> tuple[int, float]:
    """``SAMPLES:CG`` -> (samples per period, CG residual)."""
    try:
        samples, cg = text.split(":")
        return int(samples), float(cg)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(
            f"setting {text!r}: expected SAMPLES:CG_RESIDUAL, e.g. 200:1e-7"
        ) from exc


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--settings",
        type=setting,
        nargs="+",
        default=[(200, 1e-5), (400, 1e-5), (200, 1e-7), (50, 1e-7)],
    )
    parser.add_argument("--periods", type=int, default=1000)
    parser.add_argument("--gamma0", type=float, default=0.05)
    parser.add_argument("--name", default="spurious_contacts", help="result file name")
    args = parser.parse_args()
    default, _ = package_defaults("implicit")
    warm_up()
    dim = "setting"
    runs = [({**default, "cg_tolerance": cg}, n) for n, cg in args.settings]
    found = long_absorbing_runs(runs, args.periods, args.gamma0, dim)
    per_step = [
        implicit_strain_per_step(args.gamma0, n, default["dt_max"]) for n, _ in args.settings
    ]
    ds = xr.Dataset(
        {
            **found,
            "samples_per_period": (
                dim,
                [n for n, _ in args.settings],
                {"units": "1", "long_name": "samples (steps) per period"},
            ),
            "cg_tolerance": (
                dim,
                [cg for _, cg in args.settings],
                {"units": "1", "long_name": "relative residual of the CG solves"},
            ),
            "strain_per_step": (
                dim,
                per_step,
                {"units": "1", "long_name": "strain per step at the peak rate"},
            ),
        },
        coords={
            dim: (
                dim,
                [f"{n} samples, CG {cg:g}" for n, cg in args.settings],
                {"units": "1", "long_name": "integrator setting"},
            )
        },
        attrs=global_attributes(
            {
                "settings": [list(s) for s in args.settings],
                "periods": args.periods,
                "gamma0": args.gamma0,
                "integrator": default,
                "seed_file": SEED_FILE_PHI40.name,
            },
            "first spurious contact in an absorbing state against the step and the CG residual",
            extra={"machine": json.dumps(machine())},
        ),
    )
    write_dataset(ds, RESULTS / f"{args.name}.nc")
    plot(ds, args.periods, args.name)


def plot(ds: xr.Dataset, periods: int, name: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(4.6, 3.4))
    first = ds["long_first_contact_period"].values
    for cg in np.unique(ds["cg_tolerance"].values):
        pick = ds["cg_tolerance"].values == cg
        strain = 100 * ds["strain_per_step"].values[pick]
        seen = np.isfinite(first[pick])
        (line,) = ax.loglog(strain[seen], first[pick][seen], "o", label=f"CG {cg:g}: first contact")
        ax.loglog(
            strain[~seen],
            np.full((~seen).sum(), periods),
            "^",
            color=line.get_color(),
            mfc="none",
            label=f"CG {cg:g}: none in {periods} periods",
        )
    ax.set_xlabel("strain per step at the peak rate (%)")
    ax.set_ylabel("first period with a contact")
    ax.legend(fontsize=7)
    ax.set_title("absorbing state (Sr = inf), authors' phi = 0.40 seed", fontsize=8)
    fig.tight_layout()
    save_plot(fig, name)


if __name__ == "__main__":
    main()
