"""Speed of the reference (Verlet) integrator: milliseconds per step at N = 500, phi = 0.40.

Oscillatory shear (gamma0 = 0.05, Sr = 4.29, mu_c = 0.5: the authors' released case) from the
authors' seed configuration, one numba thread. The kernels are compiled (and cached) by a
warm-up call before timing. Also times the same run with lubrication switched off, to show
what a disabled interaction costs.

Usage: NUMBA_NUM_THREADS=1 python benchmarks/engine.py [--samples 20]
Writes results/benchmarks/engine.json. Reference: the authors' Fortran code takes about
2.3-2.9 ms per step on one core of this machine type (the project's performance target).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from _common import SEED_FILE_PHI40, write_result

from sheared.dimensionless import code_parameters
from sheared.simulation import Schedule, checkpoint_path, load_run_config, simulate

AUTHORS_MS_PER_STEP = 2.3


def config(lubrication: bool = True) -> dict:
    return {
        "protocol": "oscillatory",
        "phi": 0.4,
        "N": 500,
        "gamma0": 0.05,
        "Sr": 4.29,
        "mu_c": 0.5,
        "progress": False,
        "record": {"stroboscopic": False},
        "interactions": {"lubrication": lubrication},
        "initial": {"packing": "file", "file": str(SEED_FILE_PHI40)},
        "length": {"periods": 1},
        "sampling": {"per_period": 200},
    }


def time_steps(cfg: dict, samples: int) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "bench.nc"
        simulate(cfg, out, stop_after_samples=1)  # compile + first sample
        checkpoint_path(out).unlink()
        start = time.perf_counter()
        simulate(cfg, out, stop_after_samples=samples)
        wall = time.perf_counter() - start
    run = load_run_config(cfg)
    steps = samples * Schedule(run, code_parameters(run)).steps_per_sample
    return {
        "steps": steps,
        "wall_s": wall,
        "ms_per_step": 1e3 * wall / steps,
        "steps_per_second": steps / wall,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=20)
    args = parser.parse_args()
    full = time_steps(config(True), args.samples)
    no_lub = time_steps(config(False), args.samples)
    run = load_run_config(config())
    schedule = Schedule(run, code_parameters(run))
    period_s = full["ms_per_step"] * 1e-3 * schedule.steps_per_sample * schedule.per_frame
    result = {
        "case": "oscillatory phi=0.40 N=500 gamma0=0.05 Sr=4.29 mu_c=0.5, dt=1e-6/gdot_ref",
        "reference_integrator": full,
        "without_lubrication": no_lub,
        "seconds_per_period": period_s,
        "authors_ms_per_step": AUTHORS_MS_PER_STEP,
        "speedup_vs_authors": AUTHORS_MS_PER_STEP / full["ms_per_step"],
        "goal_ms_per_step": 0.1,
        "goal_met": full["ms_per_step"] <= 0.1,
    }
    print(result)
    write_result("engine", result)


if __name__ == "__main__":
    main()
