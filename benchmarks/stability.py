"""Numerical stability map of both integrators.

Sweeps the step (Verlet dt) or tolerance (implicit) x stiffness k_n / (6 pi mu a_1 gdot_ref)
x Sr x gamma0, N = 50 at phi = 0.40 (mu_c = 0.5, one period from a random packing). A point is
healthy when the run finishes with no error, no NaN and overlaps below 5% of a_1. A failure must
be the engine's clear SimulationError (recorded with its message), never a crash or a silent NaN.

Usage: NUMBA_NUM_THREADS=1 python benchmarks/stability.py [--quick]
Writes results/benchmarks/stability.{nc,pdf,png}.
"""

from __future__ import annotations

import argparse
import itertools
import json

import numpy as np
import xarray as xr
from _common import RESULTS, machine, save_plot, timed_run, warm_up

from sheared.errors import SimulationError
from sheared.netcdf import write_dataset
from sheared.provenance import global_attributes

HEALTHY, UNHEALTHY, ERROR = 0, 1, 2


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    warm_up()
    stiffness = [1e1, 1e2, 1e4, 1e6]
    sr = [0.1, 10.0, 1000.0]
    gamma0 = [0.02, 0.2, 1.0]
    schemes = {
        "implicit": [0.02, 0.1, 0.5, 1.0],  # tolerance
        "verlet": [1e-6, 4e-6, 1e-5],  # dt
    }
    if args.quick:
        stiffness, sr, gamma0 = [1e4, 1e6], [0.1, 1000.0], [0.02, 0.2]
    results = {}
    messages = {}
    for scheme, knobs in schemes.items():
        grid = np.full((len(knobs), len(stiffness), len(sr), len(gamma0)), -1, dtype=np.int8)
        overlap = np.full(grid.shape, np.nan)
        cpu = np.full(grid.shape, np.nan)
        for (a, knob), (b, k), (c, s), (d, g) in itertools.product(
            enumerate(knobs), enumerate(stiffness), enumerate(sr), enumerate(gamma0)
        ):
            if scheme == "verlet" and g > 0.2:
                continue  # 6e6 steps per period: outside this machine's budget
            integrator = (
                {"scheme": "implicit", "tolerance": knob}
                if scheme == "implicit"
                else {"scheme": "verlet", "dt": knob, "St": 0.005}
            )
            config = {
                "protocol": "oscillatory",
                "phi": 0.4,
                "N": 50,
                "gamma0": g,
                "Sr": s,
                "mu_c": 0.5,
                "stiffness": k,
                "progress": False,
                "seed": 1,
                "record": {"stroboscopic": False},
                "length": {"periods": 1},
                "sampling": {"per_period": 50},
                "integrator": integrator,
                "limits": {"max_overlap": 0.1},
            }
            try:
                cpu[a, b, c, d], ds = timed_run(config)
            except SimulationError as exc:
                grid[a, b, c, d] = ERROR
                messages[f"{scheme} knob={knob} k={k} Sr={s} gamma0={g}"] = str(exc)
                continue
            overlap[a, b, c, d] = float(ds.max_overlap.max())
            finite = bool(np.isfinite(ds.stress.values).all())
            grid[a, b, c, d] = HEALTHY if finite and overlap[a, b, c, d] < 0.05 else UNHEALTHY
            print(
                scheme,
                knob,
                k,
                s,
                g,
                grid[a, b, c, d],
                overlap[a, b, c, d],
                cpu[a, b, c, d],
                flush=True,
            )
        results[scheme] = (knobs, grid, overlap, cpu)
    data, coords = (
        {},
        {
            "stiffness": (
                "stiffness",
                stiffness,
                {"units": "1", "long_name": "k_n / (6 pi mu a_1 gdot_ref)"},
            ),
            "Sr": ("Sr", sr, {"units": "1", "long_name": "Sr"}),
            "gamma0": ("gamma0", gamma0, {"units": "1", "long_name": "strain amplitude"}),
        },
    )
    for scheme, (knobs, grid, overlap, cpu) in results.items():
        knob_dim = f"{scheme}_knob"
        coords[knob_dim] = (
            knob_dim,
            knobs,
            {
                "units": "1" if scheme == "implicit" else "1/gdot_ref",
                "long_name": "tolerance" if scheme == "implicit" else "dt",
            },
        )
        dims = (knob_dim, "stiffness", "Sr", "gamma0")
        data[f"{scheme}_status"] = (
            dims,
            grid,
            {
                "units": "1",
                "long_name": "0 healthy, 1 unhealthy, 2 stopped with an error, -1 not run",
            },
        )
        data[f"{scheme}_max_overlap"] = (
            dims,
            overlap,
            {"units": "a_1", "long_name": "largest overlap"},
        )
        data[f"{scheme}_cpu"] = (
            dims,
            cpu,
            {"units": "s", "long_name": "CPU seconds for one period"},
        )
    ds = xr.Dataset(
        data,
        coords=coords,
        attrs=global_attributes(
            {"stiffness": stiffness, "Sr": sr, "gamma0": gamma0, "schemes": schemes},
            "stability map of the integrators",
            extra={"errors": json.dumps(messages), "machine": json.dumps(machine())},
        ),
    )
    write_dataset(ds, RESULTS / "stability.nc")
    print(json.dumps(messages, indent=2))

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colours = {-1: "white", 0: "tab:green", 1: "tab:orange", 2: "tab:red"}
    fig, axes = plt.subplots(
        len(schemes), len(gamma0), figsize=(3.2 * len(gamma0), 3 * len(schemes)), squeeze=False
    )
    for row, (scheme, (knobs, grid, _, _)) in enumerate(results.items()):
        for col, g in enumerate(gamma0):
            ax = axes[row, col]
            for a in range(len(knobs)):
                for b, k in enumerate(stiffness):
                    for c, s in enumerate(sr):
                        ax.scatter(
                            np.log10(k) + 0.12 * (a - (len(knobs) - 1) / 2),
                            np.log10(s),
                            c=colours[int(grid[a, b, c, col])],
                            edgecolors="k",
                            s=40,
                        )
            ax.set_title(f"{scheme}, gamma0 = {g}", fontsize=8)
            ax.set_xlabel("log10 stiffness (markers: increasing tol / dt)")
            ax.set_ylabel("log10 Sr")
    fig.tight_layout()
    save_plot(fig, "stability")


if __name__ == "__main__":
    main()
