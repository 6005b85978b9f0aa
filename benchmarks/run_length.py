"""What sets Sr_c: the period of the first attraction-driven contact against Sr, N and gamma0.

Issue 13, experiments 1 and 2, in the overdamped model. In that model at gamma0 below the
collision threshold a run without attraction is reversible; attraction closes the gaps of near
pairs by a slow drift of ~1/Sr per period, so the first contact should come after a number of
periods proportional to Sr, and a critical Sr read from runs of M periods is a statement about
M. This measures that law:

* ``ladder``: Sr in --sr (default 0.3, 0.5, 1, 2) at gamma0 = 0.05 from the authors' N = 500
  seed at --phi (0.40; add 0.50 with --phi 0.4 0.5), plus a Sr = inf control;
* ``small``: the same Sr on a fresh seeded random packing of --small-n (100) particles, to show
  that N does not change the conclusion, plus its control;
* ``amplitude``: gamma0 = 0.1 (--amplitude-gamma0) against 0.05 at two Sr (--amplitude-sr,
  default 0.3 and 0.5) on the small packing, with a control at 0.1. Prediction (the pair
  picture, tested here, not assumed): onset period ~ Sr / gamma0, i.e. equal accumulated strain
  gamma_tot = 4 gamma0 M. The runs at the larger amplitude get the same cap in periods as the
  gamma0 = 0.05 ones, so that both outcomes (equal periods, equal gamma_tot) can be seen, and
  the same strain per step (50 gamma0 / 0.05 samples per period);
* ``probe``: 10-period runs at gamma0 = 0.2 (--probe-gamma0), Sr = inf and 0.5: there the small
  packing has contacts in every period with or without attraction (f_a ~ 0.6), so no
  attraction onset is defined and gamma0 = 0.2 cannot enter the amplitude test.

Numerics: the creep-free trapezoidal settings (sheared.onset_runs.creep_free_integrator: one
symmetric step per sample, 50 samples per period, CG 1e-9, lubrication_taper 0.02). Each run
stops --extra periods after its first contact (sheared.onset_runs.run_until_contact) or at its
cap, --cap-factor x 240 x Sr x (0.05 / gamma0 for the gamma0 = 0.05 runs only) periods (the
working law onset ~ 240 Sr of the last session); a run with no contact by its cap is recorded
as censored (onset > cap). Controls run as long as the longest run of their group.

Results are written after every run, and a run already in the file with the same settings is
not run again (delete the file to start afresh).

Usage: NUMBA_NUM_THREADS=1 python benchmarks/run_length.py [--groups ladder small amplitude]
  [--quick] [--period-skipping] [--name run_length]
Writes results/benchmarks/<name>.json.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

from _common import RESULTS, SEED_FILES, machine, warm_up

from sheared.netcdf import atomic_path
from sheared.onset_runs import (
    CREEP_FREE_SAMPLES,
    CREEP_FREE_TAPER,
    onset_config,
    run_until_contact,
)
from sheared.provenance import canonical_json, config_sha256

NAME = "run_length"
#: the last session's working law, onset ~ 240 Sr periods at gamma0 = 0.05 (caps only)
WORKING_PERIODS_PER_SR = 240.0


def cap(sr: float, factor: float, floor: int) -> int:
    """Run-length cap (periods) of a run at ``sr`` (gamma0 = 0.05 working law)."""
    return max(floor, math.ceil(factor * WORKING_PERIODS_PER_SR * sr))


def plan(args: argparse.Namespace) -> list[tuple[str, dict]]:
    """(group, run config) of every run requested, in the order they run."""
    runs: list[tuple[str, dict]] = []
    srs = sorted(args.sr)
    if "ladder" in args.groups:
        for phi in args.phi:
            seed = str(SEED_FILES[phi])
            caps = [cap(sr, args.cap_factor, args.min_periods) for sr in srs]
            for sr, m in zip(srs, caps, strict=True):
                runs.append(
                    (
                        "ladder",
                        onset_config(
                            phi=phi,
                            n_particles=500,
                            gamma0=0.05,
                            sr=sr,
                            max_periods=m,
                            seed_file=seed,
                        ),
                    )
                )
            runs.append(
                (
                    "ladder",
                    onset_config(
                        phi=phi,
                        n_particles=500,
                        gamma0=0.05,
                        sr=math.inf,
                        max_periods=args.control_periods,
                        seed_file=seed,
                    ),
                )
            )
    small = {"phi": 0.4, "n_particles": args.small_n, "seed": args.small_seed}
    small_caps = {sr: cap(sr, args.small_cap_factor, args.min_periods) for sr in srs}
    if "small" in args.groups:
        for sr in srs:
            runs.append(
                ("small", onset_config(**small, gamma0=0.05, sr=sr, max_periods=small_caps[sr]))
            )
        runs.append(
            (
                "small",
                onset_config(**small, gamma0=0.05, sr=math.inf, max_periods=args.control_periods),
            )
        )
    if "amplitude" in args.groups:
        for g in args.amplitude_gamma0:
            # the control first: the test needs a contact-free state at this amplitude
            runs.append(
                (
                    "amplitude",
                    onset_config(**small, gamma0=g, sr=math.inf, max_periods=args.control_periods),
                )
            )
            for sr in sorted(args.amplitude_sr):
                m = small_caps.get(sr, cap(sr, args.small_cap_factor, args.min_periods))
                if sr not in small_caps or "small" not in args.groups:
                    # its gamma0 = 0.05 partner, if the small group did not run it
                    runs.append(
                        ("amplitude", onset_config(**small, gamma0=0.05, sr=sr, max_periods=m))
                    )
                runs.append(("amplitude", onset_config(**small, gamma0=g, sr=sr, max_periods=m)))
    if "probe" in args.groups:
        # short runs at amplitudes whose state is not contact-free (so no onset is defined):
        # the active fraction with and without attraction says so
        for g in args.probe_gamma0:
            for sr in (math.inf, 0.5):
                runs.append(
                    (
                        "probe",
                        onset_config(**small, gamma0=g, sr=sr, max_periods=args.probe_periods),
                    )
                )
    if args.period_skipping:
        for _, config in runs:
            config["integrator"]["period_skipping"] = {"enabled": True}
    return runs


def load_previous(path) -> dict[str, dict]:
    """Runs of an earlier invocation, by config sha256 (to skip them)."""
    if not path.exists():
        return {}
    try:
        old = json.loads(path.read_text())
    except json.JSONDecodeError:
        return {}
    return {r["config_sha256"]: r for r in old.get("runs", [])}


def save(path, runs: list[dict], settings: dict, started: str) -> None:
    payload = {
        "machine": machine(),
        "description": "first attraction-driven contact period against Sr, N and gamma0 "
        "(overdamped, creep-free trapezoidal numerics); issue 13 experiments 1-2",
        "started": started,
        "settings": settings,
        "runs": runs,
        "cpu_s_total": sum(r["cpu_s"] for r in runs),
    }
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(payload, indent=2) + "\n")


def export(sources: list, target: str, groups: list[str]) -> None:
    """Copy the runs of ``groups`` from the result files ``sources`` (with each one's machine,
    settings and name) to ``target``, atomically: the committed copy Fig. 6 reads
    (data/simulations/README.md). A run (config sha256) found in several sources is taken
    from the last."""
    runs: dict[str, dict] = {}
    provenance = []
    for source in sources:
        data = json.loads(Path(source).read_text())
        picked = [r for r in data["runs"] if r["group"] in groups]
        if not picked:
            raise SystemExit(f"{source}: no runs of groups {groups}")
        runs |= {r["config_sha256"]: r for r in picked}
        if "sources" in data:  # an earlier merged copy: keep its provenance
            provenance.extend(data["sources"])
            continue
        provenance.append(
            {
                # an earlier committed copy says where it came from itself
                "copied_from": data.get("copied_from")
                or f"results/benchmarks/{Path(source).name} (benchmarks/{NAME}.py), "
                f"groups {groups}",
                "machine": data["machine"],
                "started": data["started"],
                "settings": data["settings"],
                "runs": len(picked),
            }
        )
    first = json.loads(Path(sources[0]).read_text())
    payload = {
        "description": first["description"],
        "copied_from": "; ".join(p["copied_from"] for p in provenance),
        "machine": provenance[0]["machine"],
        "started": provenance[0]["started"],
        "settings": provenance[0]["settings"],
        "sources": provenance,
        "runs": list(runs.values()),
        "cpu_s_total": sum(r["cpu_s"] for r in runs.values()),
    }
    with atomic_path(Path(target)) as tmp:
        tmp.write_text(json.dumps(payload, indent=2) + "\n")
    print(f"wrote {target} ({len(runs)} runs)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--groups",
        nargs="+",
        choices=["ladder", "small", "amplitude", "probe"],
        default=["ladder", "small", "amplitude", "probe"],
    )
    parser.add_argument("--sr", type=float, nargs="+", default=[0.3, 0.5, 1.0, 2.0])
    parser.add_argument("--phi", type=float, nargs="+", choices=[0.4, 0.5], default=[0.4])
    parser.add_argument("--amplitude-sr", type=float, nargs="+", default=[0.3, 0.5])
    parser.add_argument(
        "--amplitude-gamma0",
        type=float,
        nargs="+",
        default=[0.1],
        help="amplitudes tested against 0.05 (0.2 is not contact-free: see --probe-gamma0)",
    )
    parser.add_argument("--probe-gamma0", type=float, nargs="+", default=[0.2])
    parser.add_argument("--probe-periods", type=int, default=10)
    parser.add_argument("--cap-factor", type=float, default=1.5)
    parser.add_argument("--small-cap-factor", type=float, default=2.5)
    parser.add_argument("--min-periods", type=int, default=40)
    parser.add_argument("--control-periods", type=int, default=100)
    parser.add_argument("--small-n", type=int, default=100)
    parser.add_argument("--small-seed", type=int, default=1)
    parser.add_argument("--extra", type=int, default=3, help="periods run after the onset")
    parser.add_argument("--quick", action="store_true", help="small group, Sr = 0.3 only")
    parser.add_argument(
        "--period-skipping",
        action="store_true",
        help="envelope following of contact-free periods (integrator.period_skipping)",
    )
    parser.add_argument("--name", default=NAME, help="result file name")
    parser.add_argument(
        "--export",
        metavar="JSON",
        help="run nothing: copy the runs of --groups from the result file(s) to JSON (the "
        "committed copy data/simulations/run_length_N500.json is --groups ladder)",
    )
    parser.add_argument(
        "--export-from",
        nargs="+",
        default=None,
        metavar="NAME",
        help="with --export: the result files to merge (names in results/benchmarks, or paths "
        "ending in .json, such as an earlier committed copy); default --name",
    )
    args = parser.parse_args()
    if args.export:
        names = args.export_from or [args.name]
        sources = [Path(n) if n.endswith(".json") else RESULTS / f"{n}.json" for n in names]
        export(sources, args.export, args.groups)
        return
    if args.quick:
        args.groups, args.sr, args.control_periods = ["small"], [0.3], 20
    path = RESULTS / f"{args.name}.json"
    previous = load_previous(path)
    settings = {
        **{k: v for k, v in vars(args).items() if k != "quick"},
        "samples_per_period": CREEP_FREE_SAMPLES,
        "lubrication_taper": CREEP_FREE_TAPER,
        "working_periods_per_sr": WORKING_PERIODS_PER_SR,
    }
    started = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
    warm_up()
    done: list[dict] = []
    for group, config in plan(args):
        sha = config_sha256(config)
        old = previous.get(sha)
        if old is not None and old.get("extra_periods") == args.extra:
            record = old
        else:
            run = run_until_contact(config, extra_periods=args.extra)
            record = {
                "group": group,
                **run.as_dict(),
                "extra_periods": args.extra,
                "config_sha256": sha,
                "config_json": canonical_json(config),
            }
        done.append(record)
        onset = record["onset_period"]
        shown = onset if onset is not None else f"> {record['max_periods']}"
        print(
            f"[{group}] phi {record['phi']} N {record['N']} gamma0 {record['gamma0']} "
            f"Sr {record['Sr']}: onset {shown}"
            f" ({record['periods_simulated']} periods, f_a {record['f_a_last']:.3f}, "
            f"MSD_total {record['msd_total']:.2e}, {record['cpu_s']:.0f} CPU s)",
            flush=True,
        )
        save(path, done, settings, started)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
