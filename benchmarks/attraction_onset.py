"""How long attraction takes to make contacts: the run-length dependence of the onset.

In the overdamped model with gamma0 well below the collision threshold, a sheared suspension
without attraction is reversible: pairs come close and part again every period. Attraction adds
a slow drift that closes the gaps of near pairs; its rate per period scales as 1/Sr (the
attraction force over the shear force). The first contact, and with it the first irreversible
event, should therefore appear after a number of periods proportional to Sr. If so, the Sr below
which a run of M periods sees attraction-driven contacts grows like M, and a critical Sr read
from runs of a given length is a statement about that length.

This runs the implicit integrator from the authors' phi = 0.40 seed at
gamma0 = 0.05, mu_c = 0.5, for Sr in --sr, each for --periods-per-sr x Sr periods (at least
--min-periods), and records the active fraction per period (particles with a contact, h < 0,
during the period), the stroboscopic MSD per period and the first period with a contact. The
fitted exponent of first-contact period against Sr tests the 1/Sr drift. The steps are those
of 200 samples per period (paper.yaml), and Sr = inf runs alongside as the control: integration
error alone makes a first contact after some hundreds of periods at coarser steps
(irreversibility_floor.py), and only contacts well before the control's are attraction's.

Usage: NUMBA_NUM_THREADS=1 python benchmarks/attraction_onset.py [--quick]
  [--phi 0.5] [--sr 30 100] [--samples 400] [--max-periods 800] [--name NAME]
  [--stepper trapezoidal --taper 0.02 --cg-tolerance 1e-9 --samples 50]
Writes results/benchmarks/NAME.{nc,pdf,png} (default NAME: attraction_onset).
"""

from __future__ import annotations

import argparse
import json
import math

import numpy as np
import xarray as xr
from _common import (
    RESULTS,
    SEED_FILES,
    active_per_period,
    machine,
    msd_per_period,
    package_defaults,
    save_plot,
    seed_run_config,
    timed_run,
    warm_up,
)

from sheared.analysis.fits import power_law_fit
from sheared.netcdf import write_dataset
from sheared.provenance import global_attributes


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sr", type=float, nargs="+", default=[0.3, 1.0, 3.0, 10.0, 30.0])
    parser.add_argument("--periods-per-sr", type=float, default=60.0)
    parser.add_argument("--min-periods", type=int, default=30)
    parser.add_argument("--samples", type=int, default=200, help="samples (steps) per period")
    parser.add_argument(
        "--max-periods", type=int, default=None, help="cap on the run length (default: none)"
    )
    parser.add_argument("--phi", type=float, choices=[0.4, 0.5], default=0.4, help="seed state")
    parser.add_argument(
        "--name", default="attraction_onset", help="result file name (without extension)"
    )
    parser.add_argument(
        "--cg-tolerance", type=float, default=None, help="CG residual (default: the package's)"
    )
    parser.add_argument(
        "--no-control", action="store_true", help="leave out the Sr = inf control run"
    )
    parser.add_argument(
        "--stepper",
        choices=["heun", "trapezoidal"],
        default=None,
        help="implicit stepper (default: the package's); trapezoidal runs one step per sample",
    )
    parser.add_argument(
        "--taper", type=float, default=0.0, help="lubrication_taper (a_1) of the runs"
    )
    parser.add_argument("--quick", action="store_true", help="Sr = 0.3 and 1 only")
    args = parser.parse_args()
    srs = [0.3, 1.0] if args.quick else sorted(args.sr)
    integrator, sampling = package_defaults("implicit")
    if args.cg_tolerance is not None:
        integrator["cg_tolerance"] = args.cg_tolerance
    if args.stepper is not None:
        integrator["stepper"] = args.stepper
    if args.stepper == "trapezoidal":
        # one step per sample: the symmetric ladder at the sampling instants
        integrator["tolerance"] = 1.0
        integrator["dt_max"] = 1.0001 * 2 * math.pi * 0.05 / args.samples
    sampling = {**sampling, "per_period": args.samples}
    periods = [
        args.min_periods
        if math.isinf(sr)
        else max(args.min_periods, math.ceil(args.periods_per_sr * sr))
        for sr in srs
    ]
    if args.max_periods is not None:
        periods = [min(m, args.max_periods) for m in periods]
    if not args.no_control:
        # the control: no attraction, as long as the longest attractive run
        srs.append(math.inf)
        periods.append(max(periods))
    longest = max(periods)
    warm_up()
    active = np.full((len(srs), longest), np.nan)
    msd = np.full((len(srs), longest), np.nan)
    first = np.full(len(srs), np.nan)
    cpu = np.full(len(srs), np.nan)
    for s, (sr, m) in enumerate(zip(srs, periods, strict=True)):
        config = seed_run_config(sr, 0.05, m, integrator, sampling["per_period"], args.phi)
        config["lubrication_taper"] = args.taper
        cpu[s], ds = timed_run(config)
        fa, first[s] = active_per_period(ds)
        active[s, :m] = fa
        msd[s, :m] = msd_per_period(ds)
        print(
            f"Sr = {sr}: {m} periods, first contact in period {first[s]}, "
            f"f_a(last) = {fa[-1]:.4f}, {cpu[s]:.0f} s",
            flush=True,
        )
    seen = np.isfinite(first) & np.isfinite(srs)
    fit = (
        power_law_fit(np.array(srs)[seen], first[seen], name="first contact period")
        if seen.sum() >= 3
        else None
    )
    ds = xr.Dataset(
        {
            "active_fraction": (
                ("Sr", "period"),
                active,
                {
                    "units": "1",
                    "long_name": "fraction of particles with a contact during the period",
                },
            ),
            "msd_per_period": (
                ("Sr", "period"),
                msd,
                {"units": "a_1^2", "long_name": "stroboscopic mean-square displacement per period"},
            ),
            "first_contact_period": (
                "Sr",
                first,
                {"units": "1", "long_name": "first period with a contact (NaN: none in the run)"},
            ),
            "periods_run": ("Sr", np.array(periods), {"units": "1", "long_name": "run length"}),
            "cpu_seconds": ("Sr", cpu, {"units": "s", "long_name": "CPU time of the run"}),
        },
        coords={
            "Sr": ("Sr", np.array(srs), {"units": "1", "long_name": "Sr (oscillatory convention)"}),
            "period": (
                "period",
                np.arange(1, longest + 1),
                {"units": "1", "long_name": "period index"},
            ),
        },
        attrs=global_attributes(
            {
                "Sr": srs,
                "periods": periods,
                "integrator": integrator,
                "sampling": sampling,
                "seed_file": SEED_FILES[args.phi].name,
                "lubrication_taper": args.taper,
            },
            "onset of attraction-driven contacts against Sr and run length",
            extra={"machine": json.dumps(machine())},
        ),
    )
    if fit is not None:
        ds.attrs["first_contact_exponent"] = float(fit.exponent)
        ds.attrs["first_contact_exponent_stderr"] = float(fit.exponent_se)
        ds.attrs["first_contact_prefactor"] = float(10**fit.log10_prefactor)
        print(
            f"first-contact period ~ Sr^{float(fit.exponent):.2f} +- {float(fit.exponent_se):.2f}"
        )
    write_dataset(ds, RESULTS / f"{args.name}.nc")
    plot(ds, args.name, args.phi)


def plot(ds: xr.Dataset, name: str, phi: float) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(8.4, 3.6))
    for sr in ds.Sr.values:
        row = ds.active_fraction.sel(Sr=sr)
        ax.plot(ds.period, 100 * row, lw=1, label=f"Sr = {sr:g}", ls=":" if np.isinf(sr) else "-")
    ax.set_xscale("log")
    ax.set_xlabel("period")
    ax.set_ylabel("active fraction (%)")
    ax.legend(fontsize=7)
    seen = np.isfinite(ds.first_contact_period.values) & np.isfinite(ds.Sr.values)
    bx.loglog(ds.Sr.values[seen], ds.first_contact_period.values[seen], "ko")
    if "first_contact_exponent" in ds.attrs:
        finite = ds.Sr.values[np.isfinite(ds.Sr.values)]
        sr = np.geomspace(finite.min(), finite.max(), 20)
        bx.loglog(
            sr,
            ds.attrs["first_contact_prefactor"] * sr ** ds.attrs["first_contact_exponent"],
            "k--",
            lw=0.8,
            label=f"slope {ds.attrs['first_contact_exponent']:.2f}"
            f" +- {ds.attrs['first_contact_exponent_stderr']:.2f}",
        )
        bx.legend(fontsize=7)
    bx.set_xlabel("Sr")
    bx.set_ylabel("first period with a contact")
    fig.suptitle(f"implicit, phi = {phi:.2f}, gamma0 = 0.05, authors' seed", fontsize=8)
    fig.tight_layout()
    save_plot(fig, name)


if __name__ == "__main__":
    main()
