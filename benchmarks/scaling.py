"""Cost per period of the implicit integrator against N at phi = 0.40 (target: O(N)).

Random packings (seed 1), oscillatory gamma0 = 0.05, mu_c = 0.5, one thread, each N after
the kernels are compiled, each preconditioner back to back at each N.

* ``--stepper heun`` (the default): the default integrator settings at Sr = 10, one period.
* ``--stepper trapezoidal``: the creep-free long-run settings (trapezoidal,
  sheared.onset_runs.CREEP_FREE_SAMPLES steps per period (200; 50 until 2026-12-24), CG
  1e-9, lubrication_taper 0.02) at ``--sr`` (default 100). Each N runs for 1, for
  ``--settle-periods`` and for that plus ``--recall-periods`` periods: the first period starts
  every corrector from Euler's predictor; the cost of the periods after the settling ones
  (the difference of the last two runs), with the period recall, is what a long run pays per
  simulated period once the fresh packing's first contacts have opened (a random N = 4000
  packing touches in its first two periods).

The exponent is the least-squares slope of log(CPU per period) against log(N); the local
exponents the slopes between consecutive N (``local_exponent`` at the larger N).

Usage: NUMBA_NUM_THREADS=1 python benchmarks/scaling.py [--sizes 100 250 500 1000 2000 4000]
  [--stepper trapezoidal --sr inf --settle-periods 3 --recall-periods 3] [--name scaling]
Writes results/benchmarks/<name>.{nc,pdf,png}.
"""

from __future__ import annotations

import argparse
import json

import numpy as np
import xarray as xr
from _common import RESULTS, machine, save_plot, timed_run, warm_up

from sheared.netcdf import write_dataset
from sheared.onset_runs import CREEP_FREE_SAMPLES, CREEP_FREE_TAPER, creep_free_integrator
from sheared.provenance import global_attributes


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[100, 250, 500, 1000, 2000, 4000])
    parser.add_argument("--periods", type=int, default=1, help="heun: periods per run")
    parser.add_argument("--stepper", choices=["heun", "trapezoidal"], default="heun")
    parser.add_argument(
        "--sr", type=float, default=None, help="Sr, may be inf (default 10 heun, 100 trap.)"
    )
    parser.add_argument("--recall-periods", type=int, default=3, help="trapezoidal: see above")
    parser.add_argument("--settle-periods", type=int, default=3, help="trapezoidal: see above")
    parser.add_argument("--name", default="scaling", help="result file name")
    parser.add_argument(
        "--preconditioners",
        nargs="+",
        default=["incomplete_cholesky", "block_jacobi"],
        help="integrator.preconditioner values, each run at every N (the first is the default)",
    )
    args = parser.parse_args()
    trapezoidal = args.stepper == "trapezoidal"
    sr = args.sr if args.sr is not None else (100.0 if trapezoidal else 10.0)
    warm_up()
    shape = (len(args.preconditioners), len(args.sizes))
    cpu, steps, cg = np.zeros(shape), np.zeros(shape, dtype=int), np.zeros(shape, dtype=int)
    cpu_first = np.full(shape, np.nan)
    for b, n in enumerate(args.sizes):
        # the preconditioners back to back at each N: one machine state per comparison
        for a, preconditioner in enumerate(args.preconditioners):
            config = run_config(n, sr, preconditioner, trapezoidal)
            if trapezoidal:
                config["length"]["periods"] = 1
                first, _ = timed_run(config)
                config["length"]["periods"] = args.settle_periods
                settled, _ = timed_run(config)
                total = args.settle_periods + args.recall_periods
                config["length"]["periods"] = total
                seconds, ds = timed_run(config)
                cpu_first[a, b] = first
                cpu[a, b] = (seconds - settled) / args.recall_periods
                later = slice(ds.sizes["sample"] * args.settle_periods // total, None)
                steps[a, b] = int(ds.steps[later].sum())
                cg[a, b] = int(ds.cg_iterations[later].sum())
            else:
                config["length"]["periods"] = args.periods
                seconds, ds = timed_run(config)
                cpu[a, b] = seconds / args.periods
                steps[a, b] = int(ds.steps.sum())
                cg[a, b] = int(ds.cg_iterations.sum())
            print(preconditioner, n, cpu[a, b], cpu_first[a, b], steps[a, b], cg[a, b], flush=True)
    sizes = np.asarray(args.sizes, dtype=float)
    fits = [np.polyfit(np.log(sizes), np.log(c), 1) for c in cpu]
    exponents = [float(f[0]) for f in fits]
    # the slopes between consecutive sizes: where the iterations' growth shows first
    local = np.full(shape, np.nan)
    local[:, 1:] = np.log(cpu[:, 1:] / cpu[:, :-1]) / np.log(sizes[1:] / sizes[:-1])
    local_first = np.full(shape, np.nan)
    local_first[:, 1:] = np.log(cpu_first[:, 1:] / cpu_first[:, :-1]) / np.log(
        sizes[1:] / sizes[:-1]
    )
    dims = ("preconditioner", "N")
    what = "the periods after the settling ones" if trapezoidal else "the run"
    ds = xr.Dataset(
        {
            "cpu_per_period": (
                dims,
                cpu,
                {"units": "s", "long_name": f"CPU seconds per period over {what}"},
            ),
            "cpu_first_period": (
                dims,
                cpu_first,
                {"units": "s", "long_name": "CPU seconds of the first period (trapezoidal)"},
            ),
            "steps": (dims, steps, {"units": "1", "long_name": f"time steps over {what}"}),
            "cg_iterations": (
                dims,
                cg,
                {"units": "1", "long_name": f"CG iterations over {what}"},
            ),
            "exponent": (
                "preconditioner",
                exponents,
                {"units": "1", "long_name": "least-squares slope of log CPU against log N"},
            ),
            "local_exponent": (
                dims,
                local,
                {"units": "1", "long_name": "slope of log CPU per period from the next smaller N"},
            ),
            "local_exponent_first_period": (
                dims,
                local_first,
                {"units": "1", "long_name": "the same for the first period (trapezoidal)"},
            ),
        },
        coords={
            "N": ("N", args.sizes, {"units": "1", "long_name": "number of spheres"}),
            "preconditioner": (
                "preconditioner",
                args.preconditioners,
                {"units": "1", "long_name": "integrator.preconditioner"},
            ),
        },
        attrs=global_attributes(
            {
                "sizes": args.sizes,
                "periods": args.periods,
                "preconditioners": args.preconditioners,
                "stepper": args.stepper,
                "Sr": sr,
                "recall_periods": args.recall_periods if trapezoidal else 0,
                "settle_periods": args.settle_periods if trapezoidal else 0,
            },
            "scaling of the implicit integrator with N",
            extra={"exponent": exponents[0], "machine": json.dumps(machine())},
        ),
    )
    write_dataset(ds, RESULTS / f"{args.name}.nc")
    print("fitted exponents", dict(zip(args.preconditioners, exponents, strict=True)))
    print("local exponents", dict(zip(args.preconditioners, local.tolist(), strict=True)))

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(4.5, 3.5))
    for name, c, (slope, intercept) in zip(args.preconditioners, cpu, fits, strict=True):
        (line,) = ax.loglog(sizes, c, "o", label=name)
        ax.loglog(
            sizes, np.exp(intercept) * sizes**slope, "--", color=line.get_color(),
            label=f"fit: N^{slope:.2f}",
        )  # fmt: skip
    ax.set_xlabel("N")
    ax.set_ylabel("CPU time per period (s)")
    ax.legend()
    fig.tight_layout()
    save_plot(fig, args.name)


def run_config(n: int, sr: float, preconditioner: str, trapezoidal: bool) -> dict:
    """The run config at N = ``n`` (its length set by the caller)."""
    config = {
        "protocol": "oscillatory",
        "phi": 0.4,
        "N": n,
        "gamma0": 0.05,
        "Sr": "inf" if np.isinf(sr) else sr,
        "mu_c": 0.5,
        "progress": False,
        "seed": 1,
        "record": {"stroboscopic": False},
        "length": {"periods": 1},
        "integrator": {"scheme": "implicit", "preconditioner": preconditioner},
    }
    if trapezoidal:
        config["integrator"].update(creep_free_integrator(config["gamma0"]))
        config["sampling"] = {"per_period": CREEP_FREE_SAMPLES}
        config["lubrication_taper"] = CREEP_FREE_TAPER
    return config


if __name__ == "__main__":
    main()
