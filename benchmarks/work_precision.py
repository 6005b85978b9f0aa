"""Work-precision benchmark of the two integrators (issue: fast, accurate time integration).

Cases (N = 500, phi = 0.40, mu_c = 0.5): oscillatory gamma0 = 0.05 at Sr = 1 and Sr = 100
(2 periods), and steady shear at Sr = 100 over the same accumulated strain (0.4). All start from
one pre-sheared state (the authors' phi = 0.40 seed configuration after 10 periods at Sr = 1,
so that contacts and clusters are present), and every integrator setting repeats the same run.
The error of eta' and eta'' (eta_r in steady shear) is measured against a converged reference
(implicit, tolerance 0.005, CG residual 1e-10), and plotted against the CPU
seconds per period (per 0.2 strain in steady shear, i.e. the strain of one period).
An implicit setting is a tolerance, a CG residual and a sampling density (stress samples per
period): the adaptive steps land on every sampling instant, so the density bounds the step.
The reference samples 200 times per period, so a coarser setting's error includes the error
of its coarser Fourier projection. The errors of the lub and ctt parts (relative to the total)
are recorded too, because the stress budget of Fig. 3 depends on the split.

Usage: NUMBA_NUM_THREADS=1 python benchmarks/work_precision.py [--quick]
Writes results/benchmarks/work_precision.nc and work_precision.{pdf,png}.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np
import xarray as xr
from _common import RESULTS, SEED_FILE_PHI40, machine, warm_up

from sheared.netcdf import write_dataset
from sheared.provenance import global_attributes
from sheared.runinfo import mean_viscosity
from sheared.simulation import simulate

SEED_FILE = SEED_FILE_PHI40
CASES = {
    "osc_Sr1": {"protocol": "oscillatory", "gamma0": 0.05, "Sr": 1.0},
    "osc_Sr100": {"protocol": "oscillatory", "gamma0": 0.05, "Sr": 100.0},
    "steady_Sr100": {"protocol": "steady", "Sr": 100.0},
}
REFERENCE = {"scheme": "implicit", "tolerance": 0.005, "cg_tolerance": 1e-10}
PUBLISHED_VERLET = {"scheme": "verlet", "dt": 1e-6, "St": 0.005}
REFERENCE_SAMPLES = 200


def settings(quick: bool) -> dict[str, dict]:
    """Integrator settings: the integrator block plus the stress samples per period.

    The sampling density is part of an implicit setting because the steps land on every
    sampling instant: at 200 samples per period the step, not the tolerance, limits the cost.
    Verlet's cost does not depend on it (its step is fixed), so it keeps the 200 of the
    reference.
    """
    out = {"verlet_dt1e-6": {"integrator": PUBLISHED_VERLET, "samples": 200}}
    if not quick:
        out["verlet_dt7e-7"] = {
            "integrator": {"scheme": "verlet", "dt": 7e-7, "St": 0.005},
            "samples": 200,
        }
    for samples in (200, 100, 50, 25):
        for tol in (0.5, 0.2, 0.1):
            for cg in (1e-4, 1e-5, 1e-6):
                if quick and (cg != 1e-5 or tol not in (0.5, 0.1)):
                    continue
                out[f"implicit_s{samples}_tol{tol}_cg{cg:.0e}"] = {
                    "integrator": {
                        "scheme": "implicit",
                        "tolerance": tol,
                        "cg_tolerance": cg,
                    },
                    "samples": samples,
                }
    return out


def presheared_state(path: Path) -> Path:
    """The seed configuration after 10 periods at Sr = 1 (implicit), as a seed file."""
    from sheared.packing import Packing, write_seed_file

    config = run_config(
        CASES["osc_Sr1"], {"scheme": "implicit", "tolerance": 0.05}, 10, SEED_FILE, 200
    )
    with tempfile.TemporaryDirectory() as tmp:
        simulate(config, Path(tmp) / "pre.nc")
        with xr.open_dataset(Path(tmp) / "pre.nc") as ds:
            packing = Packing(
                positions=ds.final_position.values,
                radii=ds.radius.values,
                box_length=float(ds.attrs["box_length"]),
            )
    write_seed_file(packing, path)
    return path


def run_config(
    case: dict, integrator: dict, periods: int, start: Path, samples_per_period: int
) -> dict:
    """Run config of one benchmark run; steady shear samples as densely per 0.2 strain."""
    config = {
        "phi": 0.4,
        "N": 500,
        "mu_c": 0.5,
        "progress": False,
        "initial": {"packing": "file", "file": str(start)},
        "record": {"stroboscopic": False},
        "integrator": integrator,
        **case,
    }
    if case["protocol"] == "oscillatory":
        config["length"] = {"periods": periods}
        config["sampling"] = {"per_period": samples_per_period}
    else:
        config["length"] = {"strain": 0.2 * periods}
        config["sampling"] = {"per_strain": 5 * samples_per_period}
    return config


def measure(config: dict, periods: int) -> dict[str, float]:
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run.nc"
        cpu = time.process_time()
        simulate(config, out)
        cpu = time.process_time() - cpu
        with xr.open_dataset(out) as ds:
            visc = mean_viscosity(ds)
            steps = int(ds.steps.sum())
            max_overlap = float(ds.max_overlap.max())
    key = "eta'" if config["protocol"] == "oscillatory" else "eta_r"
    return {
        "cpu_per_period": cpu / periods,
        "eta1": visc[f"{key}_total"],
        "eta2": visc.get("eta''_total", np.nan),
        "eta1_lub": visc[f"{key}_lub"],
        "eta1_ctt": visc[f"{key}_ctt"],
        "steps": steps,
        "max_overlap": max_overlap,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer settings (for a smoke run)")
    parser.add_argument("--periods", type=int, default=2)
    args = parser.parse_args()
    warm_up()
    start = presheared_state(RESULTS / "work_precision_start.dat")
    grid = settings(args.quick)
    names = list(grid)
    table = {
        key: np.full((len(CASES), len(names)), np.nan)
        for key in (
            "cpu_per_period",
            "eta1",
            "eta2",
            "eta1_lub",
            "eta1_ctt",
            "steps",
            "max_overlap",
        )
    }
    reference = {}
    for c, (case_name, case) in enumerate(CASES.items()):
        reference[case_name] = measure(
            run_config(case, REFERENCE, args.periods, start, REFERENCE_SAMPLES), args.periods
        )
        for s, (name, setting) in enumerate(grid.items()):
            config = run_config(
                case, setting["integrator"], args.periods, start, setting["samples"]
            )
            result = measure(config, args.periods)
            for key, value in result.items():
                table[key][c, s] = value
            print(case_name, name, result, flush=True)
    ref1 = np.array([reference[c]["eta1"] for c in CASES])
    ref2 = np.array([reference[c]["eta2"] for c in CASES])
    rel_err1 = np.abs(table["eta1"] - ref1[:, None]) / np.abs(ref1[:, None])
    abs_err2 = np.abs(table["eta2"] - ref2[:, None])
    # the split matters for the stress budget (Fig. 3): errors of the parts, relative to the total
    part_err = {
        part: np.abs(
            table[f"eta1_{part}"] - np.array([reference[c][f"eta1_{part}"] for c in CASES])[:, None]
        )
        / np.abs(ref1[:, None])
        for part in ("lub", "ctt")
    }
    dims = ("case", "setting")
    ds = xr.Dataset(
        {
            "cpu_per_period": (
                dims,
                table["cpu_per_period"],
                {"units": "s", "long_name": "CPU seconds per period (or per 0.2 strain)"},
            ),
            "eta_prime": (
                dims,
                table["eta1"],
                {"units": "1", "long_name": "eta' (eta_r in steady shear) / mu"},
            ),
            "eta_double_prime": (
                dims,
                table["eta2"],
                {"units": "1", "long_name": "eta'' / mu (NaN in steady shear)"},
            ),
            "relative_error_eta_prime": (
                dims,
                rel_err1,
                {"units": "1", "long_name": "|eta' - eta'_ref| / eta'_ref"},
            ),
            **{
                f"relative_error_{part}": (
                    dims,
                    part_err[part],
                    {
                        "units": "1",
                        "long_name": f"|{part} part of eta' - reference| / reference eta' (total)",
                    },
                )
                for part in ("lub", "ctt")
            },
            "samples_per_period": (
                "setting",
                [grid[n]["samples"] for n in names],
                {"units": "1", "long_name": "stress samples per period (per 0.2 strain)"},
            ),
            "error_eta_double_prime": (
                dims,
                abs_err2,
                {"units": "1", "long_name": "|eta'' - eta''_ref| (absolute)"},
            ),
            "steps": (dims, table["steps"], {"units": "1", "long_name": "time steps"}),
            "max_overlap": (
                dims,
                table["max_overlap"],
                {"units": "a_1", "long_name": "largest overlap"},
            ),
            "reference_eta_prime": (
                "case",
                ref1,
                {"units": "1", "long_name": "reference eta' (eta_r)"},
            ),
            "reference_cpu_per_period": (
                "case",
                [reference[c]["cpu_per_period"] for c in CASES],
                {"units": "s", "long_name": "CPU seconds per period of the reference"},
            ),
        },
        coords={
            "case": ("case", list(CASES), {"units": "1", "long_name": "benchmark case"}),
            "setting": ("setting", names, {"units": "1", "long_name": "integrator setting"}),
        },
        attrs=global_attributes(
            {
                "cases": CASES,
                "settings": grid,
                "reference": REFERENCE,
                "periods": args.periods,
            },
            "work-precision benchmark of the integrators",
            extra={"machine": json.dumps(machine())},
        ),
    )
    summary = summarise(ds)
    ds.attrs["summary"] = json.dumps(summary)
    write_dataset(ds, RESULTS / "work_precision.nc")
    plot(ds)
    print(json.dumps(summary, indent=2))


def summarise(ds: xr.Dataset) -> dict:
    """Cheapest implicit setting within 1% of the reference and the speed-up over Verlet."""
    out = {}
    names = list(ds.setting.values)
    for case in ds.case.values:
        row = ds.sel(case=case)
        verlet_cpu = float(row.cpu_per_period.sel(setting="verlet_dt1e-6"))
        ok = [
            n
            for n in names
            if n.startswith("implicit")
            and float(row.relative_error_eta_prime.sel(setting=n)) <= 0.01
        ]
        best = min(ok, key=lambda n: float(row.cpu_per_period.sel(setting=n))) if ok else None
        out[str(case)] = {
            "verlet_published_cpu_per_period": verlet_cpu,
            "verlet_published_rel_error": float(
                row.relative_error_eta_prime.sel(setting="verlet_dt1e-6")
            ),
            "cheapest_implicit_within_1pct": best,
            "its_cpu_per_period": float(row.cpu_per_period.sel(setting=best)) if best else None,
            "its_rel_error": float(row.relative_error_eta_prime.sel(setting=best))
            if best
            else None,
            "its_samples_per_period": int(ds.samples_per_period.sel(setting=best))
            if best
            else None,
            "its_rel_error_lub": float(row.relative_error_lub.sel(setting=best)) if best else None,
            "its_rel_error_ctt": float(row.relative_error_ctt.sel(setting=best)) if best else None,
            "speedup_vs_verlet": verlet_cpu / float(row.cpu_per_period.sel(setting=best))
            if best
            else None,
        }
    return out


def plot(ds: xr.Dataset) -> None:
    import matplotlib
    import matplotlib.ticker

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(ds.case), figsize=(4.2 * len(ds.case), 3.6), sharey=True)
    for ax, case in zip(np.atleast_1d(axes), ds.case.values, strict=True):
        row = ds.sel(case=case)
        groups: dict[str, list[tuple[float, float]]] = {}
        for name in ds.setting.values:
            cpu = float(row.cpu_per_period.sel(setting=name))
            err = max(float(row.relative_error_eta_prime.sel(setting=name)), 1e-7)
            if str(name).startswith("verlet"):
                label = str(name).replace("_", " ")
            else:
                label = f"implicit, {int(ds.samples_per_period.sel(setting=name))} samples"
            groups.setdefault(label, []).append((cpu, err))
        for label, points in groups.items():
            cpu, err = np.array(points).T
            ax.loglog(cpu, err, "s" if label.startswith("verlet") else "o", ms=4, label=label)
        ax.axhline(0.01, color="grey", ls="--", lw=0.8)
        ax.set_title(str(case))
        ax.set_xlabel("CPU time per period (s)")
    np.atleast_1d(axes)[0].set_ylabel(r"$|\delta\eta'|/\eta'$ vs converged reference")
    np.atleast_1d(axes)[-1].legend(fontsize=6, loc="best")
    for ax in np.atleast_1d(axes):
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    fig.tight_layout()
    for ext in ("pdf", "png"):
        fig.savefig(RESULTS / f"work_precision.{ext}", dpi=150)


if __name__ == "__main__":
    main()
