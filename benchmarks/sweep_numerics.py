"""The default oscillatory sweeps' numerics against the creep-free ladder, on the sweeps' own runs.

For each Sr, the run config that the workflow builds for the oscillatory sweep point (phi,
seed 1, gamma0 = 0.05; ``config.yaml`` resolved against its schema, sheared.sweeps.run_config)
runs twice: as configured (the default integrator, Heun at the default samples per period) and
at the creep-free ladder (sheared.onset_runs.creep_free_integrator, CREEP_FREE_SAMPLES steps
per period, lubrication_taper CREEP_FREE_TAPER). Per run: CPU seconds, the first period with a
contact, the late f_a (mean over the second half of the periods, with a standard error from
four batches) and the late stroboscopic MSD per period (likewise).

Usage: NUMBA_NUM_THREADS=1 python benchmarks/sweep_numerics.py [--phi 0.5] [--sr 1 3 10 30 100]
  [--config config.yaml] [--name sweep_numerics]
Writes results/benchmarks/<name>.json.
"""

from __future__ import annotations

import argparse
import copy
from pathlib import Path

import numpy as np
from _common import msd_per_period, timed_run, write_result

from sheared.analysis.activity import active_fraction
from sheared.config import load_yaml, validate
from sheared.onset_runs import CREEP_FREE_SAMPLES, CREEP_FREE_TAPER, creep_free_integrator
from sheared.simulation import load_run_config
from sheared.sweeps import run_config, run_id

ROOT = Path(__file__).resolve().parents[1]


def late_mean(series: np.ndarray) -> tuple[float, float]:
    """Mean of the second half of ``series`` and its standard error from four batch means."""
    late = series[series.size // 2 :]
    batches = np.array([b.mean() for b in np.array_split(late, 4)])
    return float(late.mean()), float(batches.std(ddof=1) / 2.0)


def measure(run: dict) -> dict:
    """Run ``run`` (stroboscopic frames on) and summarise it."""
    cpu, ds = timed_run(run)
    f_a = active_fraction(ds)["f_a"].values
    touched = np.flatnonzero(f_a > 0)
    f_a_late, f_a_se = late_mean(f_a)
    msd_late, msd_se = late_mean(msd_per_period(ds))
    return {
        "cpu_s": cpu,
        "first_contact": int(touched[0] + 1) if touched.size else None,
        "contact_periods": int(touched.size),
        "f_a_late": f_a_late,
        "f_a_late_se": f_a_se,
        "msd_per_period_late_a1sq": msd_late,
        "msd_per_period_late_se_a1sq": msd_se,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--phi", type=float, default=0.5)
    parser.add_argument("--sr", type=float, nargs="+", default=[1.0, 3.0, 10.0, 30.0, 100.0])
    parser.add_argument("--config", type=Path, default=ROOT / "config.yaml")
    parser.add_argument("--name", default="sweep_numerics")
    args = parser.parse_args()
    schema = load_yaml(ROOT / "workflow" / "schemas" / "config.schema.yaml")
    config = validate(load_yaml(args.config), schema, source=str(args.config))
    cases = []
    for sr in args.sr:
        base = run_config(config, run_id("oscillatory", phi=args.phi, seed=1, Sr=sr, gamma0=0.05))
        base["progress"] = False
        base["record"] = {"stroboscopic": True}
        ladder = copy.deepcopy(base)
        ladder["integrator"].update(creep_free_integrator(base["gamma0"], CREEP_FREE_SAMPLES))
        ladder["sampling"]["per_period"] = CREEP_FREE_SAMPLES
        ladder["lubrication_taper"] = CREEP_FREE_TAPER
        case = {"Sr": sr, "as_configured": measure(base), "creep_free_ladder": measure(ladder)}
        print(case, flush=True)
        cases.append(case)
    write_result(
        args.name,
        {
            "description": __doc__.splitlines()[0],
            "settings": {
                "config": str(args.config.name),
                "phi": args.phi,
                "N": load_run_config(base)["N"],
                "periods": base["length"]["periods"],
                "integrator_as_configured": base["integrator"],
                "samples_per_period_as_configured": base["sampling"]["per_period"],
                "ladder_steps_per_period": CREEP_FREE_SAMPLES,
            },
            "cases": cases,
        },
    )


if __name__ == "__main__":
    main()
