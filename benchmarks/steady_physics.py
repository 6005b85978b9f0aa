"""Physics check of the engine: steady-shear relative viscosity at phi = 0.40, N = 500.

Frictionless, no attraction, from the authors' phi = 0.40 seed configuration, steady shear to a
strain of 5 with the reference (Verlet) integrator at its published step. The time-averaged
eta_r over strains 1..5 must lie in the band of model.md §9 (Eilers 5.4 to Mari et al. 6.2,
with 10% allowance for statistics); with mu_c = 0.5 it must come out higher.

Usage: python benchmarks/steady_physics.py [--strain 5] [--cases frictionless,frictional]
Writes results/benchmarks/steady_physics.json and the run files next to it.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import xarray as xr
from _common import RESULTS, SEED_FILE_PHI40, write_result

from sheared.simulation import simulate

BAND = (0.9 * 5.4, 1.1 * 6.2)


def run_case(mu_c: float, strain: float, label: str) -> dict:
    config = {
        "protocol": "steady",
        "phi": 0.4,
        "N": 500,
        "Sr": "inf",
        "mu_c": mu_c,
        "length": {"strain": strain},
        "sampling": {"per_strain": 50},
        "record": {"stroboscopic": False},
        "initial": {"packing": "file", "file": str(SEED_FILE_PHI40)},
        "checkpoint": {"every_seconds": 300},
    }
    out = RESULTS / f"steady_physics_{label}.nc"
    start = time.perf_counter()
    simulate(config, out)
    wall = time.perf_counter() - start
    with xr.open_dataset(out) as ds:
        shear = ds.stress.sel(component="xy")
        late = ds.strain >= 1.0
        eta = (shear.sum("contribution") / ds.gamma_dot).where(late, drop=True).values
        parts = {
            c: float((shear.sel(contribution=c) / ds.gamma_dot).where(late, drop=True).mean())
            for c in ds.contribution.values
        }
        # block average over unit strains for a standard error
        blocks = np.array_split(eta, max(2, int(strain - 1)))
        means = np.array([b.mean() for b in blocks])
        result = {
            "mu_c": mu_c,
            "strain": strain,
            "eta_r_mean": float(eta.mean()),
            "eta_r_sem": float(means.std(ddof=1) / np.sqrt(len(means))),
            "eta_r_by_contribution": parts,
            "max_overlap": float(ds.max_overlap.max()),
            "min_gap": float(ds.min_gap.min()),
            "n_steps": int(ds.attrs["n_steps"]),
            "wall_s": wall,
            "ms_per_step": 1e3 * wall / int(ds.attrs["n_steps"]),
        }
    print(label, result)
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--strain", type=float, default=5.0)
    parser.add_argument("--cases", default="frictionless,frictional")
    args = parser.parse_args()
    cases = {"frictionless": 0.0, "frictional": 0.5}
    results = {name: run_case(cases[name], args.strain, name) for name in args.cases.split(",")}
    verdict = {}
    if "frictionless" in results:
        eta = results["frictionless"]["eta_r_mean"]
        verdict["frictionless_in_band"] = BAND[0] <= eta <= BAND[1]
    if {"frictionless", "frictional"} <= set(results):
        verdict["friction_raises_eta"] = (
            results["frictional"]["eta_r_mean"] > results["frictionless"]["eta_r_mean"]
        )
    write_result("steady_physics", {"band": BAND, "cases": results, "verdict": verdict})


if __name__ == "__main__":
    main()
