"""Contact steps of the trapezoidal stepper: Heun's single corrector against the iteration.

From the contact-rich N = 100 state of tests/fixtures/states (about 5-8 frictional contacts at
every instant; Sr = 0.1, gamma0 = 0.05, mu_c = 0.5, lubrication taper 0.02), ``--periods``
periods of the creep-free trapezoidal settings with ``fp_contact_steps`` = heun and iterate,
at 50 steps per period (the ladder shipped until 2026-12-24) and at ``--fine`` per period
(the reference: both treatments must agree there), and Heun at the paper settings (200
steps, CG 1e-7). Per variant: CPU seconds per period, eta' and contacts per sample with their
standard errors (5 batches), f_a, CG iterations and extra corrector solves per period, the largest
unconverged corrector change.

Usage: NUMBA_NUM_THREADS=1 python benchmarks/contact_steps.py [--periods 20] [--fine 200]
Writes results/benchmarks/contact_steps.json.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from _common import eta_prime_per_period, timed_run, warm_up, write_result
from long_runs import (
    GAMMA0,
    PAPER_PER_PERIOD,
    TAPER,
    batch_mean,
    paper_integrator,
    trapezoidal_integrator,
)

STATE = Path(__file__).resolve().parents[1] / "tests/fixtures/states/contact_rich_phi0.4_N100.dat"
LADDER = 50
BATCHES = 5


def config(integrator: dict, per_period: int, periods: int, sr: float) -> dict:
    return {
        "protocol": "oscillatory",
        "phi": 0.4,
        "N": 100,
        "gamma0": GAMMA0,
        "Sr": sr,
        "mu_c": 0.5,
        "progress": False,
        "length": {"periods": periods},
        "initial": {"packing": "file", "file": str(STATE)},
        "integrator": integrator,
        "sampling": {"per_period": per_period},
        "lubrication_taper": TAPER,
    }


def measure(integrator: dict, per_period: int, periods: int, sr: float) -> dict:
    cpu, ds = timed_run(config(integrator, per_period, periods, sr))
    eta = eta_prime_per_period(ds, periods, per_period)
    eta_mean, eta_se = batch_mean(eta, BATCHES)
    contacts = ds.n_contacts.values.astype(float).reshape(periods, per_period).mean(axis=1)
    contacts_mean, contacts_se = batch_mean(contacts, BATCHES)
    return {
        "steps_per_period": per_period,
        "cpu_s_per_period": cpu / periods,
        "eta_prime": eta_mean,
        "eta_prime_se": eta_se,
        "contacts_per_sample": contacts_mean,
        "contacts_per_sample_se": contacts_se,
        "f_a": float(ds.active.values.astype(bool).mean()),
        "cg_iterations_per_period": float(ds.cg_iterations.values.sum() / periods),
        "extra_corrector_solves_per_period": float(ds.fp_iterations.values.sum() / periods),
        "fp_unconverged_max": float(ds.fp_unconverged.values.max()),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--periods", type=int, default=20)
    parser.add_argument("--fine", type=int, default=200, help="steps per period, reference")
    parser.add_argument("--sr", type=float, default=0.1)
    parser.add_argument("--name", default="contact_steps")
    args = parser.parse_args()
    warm_up()
    variants = {}
    for steps in (LADDER, args.fine):
        for treatment in ("heun", "iterate"):
            integrator = trapezoidal_integrator(None, steps)
            integrator["fp_contact_steps"] = treatment
            variants[f"{treatment}_{steps}"] = measure(integrator, steps, args.periods, args.sr)
            print(treatment, steps, variants[f"{treatment}_{steps}"], flush=True)
    variants["paper_settings"] = measure(
        paper_integrator(), PAPER_PER_PERIOD, args.periods, args.sr
    )
    heun, iterate = variants[f"heun_{LADDER}"], variants[f"iterate_{LADDER}"]
    reference = variants[f"iterate_{args.fine}"]
    summary = {
        "speedup_heun_vs_iterate": iterate["cpu_s_per_period"] / heun["cpu_s_per_period"],
        "speedup_heun_vs_paper_settings": variants["paper_settings"]["cpu_s_per_period"]
        / heun["cpu_s_per_period"],
        "eta_prime_heun_minus_iterate_in_se": (heun["eta_prime"] - iterate["eta_prime"])
        / math.hypot(heun["eta_prime_se"], iterate["eta_prime_se"]),
    }
    for name in (f"heun_{LADDER}", f"iterate_{LADDER}", f"heun_{args.fine}"):
        v = variants[name]
        summary[f"eta_prime_rel_err_{name}"] = v["eta_prime"] / reference["eta_prime"] - 1.0
        summary[f"contacts_rel_err_{name}"] = (
            v["contacts_per_sample"] / reference["contacts_per_sample"] - 1.0
        )
    print(summary, flush=True)
    write_result(
        args.name,
        {
            "description": __doc__.splitlines()[0],
            "state": STATE.name,
            "Sr": args.sr,
            "periods": args.periods,
            "reference": f"iterate_{args.fine}",
            "variants": variants,
            "summary": summary,
        },
    )


if __name__ == "__main__":
    main()
