"""Is the contact onset converged in the step size? First-contact periods against steps per period.

From the authors' N = 500 seed at ``--phi`` (gamma0 = 0.05, mu_c = 0.5, lubrication taper
0.02, the same physics throughout), each case Sr:periods runs each of its variants until
``periods`` and records the first period with a contact (None: none within the run):

* ``tK``: the creep-free trapezoidal settings (CG 1e-9, one step per sample) at K steps per
  period, with period skipping (whose onsets equal brute force's at K = 50,
  benchmarks/long_runs.py); ``t200`` is the shipped long-run ladder (``t50`` until 2026-12-24);
* ``hK``: Heun at the paper settings' numerics (tolerance 0.5, CG 1e-7) at K steps per
  period, brute force; ``h200`` is workflow/configs/paper.yaml's 0.16% strain per step.

Per case the reference is its finest trapezoidal variant; each variant's error is its onset
against that.

Usage: NUMBA_NUM_THREADS=1 python benchmarks/onset_convergence.py [--phi 0.5]
  [--plan "Sr:periods:variant,...;..."] [--name onset_convergence]
(the default plan: DEFAULT_PLAN below, ~25 CPU minutes)
Writes results/benchmarks/<name>.json.
"""

from __future__ import annotations

import argparse

import numpy as np
from _common import timed_run, warm_up, write_result
from long_runs import GAMMA0, case_config, paper_integrator, trapezoidal_integrator

from sheared.onset_runs import one_step_per_sample

DEFAULT_PLAN = (
    "100:820:t50,t100,t200,t400;30:200:t50,t200,h200;10:80:t50,t200,h200;"
    "3:40:t50,t200,t400,h200,h800"
)


def integrator_of(variant: str) -> tuple[dict, int]:
    """(integrator block, steps per period) of a variant tK or hK."""
    kind, steps = variant[0], int(variant[1:])
    if kind == "t":
        return trapezoidal_integrator({"enabled": True}, steps), steps
    if kind != "h":
        raise ValueError(f"variant {variant!r}: expected tK (trapezoidal) or hK (Heun)")
    integrator = paper_integrator()
    integrator["dt_max"] = one_step_per_sample(GAMMA0, steps)
    return integrator, steps


def first_contact(sr: float, periods: int, variant: str, phi: float) -> dict:
    integrator, steps = integrator_of(variant)
    cpu, ds = timed_run(case_config(sr, periods, integrator, steps, phi, None))
    f_a = ds.active.values.astype(bool).mean(axis=1)
    f_a[ds.period_extrapolated.values.astype(bool)] = 0.0  # no stroboscopic data there
    with_contact = np.flatnonzero(f_a > 0) + 1
    return {
        "variant": variant,
        "steps_per_period": steps,
        "stepper": integrator["stepper"],
        "first_contact": int(with_contact[0]) if with_contact.size else None,
        "contact_periods": int(with_contact.size),
        "periods": periods,
        "cpu_s": cpu,
        "simulated_periods": int((~ds.period_extrapolated.values.astype(bool)).sum()),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--phi", type=float, choices=[0.4, 0.5], default=0.5)
    parser.add_argument("--plan", default=DEFAULT_PLAN, help="Sr:periods:variant,...;...")
    parser.add_argument("--name", default="onset_convergence")
    args = parser.parse_args()
    warm_up()
    cases = []
    for spec in filter(None, args.plan.split(";")):
        sr_s, periods_s, variants_s = spec.split(":")
        sr, periods = float(sr_s), int(periods_s)
        runs = []
        for variant in variants_s.split(","):
            runs.append(first_contact(sr, periods, variant, args.phi))
            print(sr, runs[-1], flush=True)
        trapezoidal = [r for r in runs if r["stepper"] == "trapezoidal"]
        reference = max(trapezoidal, key=lambda r: r["steps_per_period"]) if trapezoidal else None
        for r in runs:
            ref = None if reference is None else reference["first_contact"]
            r["error_vs_reference"] = (
                None
                if ref is None or r["first_contact"] is None
                else r["first_contact"] / ref - 1.0
            )
        cases.append(
            {
                "Sr": sr,
                "phi": args.phi,
                "reference": None if reference is None else reference["variant"],
                "runs": runs,
            }
        )
    write_result(args.name, {"description": __doc__.splitlines()[0], "cases": cases})


if __name__ == "__main__":
    main()
