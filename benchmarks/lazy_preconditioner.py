"""Lazy preconditioner factorisation (integrator.lazy_preconditioner) against factoring at once.

With the trapezoidal stepper's period recall most solves of an idle period start converged, so
most of the incomplete-Cholesky factorisations that the steps ask for (one call a fifth of an
idle step, benchmarks/threads.py) serve no CG iteration. The lazy variant builds an asked-for
factor only once a solve of the step must iterate. Per case, the same run (the long-run
settings: trapezoidal, ``--steps`` per period, CG 1e-9, taper 0.02, brute force) with
``lazy_preconditioner`` false, then true, in the same process: CPU seconds and CG iterations
per period, and the largest relative difference of eta' per period between the two (both
solve to the CG tolerance, so it must stay at that level).

Cases: the authors' N = 500 seeds at phi = 0.40 (Sr = inf: idle) and 0.50 (Sr = 100: its
close pair passes 2.6e-5 a_1 from contact every period), and the contact-rich N = 100 state of
tests/fixtures/states at Sr = 0.1 (5-8 frictional contacts at every instant).

Usage: NUMBA_NUM_THREADS=1 python benchmarks/lazy_preconditioner.py [--periods 20]
  [--steps 200]
Writes results/benchmarks/lazy_preconditioner.json.
"""

from __future__ import annotations

import argparse
import math

import numpy as np
from _common import eta_prime_per_period, timed_run, warm_up, write_result
from contact_steps import config as contact_rich_config
from long_runs import GAMMA0, PER_PERIOD, case_config, trapezoidal_integrator

#: the authors' seeds: case -> (phi, Sr); then the contact-rich N = 100 state
SEED_CASES = {"seed_phi0.4_Sr_inf": (0.4, math.inf), "seed_phi0.5_Sr100": (0.5, 100.0)}
CONTACT_RICH = "contact_rich_N100_Sr0.1"


def integrator(steps: int, lazy: bool) -> dict:
    block = trapezoidal_integrator(None, steps)
    block["lazy_preconditioner"] = lazy
    return block


def run_config(case: str, lazy: bool, args: argparse.Namespace) -> dict:
    """The run config of ``case`` with ``lazy_preconditioner`` = ``lazy``."""
    block = integrator(args.steps, lazy)
    if case == CONTACT_RICH:
        return contact_rich_config(block, args.steps, args.contact_periods, 0.1)
    phi, sr = SEED_CASES[case]
    return case_config(sr, args.periods, block, args.steps, phi, None)


def measure(config: dict, periods: int, steps: int) -> dict:
    cpu, ds = timed_run(config)
    return {
        "cpu_s_per_period": cpu / periods,
        "cg_iterations_per_period": float(ds.cg_iterations.values.sum() / periods),
        "eta_prime": eta_prime_per_period(ds, periods, steps),
        "contacts_per_sample": float(ds.n_contacts.values.mean()),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--periods", type=int, default=20)
    parser.add_argument("--contact-periods", type=int, default=10)
    parser.add_argument(
        "--steps", type=int, default=PER_PERIOD, help="steps (= samples) per period"
    )
    parser.add_argument("--name", default="lazy_preconditioner")
    args = parser.parse_args()
    warm_up()
    results = []
    for name in (*SEED_CASES, CONTACT_RICH):
        periods = args.contact_periods if name == CONTACT_RICH else args.periods
        eager = measure(run_config(name, False, args), periods, args.steps)
        lazy = measure(run_config(name, True, args), periods, args.steps)
        eta_diff = float(np.max(np.abs(lazy["eta_prime"] / eager["eta_prime"] - 1.0)))
        row = {
            "case": name,
            "periods": periods,
            "cpu_s_per_period_eager": eager["cpu_s_per_period"],
            "cpu_s_per_period_lazy": lazy["cpu_s_per_period"],
            "speedup": eager["cpu_s_per_period"] / lazy["cpu_s_per_period"],
            "cg_iterations_per_period_eager": eager["cg_iterations_per_period"],
            "cg_iterations_per_period_lazy": lazy["cg_iterations_per_period"],
            "eta_prime_max_rel_diff": eta_diff,
            "contacts_per_sample_eager": eager["contacts_per_sample"],
            "contacts_per_sample_lazy": lazy["contacts_per_sample"],
        }
        print(row, flush=True)
        results.append(row)
    write_result(
        args.name,
        {
            "description": __doc__.splitlines()[0],
            "steps_per_period": args.steps,
            "gamma0": GAMMA0,
            "cases": results,
        },
    )


if __name__ == "__main__":
    main()
