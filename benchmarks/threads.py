"""Threads inside one run (issue 15's last lever): the CG matrix-vector product on numba's threads.

For each N, a random phi = 0.40 packing (seed 1) at the creep-free long-run settings
(trapezoidal, 50 steps per period, CG 1e-9, lubrication taper 0.02, Sr = inf) is sheared for
``--settle-periods`` periods; then, from that state,

* the matrix-vector product alone: ``apply_resistance`` (serial) against
  ``apply_resistance_threaded`` at 1 and 2 threads, best of ``--repeat``, wall seconds;
* ``--periods`` whole periods, serial: wall and CPU seconds per period, CG iterations.
  (Whole periods with the product on 2 threads were measured at git e7c8af2, where
  solve_velocities could call it: 1.30-1.52 times slower, ``data/simulations/threads.json``.
  The solver no longer can: kernels/threaded.py says why.)

The serial part that no thread shares (the incomplete-Cholesky triangular solves, the pair
search, the right-hand side, the corrector's bookkeeping) bounds the speedup of a period:
``matvec_share`` is the fraction of a serial period spent in products (CG iterations plus
one product per solve, times the product's time), and ``amdahl_bound`` the period speedup
that 2 threads could give if only the products ran on them. ``component_wall_s_per_call``
times the other kernels of a step once each (pair collection with the resistance functions,
right-hand side, incomplete-Cholesky factorisation, one preconditioner application), serial,
against ``serial_wall_s_per_step``: where a step's time goes now.

Usage: python benchmarks/threads.py [--sizes 500 2000 8000] [--periods 2] [--name threads]
(numba must be allowed 2 threads: do not set NUMBA_NUM_THREADS=1 for this one.)
Writes results/benchmarks/<name>.json.
"""

from __future__ import annotations

import argparse
import time

import numba
import numpy as np
from _common import active_pairs, initialised_stepper, warm_up, write_result
from scaling import run_config

from sheared.kernels import forces as kf
from sheared.kernels import layout as kl
from sheared.kernels.active_set import collect_pairs
from sheared.kernels.solver import (
    PC_INCOMPLETE_CHOLESKY,
    _precondition,
    apply_resistance,
    build_rhs,
    factor_preconditioner,
)
from sheared.kernels.threaded import apply_resistance_threaded
from sheared.simulation import (
    Stepper,
    load_run_config,
)

SAMPLES_PER_PERIOD = 50


def best_wall(fn, arguments: tuple, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn(*arguments)
        times.append(time.perf_counter() - start)
    return min(times)


def periods(stepper: Stepper, first_sample: int, count: int) -> tuple[float, float, int, int]:
    """Run ``count`` periods from sample ``first_sample``: (wall s, CPU s, CG iterations,
    steps)."""
    wall, cpu = time.perf_counter(), time.process_time()
    cg = steps = 0
    diag = kf.new_diagnostics()
    for k in range(first_sample + 1, first_sample + 1 + count * SAMPLES_PER_PERIOD):
        taken, iterations, _dt = stepper.advance(k, diag)
        steps += taken
        cg += iterations
    return time.perf_counter() - wall, time.process_time() - cpu, cg, steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[500, 2000, 8000])
    parser.add_argument("--settle-periods", type=int, default=3)
    parser.add_argument("--periods", type=int, default=2)
    parser.add_argument("--repeat", type=int, default=200)
    parser.add_argument("--name", default="threads")
    args = parser.parse_args()
    if numba.config.NUMBA_NUM_THREADS < 2:
        parser.error("numba is limited to one thread (NUMBA_NUM_THREADS): unset it")
    warm_up()
    cases = []
    for n in args.sizes:
        run = load_run_config(run_config(n, float("inf"), "incomplete_cholesky", True))
        setup, state, schedule, stepper = initialised_stepper(run)
        numba.set_num_threads(1)
        periods(stepper, 0, args.settle_periods)
        sample = args.settle_periods * SAMPLES_PER_PERIOD
        solver = stepper.solver
        act_k, act = solver[kl.SV_ACT_K], solver[kl.SV_ACT]
        m, collect = active_pairs(
            setup, state, stepper, schedule.time(sample), kf.new_diagnostics()
        )
        x = np.random.default_rng(0).normal(size=(n, 6))
        y_serial = np.zeros_like(x)
        y_threaded = np.zeros_like(x)
        mass_dt = solver[kl.SV_MASS_DT]
        system = (x, setup.radius, mass_dt, act_k, act, m, state.pairs)
        partial = {t: np.zeros((t, n, 6)) for t in (1, 2)}
        matvec = {}
        matvec["serial"] = best_wall(apply_resistance, (*system, y_serial), args.repeat)
        for t in (1, 2):
            numba.set_num_threads(t)
            apply_resistance_threaded(*system, y_threaded, partial[t])
            matvec[f"threaded_{t}"] = best_wall(
                apply_resistance_threaded, (*system, y_threaded, partial[t]), args.repeat
            )
        agreement = float(np.abs(y_threaded - y_serial).max() / np.abs(y_serial).max())
        numba.set_num_threads(1)
        precond = solver[kl.SV_PRECOND]
        rhs = np.zeros_like(x)
        parts = {
            "collect_pairs": (collect_pairs, collect),
            "build_rhs": (
                build_rhs,
                (state.pos, setup.radius, setup.box, 1.0, act_k, act, m, state.pairs, rhs),
            ),
            "factor_incomplete_cholesky": (
                factor_preconditioner,
                (*system[1:], precond, PC_INCOMPLETE_CHOLESKY),
            ),
            "apply_preconditioner": (_precondition, (precond, x, y_serial)),
            "matvec": (apply_resistance, (*system, y_serial)),
        }
        components = {name: best_wall(fn, a, args.repeat) for name, (fn, a) in parts.items()}
        record = {
            "N": n,
            "active_pairs": m,
            "matvec_wall_s": matvec,
            "matvec_agreement": agreement,
            "component_wall_s_per_call": components,
        }
        wall, cpu, cg, steps = periods(stepper, sample, args.periods)
        record["serial"] = {
            "wall_s_per_period": wall / args.periods,
            "cpu_s_per_period": cpu / args.periods,
            "cg_iterations_per_period": cg / args.periods,
            "steps_per_period": steps / args.periods,
        }
        print(n, record["serial"], flush=True)
        serial = record["serial"]
        # one product per CG iteration and one per solve (the initial residual); a step of
        # the trapezoidal stepper makes at least one solve, so `steps` undercounts solves
        products = serial["cg_iterations_per_period"] + serial["steps_per_period"]
        share = products * matvec["serial"] / serial["wall_s_per_period"]
        gain = matvec["serial"] / matvec["threaded_2"]
        record["matvec_share"] = share
        record["matvec_speedup_2_threads"] = gain
        record["amdahl_bound"] = 1.0 / (1.0 - share + share / gain)
        record["serial_wall_s_per_step"] = serial["wall_s_per_period"] / serial["steps_per_period"]
        print(n, {k: v for k, v in record.items() if not isinstance(v, dict)}, flush=True)
        cases.append(record)
    write_result(
        args.name,
        {
            "settings": "phi 0.4 random packing seed 1, Sr inf, trapezoidal 50/period, CG 1e-9,"
            " taper 0.02",
            "settle_periods": args.settle_periods,
            "periods": args.periods,
            "cases": cases,
        },
    )


if __name__ == "__main__":
    main()
