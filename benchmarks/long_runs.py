"""Long runs: period skipping (envelope following, sheared.envelope) against brute force.

Each case runs the authors' phi = 0.40, N = 500 seed at gamma0 = 0.05 with the creep-free
trapezoidal settings (sheared.onset_runs.CREEP_FREE_SAMPLES = 200 samples per period, one
step per sample, CG 1e-9, lubrication_taper 0.02), in the same process and on the same machine:

* brute force over a common span of ``--span`` periods (``--span-active`` for the active case,
  long enough for its onset), and the fast method (integrator.period_skipping) over the same
  span: eta' per period compared at every period the fast run simulated, the contact onset of
  both (the first period with a contact after a contact-free one, as the analysis defines it);
* the fast method alone over ``--long`` periods (Sr = inf and 100): its CPU per period, and at
  Sr = inf the spurious-contact horizon (the first contact, or none within the run);
* brute-force cost over ``--long`` periods is extrapolated linearly from its measured CPU per
  period over the span (stated in the result as ``cpu_s_brute_basis``);
* at Sr = 100, the fast method over the span at several tolerances: cost against error (figure);
* ``--active Sr:lead``: the cost where contacts exist (no period can be skipped): from the
  state after ``lead`` periods (past the onset), ``--active-window`` periods of brute force,
  of the fast method, of the paper settings, of brute force with the other treatment of
  contact steps (``fp_contact_steps``) and (unless ``--no-before``) of brute force with the
  previous stop's numerics (``BEFORE``: no contact-solve preconditioner refresh, no stall
  stop, no period recall), with eta' of each against brute force;
* for reference, ``--paper-span`` periods at workflow/configs/paper.yaml's numerics (Heun,
  0.16% strain per step, CG 1e-7), the brute force the issue measured at 0.64 s per period.

Usage: NUMBA_NUM_THREADS=1 python benchmarks/long_runs.py [--quick] [--phi 0.4]
  [--cases Sr:span:long,...] [--name long_runs]
Writes results/benchmarks/<name>.{json,pdf,png}.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import time
from pathlib import Path

import numpy as np
from _common import (
    RESULTS,
    SEED_FILES,
    eta_prime_per_period,
    package_defaults,
    save_plot,
    seed_run_config,
    timed_run,
    warm_up,
    write_result,
)

from sheared.analysis.activity import contact_onset
from sheared.envelope import periodic_increment
from sheared.onset_runs import CREEP_FREE_SAMPLES, CREEP_FREE_TAPER, creep_free_integrator
from sheared.simulation import load_run_config

GAMMA0 = 0.05
PER_PERIOD = CREEP_FREE_SAMPLES  # the creep-free ladder's steps (= samples) per period
PAPER_PER_PERIOD = 200  # workflow/configs/paper.yaml's samples per period
TAPER = CREEP_FREE_TAPER


def trapezoidal_integrator(skipping: dict | None, steps: int = PER_PERIOD) -> dict:
    """The creep-free settings (sheared.onset_runs.creep_free_integrator) at ``steps`` per
    period over the package defaults, with the period_skipping block ``skipping``."""
    integrator, _ = package_defaults("implicit")
    integrator.update(creep_free_integrator(GAMMA0, steps))
    integrator["period_skipping"] = {"enabled": False} if skipping is None else skipping
    return integrator


def case_config(
    sr, periods: int, integrator: dict, per_period: int, phi: float, seed_file: str | None
) -> dict:
    """The run config of every run here: the authors' seed at ``phi`` (or ``seed_file``),
    gamma0 = 0.05, lubrication taper 0.02, with ``integrator`` and ``per_period`` samples."""
    config = seed_run_config(sr, GAMMA0, periods, integrator, per_period, phi)
    config["lubrication_taper"] = TAPER
    if seed_file:
        config["initial"] = {"packing": "file", "file": seed_file}
    return config


#: The creep-free numerics as of the previous stop (git c2d13e1): the preconditioner
#: refactored once per step, the corrector iterated to fp_max_iterations even where it
#: stalls, and each corrector started from Euler's predictor.
BEFORE = {"preconditioner_refresh": "step", "fp_stall_iterations": 0, "recall_period": False}


def paper_integrator() -> dict:
    """workflow/configs/paper.yaml's numerics (Heun, 0.16% strain per step, CG 1e-7, 200
    samples per period): today's brute force at the paper settings, timed for reference."""
    integrator, _ = package_defaults("implicit")
    integrator.update(tolerance=0.5, dt_max=0.0016, cg_tolerance=1e-7)
    integrator["period_skipping"] = {"enabled": False}
    return integrator


def paper_cpu_per_period(sr, periods: int, phi: float, seed_file: str | None = None) -> float:
    """CPU s per period of ``periods`` periods at the paper settings (same seed and physics)."""
    config = case_config(sr, periods, paper_integrator(), PAPER_PER_PERIOD, phi, seed_file)
    cpu, _ = timed_run(config)
    return cpu / periods


def other_contact_steps() -> str:
    """The fp_contact_steps value that is not the package default."""
    default = trapezoidal_integrator(None)["fp_contact_steps"]
    return "iterate" if default == "heun" else "heun"


def active_state(
    sr, lead: int, window: int, phi: float, skipping: dict, before: bool = True
) -> dict:
    """Cost where contacts exist and periods cannot be skipped: the fast method runs ``lead``
    periods from the authors' seed (past the onset at this Sr), and from its last stroboscopic
    state (written as a seed file; contact stretches start afresh) brute force, the fast
    method, the paper settings, brute force with the other fp_contact_steps
    (:func:`other_contact_steps`) and, with ``before``, brute force with the previous stop's
    numerics (:data:`BEFORE`) each run ``window`` periods, timed."""
    import tempfile

    from sheared.packing import Packing, read_seed_file, write_seed_file

    lead_run = run_case(sr, lead, skipping, phi)
    seed = read_seed_file(SEED_FILES[phi])
    with tempfile.TemporaryDirectory() as tmp:
        state = Path(tmp) / "active_state.dat"
        positions = lead_run["final_positions"] % lead_run["box"]
        write_seed_file(Packing(positions, seed.radii, lead_run["box"]), state)
        brute = run_case(sr, window, None, phi, str(state))
        fast = run_case(sr, window, skipping, phi, str(state))
        paper = paper_cpu_per_period(sr, window, phi, str(state))
        other = other_contact_steps()
        alternative = run_case(sr, window, None, phi, str(state), {"fp_contact_steps": other})
        previous = run_case(sr, window, None, phi, str(state), BEFORE) if before else None
    batches = max(2, min(5, window // 2))
    eta_brute, eta_brute_se = batch_mean(brute["eta_prime"], batches)
    eta_other, eta_other_se = batch_mean(alternative["eta_prime"], batches)
    record = {
        "Sr": sr,
        "phi": phi,
        "lead_periods": lead,
        "lead_onset": lead_run["onset"],
        "lead_cpu_s": lead_run["cpu_s"],
        "lead_simulated_periods": lead_run["simulated_periods"],
        "window_periods": window,
        "f_a_window_mean": float(np.nanmean(brute["f_a"])),
        "contacts_per_sample_window": brute["contacts_per_sample"],
        "cpu_s_per_period_brute": brute["cpu_s"] / window,
        "cpu_s_per_period_fast": fast["cpu_s"] / window,
        "cpu_s_per_period_paper_settings": paper,
        "simulated_periods_fast": fast["simulated_periods"],
        "speedup_fast_vs_brute": brute["cpu_s"] / fast["cpu_s"],
        "speedup_fast_vs_paper_settings": paper * window / fast["cpu_s"],
        "cg_iterations_per_period_brute": brute["cg_per_simulated_period"],
        "eta_prime_mean_brute": eta_brute,
        "eta_prime_se_brute": eta_brute_se,
        "f_a_mean_brute": float(np.nanmean(brute["f_a"])),
        "contact_steps_brute": trapezoidal_integrator(None)["fp_contact_steps"],
        "contact_steps_other": other,
        "cpu_s_per_period_other_contact_steps": alternative["cpu_s"] / window,
        "cg_iterations_per_period_other_contact_steps": alternative["cg_per_simulated_period"],
        "eta_prime_mean_other_contact_steps": eta_other,
        "eta_prime_other_contact_steps_diff_in_se": (eta_brute - eta_other)
        / math.hypot(eta_brute_se, eta_other_se),
        "f_a_mean_other_contact_steps": float(np.nanmean(alternative["f_a"])),
        "contacts_per_sample_other_contact_steps": alternative["contacts_per_sample"],
    }
    if previous is not None:
        eta_before, eta_before_se = batch_mean(previous["eta_prime"], batches)
        record.update(
            {
                "contacts_per_sample_before": previous["contacts_per_sample"],
                "cpu_s_per_period_before": previous["cpu_s"] / window,
                "cg_iterations_per_period_before": previous["cg_per_simulated_period"],
                "speedup_brute_vs_before": previous["cpu_s"] / brute["cpu_s"],
                "eta_prime_mean_before": eta_before,
                "eta_prime_diff_in_se": (eta_brute - eta_before)
                / math.hypot(eta_brute_se, eta_before_se),
                "f_a_mean_before": float(np.nanmean(previous["f_a"])),
            }
        )
    return record


def run_case(
    sr,
    periods: int,
    skipping: dict | None,
    phi: float = 0.4,
    seed_file: str | None = None,
    overrides: dict | None = None,
) -> dict:
    """One run from the authors' seed at ``phi`` (or from ``seed_file``), with the
    integrator keys ``overrides`` on top of the creep-free settings; its CPU time and
    per-period series."""
    integrator = trapezoidal_integrator(skipping)
    integrator.update(overrides or {})
    config = case_config(sr, periods, integrator, PER_PERIOD, phi, seed_file)
    cpu, ds = timed_run(config)
    eta = eta_prime_per_period(ds, periods, PER_PERIOD)
    skipped = ds.period_extrapolated.values.astype(bool)
    f_a = ds.active.values.astype(bool).mean(axis=1)
    f_a[skipped] = np.nan
    _, onset, _ = contact_onset(f_a)
    first_contact = np.flatnonzero(np.nan_to_num(f_a) > 0)
    cg = ds.cg_iterations.values.reshape(periods, PER_PERIOD).sum(axis=1)
    return {
        "cpu_s": cpu,
        "eta_prime": eta,
        "skipped": skipped,
        "f_a": f_a,
        "onset": onset,
        "first_contact": float(first_contact[0] + 1) if first_contact.size else math.nan,
        "final_positions": ds.positions.values[-1],
        "box": float(ds.attrs["box_length"]),
        "cg_per_simulated_period": float(np.mean(cg[~skipped])),
        "simulated_periods": int((~skipped).sum()),
        "rejected": int(ds.attrs.get("skip_n_rejected", 0)),
        "min_gap": float(np.nanmin(ds.min_gap.values)),
        "initial_positions": ds.positions.values[0],
        "contacts_per_sample": float(
            np.mean(ds.n_contacts.values[~np.repeat(skipped, PER_PERIOD)])
        ),
    }


def batch_mean(series: np.ndarray, batches: int = 10) -> tuple[float, float]:
    """Mean of the finite values and its standard error from ``batches`` batch means."""
    x = series[np.isfinite(series)]
    if x.size < 2 * batches:
        return float(np.mean(x)) if x.size else math.nan, math.nan
    means = [np.mean(b) for b in np.array_split(x, batches)]
    return float(np.mean(x)), float(np.std(means, ddof=1) / math.sqrt(batches))


def msd_final(run: dict) -> tuple[float, float]:
    """Stroboscopic MSD from the first to the last frame (a_1^2; the last period is always
    simulated) and its standard error over the particles."""
    d = periodic_increment(run["final_positions"], run["initial_positions"], run["box"])
    sq = np.sum(d * d, axis=1)
    return float(np.mean(sq)), float(np.std(sq, ddof=1) / math.sqrt(sq.size))


def statistics(brute: dict, fast: dict) -> dict:
    """f_a over the simulated periods from the brute-force onset on, and the final MSD, of
    both runs, with their difference in units of its standard error."""
    start = 0 if math.isnan(brute["onset"]) else int(brute["onset"]) - 1
    sim = ~fast["skipped"]
    fa_b, se_b = batch_mean(np.where(sim, brute["f_a"], np.nan)[start:])
    fa_f, se_f = batch_mean(fast["f_a"][start:])
    msd_b, mse_b = msd_final(brute)
    msd_f, mse_f = msd_final(fast)
    return {
        "f_a_mean_brute": fa_b,
        "f_a_mean_fast": fa_f,
        "f_a_diff_in_se": (fa_f - fa_b) / math.hypot(se_b, se_f) if se_b + se_f > 0 else math.nan,
        "msd_final_brute_a1sq": msd_b,
        "msd_final_fast_a1sq": msd_f,
        "msd_diff_in_se": (msd_f - msd_b) / math.hypot(mse_b, mse_f) if mse_b + mse_f else math.nan,
    }


def compare(brute: dict, fast: dict) -> dict:
    """Accuracy of the fast run against brute force over the same span."""
    sim = ~fast["skipped"]
    rel = (fast["eta_prime"][sim] - brute["eta_prime"][sim]) / brute["eta_prime"][sim]
    mean_fast = float(np.mean(fast["eta_prime"][sim]))
    mean_brute_same = float(np.mean(brute["eta_prime"][sim]))
    mean_brute_all = float(np.mean(brute["eta_prime"]))
    d = fast["final_positions"] - brute["final_positions"]
    d -= brute["box"] * np.round(d / brute["box"])
    return {
        "eta_prime_rel_err": float(np.max(np.abs(rel))),
        "eta_prime_rel_err_mean_same_periods": (mean_fast - mean_brute_same) / mean_brute_same,
        "eta_prime_rel_err_mean_all_periods": (mean_fast - mean_brute_all) / mean_brute_all,
        "final_position_err_a1": float(np.max(np.linalg.norm(d, axis=1))),
    }


def contact_periods(run: dict) -> list[int]:
    """The periods (from 1) in which a particle had a contact (simulated periods only)."""
    return [int(p) + 1 for p in np.flatnonzero(np.nan_to_num(run["f_a"]) > 0)]


def onset_ok(brute: float, fast: float) -> bool | None:
    if math.isnan(brute) and math.isnan(fast):
        return True
    if math.isnan(brute) or math.isnan(fast):
        return False
    return abs(fast - brute) <= 0.1 * brute


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--span", type=int, default=200, help="brute-force span (periods)")
    parser.add_argument("--span-active", type=int, default=300, help="span of the Sr = 1 case")
    parser.add_argument("--long", type=int, default=5000, help="fast-only run length (periods)")
    parser.add_argument("--horizon", type=int, default=10000, help="Sr = inf fast run length")
    parser.add_argument("--tolerances", type=float, nargs="+", default=[1e-6, 1e-4, 1e-3])
    parser.add_argument("--quick", action="store_true", help="short spans (a smoke test)")
    parser.add_argument("--phi", type=float, choices=[0.4, 0.5], default=0.4, help="seed's phi")
    parser.add_argument(
        "--cases",
        default=None,
        help="Sr:span:long,... (Sr may be inf; long 0 = no fast-only long run); default "
        "inf:SPAN:HORIZON,100:SPAN:LONG,1:SPAN_ACTIVE:0",
    )
    parser.add_argument(
        "--near-fraction",
        type=float,
        default=None,
        help="period_skipping.near_fraction of the fast runs (default: the schema's, 0.1)",
    )
    parser.add_argument("--name", default="long_runs", help="result file name")
    parser.add_argument(
        "--paper-span", type=int, default=10, help="periods timed at the paper settings (0: none)"
    )
    parser.add_argument(
        "--active",
        default="",
        help="Sr:lead,... active-state costs: lead periods past the onset, then --active-window "
        "periods of each method from there (e.g. 1:260,10:2600)",
    )
    parser.add_argument("--active-window", type=int, default=10, help="periods timed per method")
    parser.add_argument(
        "--no-before",
        action="store_true",
        help="active states: leave out the previous numerics (BEFORE; 98 s per period in the "
        "contact-rich Sr = 0.03 state)",
    )
    parser.add_argument(
        "--figure-only", action="store_true", help="redraw the figure from long_runs.json"
    )
    args = parser.parse_args()
    if args.figure_only:
        figure(json.loads((RESULTS / f"{args.name}.json").read_text())["cases"], args.name)
        return
    if args.quick:
        args.span, args.span_active, args.long, args.horizon = 20, 20, 100, 200
        args.tolerances = [1e-5]
    warm_up()
    skipping = {"enabled": True}
    if args.near_fraction is not None:
        skipping["near_fraction"] = args.near_fraction
    wall0 = time.time()
    cases = []
    if args.cases is None:
        specs = [("inf", args.span, args.horizon), (100.0, args.span, args.long)]
        specs.append((1.0, args.span_active, 0))
    else:
        specs = []
        for spec in filter(None, args.cases.split(",")):
            sr_s, span_s, long_s = spec.split(":")
            specs.append(("inf" if sr_s == "inf" else float(sr_s), int(span_s), int(long_s)))
    for sr, span, long in specs:
        brute = run_case(sr, span, None, args.phi)
        fast = run_case(sr, span, skipping, args.phi)
        paper = paper_cpu_per_period(sr, args.paper_span, args.phi) if args.paper_span else None
        case = {
            "Sr": sr,
            "phi": args.phi,
            "N": 500,
            "periods": span,
            "cpu_s_brute": brute["cpu_s"],
            "cpu_s_fast": fast["cpu_s"],
            "speedup": brute["cpu_s"] / fast["cpu_s"],
            "cpu_s_per_period_brute": brute["cpu_s"] / span,
            "cpu_s_per_period_fast": fast["cpu_s"] / span,
            "cpu_s_per_period_paper_settings": paper,
            "paper_settings_periods_timed": args.paper_span,
            "speedup_vs_paper_settings": None if paper is None else paper * span / fast["cpu_s"],
            "simulated_periods_fast": fast["simulated_periods"],
            "rejected_jumps_fast": fast["rejected"],
            "cg_iterations_per_period_brute": brute["cg_per_simulated_period"],
            "cg_iterations_per_simulated_period_fast": fast["cg_per_simulated_period"],
            **compare(brute, fast),
            **statistics(brute, fast),
            "onset_brute": brute["onset"],
            "onset_fast": fast["onset"],
            "first_contact_brute": brute["first_contact"],
            "first_contact_fast": fast["first_contact"],
            # every period with a contact: after the first, contacts may recur (a pair pushed
            # open by its contact and closed again by attraction)
            "contact_periods_brute": contact_periods(brute),
            "contact_periods_fast": contact_periods(fast),
            "onset_within_10_percent": onset_ok(brute["onset"], fast["onset"]),
            "min_gap_brute": brute["min_gap"],
        }
        if long:
            run = run_case(sr, long, skipping, args.phi)
            case["long"] = {
                "periods": long,
                "cpu_s_fast": run["cpu_s"],
                "cpu_s_per_period_fast": run["cpu_s"] / long,
                "cpu_s_brute_extrapolated": brute["cpu_s"] / span * long,
                "cpu_s_brute_basis": f"linear in periods from the {span}-period brute-force run",
                "speedup_vs_extrapolated_brute": brute["cpu_s"] / span * long / run["cpu_s"],
                "speedup_vs_extrapolated_paper_settings": (
                    None if paper is None else paper * long / run["cpu_s"]
                ),
                "simulated_periods": run["simulated_periods"],
                "rejected_jumps": run["rejected"],
                "first_contact": run["first_contact"],
                "onset": run["onset"],
                "contact_periods": contact_periods(run),
            }
            if sr == "inf":
                case["horizon"] = {
                    "periods_run": long,
                    "first_spurious_contact": run["first_contact"],
                    "result": (
                        f"no contact in {long} periods"
                        if math.isnan(run["first_contact"])
                        else f"first spurious contact at period {run['first_contact']:.0f}"
                    ),
                    "method": "fast run (period skipping); brute force only over the span",
                }
        if sr == 100.0:
            sweep = []
            for tol in args.tolerances:
                s = {"enabled": True, "tolerance": tol}
                r = run_case(sr, span, s, args.phi)
                sweep.append({"tolerance": tol, "cpu_s": r["cpu_s"], **compare(brute, r)})
            default = trapezoidal_integrator(skipping)["period_skipping"]
            sweep.append(
                {
                    "tolerance": load_run_config(
                        {"phi": 0.4, "N": 500, "integrator": {"period_skipping": default}}
                    )["integrator"]["period_skipping"]["tolerance"],
                    "cpu_s": fast["cpu_s"],
                    **compare(brute, fast),
                    "default": 1,
                }
            )
            case["tolerance_sweep"] = sorted(sweep, key=lambda x: x["tolerance"])
        cases.append(case)
        print({k: v for k, v in case.items() if not isinstance(v, (dict, list))}, flush=True)
    active = []
    for spec in filter(None, args.active.split(",")):
        sr_s, lead_s = spec.split(":")
        sr = "inf" if sr_s == "inf" else float(sr_s)
        active.append(
            active_state(
                sr, int(lead_s), args.active_window, args.phi, skipping, not args.no_before
            )
        )
        print(active[-1], flush=True)
    payload = {
        "description": __doc__.splitlines()[0],
        "settings": {
            "seed": f"authors' phi = {args.phi:.2f}, N = 500",
            "gamma0": GAMMA0,
            "samples_per_period": PER_PERIOD,
            "integrator": trapezoidal_integrator(skipping),
            "lubrication_taper": TAPER,
            "goal_cpu_s_per_period": 0.06,
            "paper_settings": {"integrator": paper_integrator(), "samples_per_period": 200},
        },
        "cases": cases,
        "active_states": active,
        "wall_s": time.time() - wall0,
        "numba_threads": os.environ.get("NUMBA_NUM_THREADS", "default"),
    }
    write_result(args.name, payload)
    if cases:
        figure(cases, args.name)


def figure(cases: list[dict], name: str = "long_runs") -> None:
    """Cost per period against the error of eta' per simulated period, one point per case (and
    per tolerance of the sweep), brute force's cost beside each."""
    import matplotlib.pyplot as plt

    from sheared.figures.style import use_style

    with use_style():
        _draw(plt, cases, name)


def _draw(plt, cases: list[dict], name: str) -> None:
    fig, ax = plt.subplots(1, 2, figsize=(7.0, 3.0))
    for i, case in enumerate(cases):
        colour = f"C{i}"
        label = f"Sr = {case['Sr']}"
        err = max(case["eta_prime_rel_err"], 1e-12)
        ax[0].loglog([err], [case["cpu_s_per_period_fast"]], "o", color=colour, label=label)
        ax[0].axhline(case["cpu_s_per_period_brute"], color=colour, ls="--", lw=0.8)
        for s in case.get("tolerance_sweep", []):
            ax[0].loglog(
                [max(s["eta_prime_rel_err"], 1e-12)], [s["cpu_s"] / case["periods"]], "x",
                color=colour,
            )  # fmt: skip
        pos = max(case["final_position_err_a1"], 1e-14)
        ax[1].loglog([pos], [case["cpu_s_per_period_fast"]], "o", color=colour, label=label)
        ax[1].axhline(case["cpu_s_per_period_brute"], color=colour, ls="--", lw=0.8)
        if "long" in case:
            ax[1].loglog(
                [pos], [case["long"]["cpu_s_per_period_fast"]], "s", color=colour, mfc="none"
            )
    for a in ax:
        a.axhline(0.06, color="k", ls=":", lw=0.8)
        a.set_ylabel("CPU per period (s)")
    ax[0].set_xlabel("max relative error of eta' per simulated period")
    ax[1].set_xlabel("final position error against brute force (a_1)")
    ax[0].set_title("o: span, x: tolerance sweep; dashed: brute force", fontsize=7)
    ax[1].set_title("o: span; square: long run's cost at the span's error", fontsize=7)
    ax[0].legend(fontsize=6)
    fig.tight_layout()
    save_plot(fig, name)


if __name__ == "__main__":
    main()
