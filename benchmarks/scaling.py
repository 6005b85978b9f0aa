"""Cost per period of the implicit integrator against N at phi = 0.40 (target: O(N)).

Random packings (seed 1), oscillatory gamma0 = 0.05, Sr = 10, mu_c = 0.5, default integrator
settings, one thread; each N runs one period after the kernels are compiled. The exponent is
the least-squares slope of log(CPU per period) against log(N).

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
    args = parser.parse_args()
    warm_up()
    cpu, steps, cg = [], [], []
    for n in args.sizes:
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
            "integrator": {"scheme": "implicit"},
        }
        seconds, ds = timed_run(config)
        cpu.append(seconds / args.periods)
        steps.append(int(ds.steps.sum()))
        cg.append(int(ds.cg_iterations.sum()))
        print(n, cpu[-1], steps[-1], cg[-1], flush=True)
    sizes = np.asarray(args.sizes, dtype=float)
    slope, intercept = np.polyfit(np.log(sizes), np.log(cpu), 1)
    ds = xr.Dataset(
        {
            "cpu_per_period": ("N", cpu, {"units": "s", "long_name": "CPU seconds per period"}),
            "steps": ("N", steps, {"units": "1", "long_name": "time steps per run"}),
            "cg_iterations": ("N", cg, {"units": "1", "long_name": "CG iterations per run"}),
        },
        coords={"N": ("N", args.sizes, {"units": "1", "long_name": "number of spheres"})},
        attrs=global_attributes(
            {"sizes": args.sizes, "periods": args.periods},
            "scaling of the implicit integrator with N",
            extra={"exponent": float(slope), "machine": json.dumps(machine())},
        ),
    )
    write_dataset(ds, RESULTS / "scaling.nc")
    print("fitted exponent", slope)

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(4.5, 3.5))
    ax.loglog(sizes, cpu, "o", label="measured")
    ax.loglog(sizes, np.exp(intercept) * sizes**slope, "k--", label=f"fit: N^{slope:.2f}")
    ax.set_xlabel("N")
    ax.set_ylabel("CPU time per period (s)")
    ax.legend()
    fig.tight_layout()
    save_plot(fig, "scaling")


if __name__ == "__main__":
    main()
