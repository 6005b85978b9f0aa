"""Numerical stability map of both integrators.

Sweeps the step (Verlet dt) or tolerance (implicit) x stiffness k_n / (6 pi mu a_1 gdot_ref)
x Sr x gamma0, N = 50 at phi = 0.40 (mu_c = 0.5, one period from a random packing). A point is
healthy when the run finishes with no error, no NaN, overlaps below 5% of a_1 and an energy
balance closed to ENERGY_TOLERANCE: the work done by the imposed flow over the period equals the
energy dissipated plus the change of the stored (spring, van der Waals, kinetic) energy, to 1%
of the larger of input and dissipation (the run file's ``energy_imbalance``,
docs/energy_balance.md). Resolved runs of both schemes close it to 1e-3 or better; 1% of the
dissipation is 1% of eta', the accuracy the integrator defaults are chosen for
(benchmarks/work_precision.py). A failure must be the engine's clear SimulationError (recorded
with its message), never a crash or a silent NaN.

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

HEALTHY, UNHEALTHY, ERROR, UNBALANCED = 0, 1, 2, 3
STATUS_MEANING = (
    "0 healthy, 1 NaN or overlap >= 5% a_1, 2 stopped with an error, "
    "3 energy imbalance above the tolerance, -1 not run"
)
ENERGY_TOLERANCE = 0.01
MAX_OVERLAP = 0.05


def classify(finite: bool, overlap: float, imbalance: float) -> int:
    """Health of a finished run (see the module docstring)."""
    if not finite or not overlap < MAX_OVERLAP:
        return UNHEALTHY
    if not imbalance <= ENERGY_TOLERANCE:
        return UNBALANCED
    return HEALTHY


def eta_prime(ds: xr.Dataset) -> float:
    """eta' of the total stress over the recorded period (rectangle rule)."""
    shear = ds.stress.sel(component="xy").sum("contribution")
    return float(2 * (shear * np.cos(float(ds.attrs["omega"]) * ds.time)).mean())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument(
        "--plot-only", action="store_true", help="redraw the figure from stability.nc"
    )
    args = parser.parse_args()
    if args.plot_only:
        replot()
        return
    warm_up()
    stiffness = [1e1, 1e2, 1e4, 1e6]
    sr = [0.1, 10.0, 1000.0]
    gamma0 = [0.02, 0.2, 1.0]
    schemes = {
        "implicit": [0.02, 0.1, 0.5, 1.0],  # tolerance
        "verlet": [1e-6, 2e-6, 4e-6, 1e-5],  # dt
    }
    if args.quick:
        stiffness, sr, gamma0 = [1e4, 1e6], [0.1, 1000.0], [0.02, 0.2]
    results = {}
    messages = {}
    for scheme, knobs in schemes.items():
        grid = np.full((len(knobs), len(stiffness), len(sr), len(gamma0)), -1, dtype=np.int8)
        overlap = np.full(grid.shape, np.nan)
        imbalance = np.full(grid.shape, np.nan)
        eta = np.full(grid.shape, np.nan)
        cpu = np.full(grid.shape, np.nan)
        for (a, knob), (b, k), (c, s), (d, g) in itertools.product(
            enumerate(knobs), enumerate(stiffness), enumerate(sr), enumerate(gamma0)
        ):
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
            imbalance[a, b, c, d] = float(ds.attrs["energy_imbalance"])
            eta[a, b, c, d] = eta_prime(ds)
            finite = bool(np.isfinite(ds.stress.values).all())
            grid[a, b, c, d] = classify(finite, overlap[a, b, c, d], imbalance[a, b, c, d])
            print(
                scheme,
                knob,
                k,
                s,
                g,
                grid[a, b, c, d],
                overlap[a, b, c, d],
                imbalance[a, b, c, d],
                eta[a, b, c, d],
                cpu[a, b, c, d],
                flush=True,
            )
        results[scheme] = (knobs, grid, overlap, imbalance, eta, cpu)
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
    for scheme, (knobs, grid, overlap, imbalance, eta, cpu) in results.items():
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
        data[f"{scheme}_status"] = (dims, grid, {"units": "1", "long_name": STATUS_MEANING})
        data[f"{scheme}_max_overlap"] = (
            dims,
            overlap,
            {"units": "a_1", "long_name": "largest overlap"},
        )
        data[f"{scheme}_energy_imbalance"] = (
            dims,
            imbalance,
            {
                "units": "1",
                "long_name": "relative energy imbalance over the period (run file "
                "attribute energy_imbalance)",
            },
        )
        data[f"{scheme}_eta_prime"] = (
            dims,
            eta,
            {"units": "1", "long_name": "eta' / mu of the total stress over the period"},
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
            extra={
                "errors": json.dumps(messages),
                "machine": json.dumps(machine()),
                "energy_tolerance": ENERGY_TOLERANCE,
                "max_overlap": MAX_OVERLAP,
            },
        ),
    )
    write_dataset(ds, RESULTS / "stability.nc")
    print(json.dumps(messages, indent=2))
    plot(results, stiffness, sr, gamma0)


def replot() -> None:
    """The figure of an existing results/benchmarks/stability.nc."""
    with xr.open_dataset(RESULTS / "stability.nc") as ds:
        results = {}
        for scheme in ("implicit", "verlet"):
            arrays = [
                ds[f"{scheme}_{name}"].values
                for name in ("status", "max_overlap", "energy_imbalance", "eta_prime", "cpu")
            ]
            results[scheme] = (ds[f"{scheme}_knob"].values.tolist(), *arrays)
        plot(results, ds.stiffness.values, ds.Sr.values, ds.gamma0.values)


def plot(results, stiffness, sr, gamma0) -> None:
    """Per scheme: health status (top row) and log10 energy imbalance (bottom row)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    colours = {-1: "white", 0: "tab:green", 1: "tab:orange", 2: "tab:red", 3: "tab:purple"}
    labels = {0: "healthy", 1: "NaN / overlap", 2: "error", 3: "energy imbalance", -1: "not run"}
    rows = 2 * len(results)
    fig, axes = plt.subplots(
        rows, len(gamma0), figsize=(3.4 * len(gamma0) + 1.2, 2.6 * rows), squeeze=False
    )
    norm = matplotlib.colors.Normalize(vmin=-7, vmax=0)
    for r, (scheme, (knobs, grid, _, imbalance, _, _)) in enumerate(results.items()):
        for col, g in enumerate(gamma0):
            top, bottom = axes[2 * r, col], axes[2 * r + 1, col]
            for a in range(len(knobs)):
                for b, k in enumerate(stiffness):
                    for c, s in enumerate(sr):
                        x = np.log10(k) + 0.15 * (a - (len(knobs) - 1) / 2)
                        y = np.log10(s)
                        top.scatter(x, y, c=colours[int(grid[a, b, c, col])], edgecolors="k", s=36)
                        value = imbalance[a, b, c, col]
                        if np.isfinite(value):
                            bottom.scatter(
                                x,
                                y,
                                c=[np.log10(max(value, 1e-7))],
                                cmap="viridis",
                                norm=norm,
                                edgecolors="k",
                                s=36,
                            )
                        else:
                            bottom.scatter(x, y, c="k", s=30, marker="x")
            knob = "tol" if scheme == "implicit" else "dt"
            top.set_title(f"{scheme}, gamma0 = {g:g}: status", fontsize=8)
            bottom.set_title(f"{scheme}, gamma0 = {g:g}: energy imbalance", fontsize=8)
            for ax in (top, bottom):
                ax.set_xlabel(
                    f"log10 stiffness; {knob} {', '.join(f'{v:g}' for v in knobs)}", fontsize=7
                )
                ax.set_ylabel("log10 Sr", fontsize=8)
                ax.set_ylim(np.log10(min(sr)) - 0.6, np.log10(max(sr)) + 0.6)
                ax.tick_params(labelsize=7)
    handles = [
        Line2D([], [], marker="o", ls="", mfc=colours[v], mec="k", label=labels[v])
        for v in (0, 1, 2, 3)
    ]
    handles.append(Line2D([], [], marker="x", ls="", color="k", label="no run file"))
    fig.legend(handles=handles, loc="upper center", ncol=5, fontsize=8)
    fig.subplots_adjust(top=0.94, bottom=0.05, hspace=0.6, wspace=0.3, right=0.86)
    cax = fig.add_axes([0.89, 0.2, 0.015, 0.6])
    mappable = matplotlib.cm.ScalarMappable(norm=norm, cmap="viridis")
    bar = fig.colorbar(mappable, cax=cax)
    bar.set_label(f"log10 |energy imbalance| (healthy <= {ENERGY_TOLERANCE:g})", fontsize=8)
    save_plot(fig, "stability")


if __name__ == "__main__":
    main()
