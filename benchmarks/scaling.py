"""Cost per period of the implicit integrator against N at phi = 0.40 (target: O(N)).

Random packings (seed 1), oscillatory gamma0 = 0.05, Sr = 10, mu_c = 0.5, default integrator
settings with each preconditioner back to back, one thread; each N runs one period after the
kernels are compiled. The exponent is the least-squares slope of log(CPU per period) against
log(N); the local exponent the slope between the two largest N.

Usage: NUMBA_NUM_THREADS=1 python benchmarks/scaling.py [--sizes 100 250 500 1000 2000 4000]
Writes results/benchmarks/scaling.{nc,pdf,png}.
"""

from __future__ import annotations

import argparse
import json

import numpy as np
import xarray as xr
from _common import RESULTS, machine, save_plot, timed_run, warm_up

from sheared.netcdf import write_dataset
from sheared.provenance import global_attributes


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[100, 250, 500, 1000, 2000, 4000])
    parser.add_argument("--periods", type=int, default=1)
    parser.add_argument(
        "--preconditioners",
        nargs="+",
        default=["incomplete_cholesky", "block_jacobi"],
        help="integrator.preconditioner values, each run at every N (the first is the default)",
    )
    args = parser.parse_args()
    warm_up()
    shape = (len(args.preconditioners), len(args.sizes))
    cpu, steps, cg = np.zeros(shape), np.zeros(shape, dtype=int), np.zeros(shape, dtype=int)
    for b, n in enumerate(args.sizes):
        # the preconditioners back to back at each N: one machine state per comparison
        for a, preconditioner in enumerate(args.preconditioners):
            config = {
                "protocol": "oscillatory",
                "phi": 0.4,
                "N": n,
                "gamma0": 0.05,
                "Sr": 10.0,
                "mu_c": 0.5,
                "progress": False,
                "seed": 1,
                "record": {"stroboscopic": False},
                "length": {"periods": args.periods},
                "integrator": {"scheme": "implicit", "preconditioner": preconditioner},
            }
            seconds, ds = timed_run(config)
            cpu[a, b] = seconds / args.periods
            steps[a, b] = int(ds.steps.sum())
            cg[a, b] = int(ds.cg_iterations.sum())
            print(preconditioner, n, cpu[a, b], steps[a, b], cg[a, b], flush=True)
    sizes = np.asarray(args.sizes, dtype=float)
    fits = [np.polyfit(np.log(sizes), np.log(c), 1) for c in cpu]
    exponents = [float(f[0]) for f in fits]
    # the slope between the two largest sizes: where the iterations' growth shows first
    local = [float(np.log(c[-1] / c[-2]) / np.log(sizes[-1] / sizes[-2])) for c in cpu]
    dims = ("preconditioner", "N")
    ds = xr.Dataset(
        {
            "cpu_per_period": (dims, cpu, {"units": "s", "long_name": "CPU seconds per period"}),
            "steps": (dims, steps, {"units": "1", "long_name": "time steps per run"}),
            "cg_iterations": (dims, cg, {"units": "1", "long_name": "CG iterations per run"}),
            "exponent": (
                "preconditioner",
                exponents,
                {"units": "1", "long_name": "least-squares slope of log CPU against log N"},
            ),
            "local_exponent": (
                "preconditioner",
                local,
                {"units": "1", "long_name": "slope of log CPU between the two largest N"},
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
            {"sizes": args.sizes, "periods": args.periods, "preconditioners": args.preconditioners},
            "scaling of the implicit integrator with N",
            extra={"exponent": exponents[0], "machine": json.dumps(machine())},
        ),
    )
    write_dataset(ds, RESULTS / "scaling.nc")
    print("fitted exponents", dict(zip(args.preconditioners, exponents, strict=True)))
    print("local exponents", dict(zip(args.preconditioners, local, strict=True)))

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
    save_plot(fig, "scaling")


if __name__ == "__main__":
    main()
