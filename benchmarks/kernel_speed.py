"""CPU time of the two integrators on fixed small runs: the speed check of a kernel change.

Usage: python benchmarks/kernel_speed.py [--label NAME] [--repeat 3]
Runs, after a compile warm-up, an implicit oscillatory run (N = 500, five periods) and a
Verlet one (N = 100, three periods, dt = 2e-5) ``--repeat`` times each and writes the best and
median process CPU time of each to results/benchmarks/kernel_speed_<label>.json with the
machine's description. CPU time, not wall time: the machine may be shared. Compare two labels
measured on the same machine (e.g. before and after a change, checked out in turn).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import tempfile
import time
from pathlib import Path

from sheared.simulation import simulate

_BASE = {
    "phi": 0.45,
    "protocol": "oscillatory",
    "gamma0": 0.05,
    "Sr": 1.0,
    "mu_c": 0.5,
    "seed": 2,
}
CASES = {
    "implicit_N500_5periods": {
        **_BASE,
        "N": 500,
        "length": {"periods": 5},
        "integrator": {"scheme": "implicit"},
        "sampling": {"per_period": 20},
    },
    "verlet_N100_3periods": {
        **_BASE,
        "N": 100,
        "length": {"periods": 3},
        "integrator": {"scheme": "verlet", "St": 0.05, "dt": 2e-5},
        "sampling": {"per_period": 10},
    },
}


def _warm_up(tmp: Path) -> None:
    for name, case in CASES.items():
        small = {**case, "N": 20, "length": {"periods": 1}}
        simulate({**small, "progress": False}, tmp / f"warm_{name}.nc")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--label", default="current")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--out", type=Path, default=Path("results/benchmarks"))
    args = parser.parse_args()
    results = {}
    with tempfile.TemporaryDirectory() as tmpdir:
        tmp = Path(tmpdir)
        _warm_up(tmp)
        for name, case in CASES.items():
            times = []
            for r in range(args.repeat):
                cfg = {**case, "progress": False}
                start = time.process_time()
                simulate(cfg, tmp / f"{name}_{r}.nc")
                times.append(time.process_time() - start)
            results[name] = {"best_cpu_s": min(times), "median_cpu_s": statistics.median(times)}
            print(name, results[name], flush=True)
    record = {
        "label": args.label,
        "machine": {
            "platform": platform.platform(),
            "processor": platform.processor(),
            "cpus": os.cpu_count(),
            "python": platform.python_version(),
        },
        "cases": results,
    }
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / f"kernel_speed_{args.label}.json"
    tmp_path = path.with_suffix(".json.tmp")
    tmp_path.write_text(json.dumps(record, indent=1))
    tmp_path.replace(path)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
