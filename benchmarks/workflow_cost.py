"""Measured cost of a workflow config's simulations (issue #13: the cost of authors.yaml).

A whole ``workflow/configs/authors.yaml`` run is tens of core-hours, more than one session of
the 2-core development machine. So this measures, in one process and on one thread, what the
total is made of, with the workflow's own run configs (:func:`sheared.sweeps.run_config`) and
packings (``rule packing``):

* every oscillatory sweep run over its first ``--periods`` periods: the CPU per period of the
  contact-free start;
* per volume fraction, the same run config from a contact-rich start (``--pre-shear`` strain
  units of steady shear at the same A first, as ``initial.pre_shear_strain`` does; the
  pre-shear's own cost is timed apart and left out): the CPU per period once contacts exist;
* every steady run over its first ``--strain`` strain units: the CPU per strain unit;
* unless ``--no-onsets``, every onset run of the config's ``run_length`` section *in full*, through
  the workflow's own command (``sheared onset-run``): their CPU is measured, not estimated.

The sweeps' totals are then bracketed: a lower bound with every period at the contact-free
cost, an upper bound with the periods after the first contact (``--first-contact``, default the
inertial first contact measured from the authors' N = 500 seed, inertia_onset_long.json) at
the contact-rich cost, and the steady runs scaled by strain. The benchmark states which parts
are measured and which are scaled.

Usage: NUMBA_NUM_THREADS=1 python benchmarks/workflow_cost.py
  [--configfile workflow/configs/authors.yaml] [--periods 3] [--pre-shear 3]
  [--strain 1] [--no-onsets] [--name workflow_cost]
Writes results/benchmarks/<name>.json.
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import resource
import shlex
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _common import machine, warm_up, write_result

ROOT = Path(__file__).resolve().parents[1]
#: the inertial first contact from the authors' N = 500 seed at St = 0.005 (periods)
FIRST_CONTACT_FILE = ROOT / "data" / "simulations" / "inertia_onset_long.json"


def measured_first_contact() -> float:
    """Median first-contact period of the inertial runs of :data:`FIRST_CONTACT_FILE`."""
    runs = json.loads(FIRST_CONTACT_FILE.read_text())["runs"]
    values = sorted(r["first_contact_period"] for r in runs if r["first_contact_period"])
    if not values:
        raise SystemExit(f"{FIRST_CONTACT_FILE}: no run with a first contact")
    return float(values[len(values) // 2])


def make_packing(config: dict, rid: str, folder: Path) -> Path:
    """The run's initial packing, as ``rule packing`` writes it."""
    from sheared.packing import random_packing, write_seed_file
    from sheared.sweeps import packing_id, packing_parameters

    pid = packing_id(config, rid)
    path = folder / f"{pid}.dat"
    if not path.exists():
        write_seed_file(random_packing(**packing_parameters(config, pid)), path)
    return path


def timed_simulation(run: dict, folder: Path, name: str) -> tuple[float, dict]:
    """(CPU seconds, health numbers) of one run written to ``folder``/``name``.nc."""
    import xarray as xr

    from sheared.simulation import simulate

    out = folder / f"{name}.nc"
    cpu = time.process_time()
    simulate(run, out)
    cpu = time.process_time() - cpu
    with xr.open_dataset(out) as ds:
        health = {"contacts_per_sample": float(ds.n_contacts.mean())}
        health["steps"] = int(ds.attrs["n_steps"]) if "n_steps" in ds.attrs else None
    return cpu, health


def sweep_costs(config: dict, args: argparse.Namespace, folder: Path) -> dict:
    """Per-run measured costs of the oscillatory and steady sweeps (module docstring)."""
    from sheared.preshear import pre_sheared_packing
    from sheared.simulation import load_run_config, simulate
    from sheared.sweeps import parse_run_id, run_config, run_ids

    oscillatory, steady, contact = [], [], {}
    for rid in run_ids(config):
        values = parse_run_id(rid)
        packing = make_packing(config, rid, folder)
        run = run_config(config, rid, str(packing))
        run["progress"] = False
        if values["protocol"] == "oscillatory":
            run["length"] = {"periods": args.periods}
            cpu, health = timed_simulation(run, folder, rid)
            oscillatory.append(
                {
                    "run": rid,
                    "phi": values["phi"],
                    "Sr": values["Sr"],
                    "periods_timed": args.periods,
                    "cpu_s_per_period": cpu / args.periods,
                    **health,
                }
            )
        else:
            run["length"] = {"strain": args.strain}
            cpu, health = timed_simulation(run, folder, rid)
            steady.append(
                {
                    "run": rid,
                    "phi": values["phi"],
                    "Sr": values["Sr"],
                    "strain_timed": args.strain,
                    "cpu_s_per_strain": cpu / args.strain,
                    **health,
                }
            )
        print(f"{rid}: {cpu:.1f} CPU s", flush=True)
    if args.pre_shear > 0:
        for phi in sorted({row["phi"] for row in oscillatory}):
            # the lowest-Sr run of this phi: the most contacts after the pre-shear
            row = min((r for r in oscillatory if r["phi"] == phi), key=lambda r: float(r["Sr"]))
            rid = row["run"]
            run = run_config(config, rid, str(make_packing(config, rid, folder)))
            run["progress"] = False
            run["length"] = {"periods": args.contact_periods}
            run.setdefault("initial", {})["pre_shear_strain"] = args.pre_shear
            out = folder / f"{rid}_contact.nc"
            full = load_run_config(copy.deepcopy(run))
            cpu = time.process_time()
            pre_sheared_packing(full, out, simulate, load_run_config)  # kept, then reused
            cpu_pre = time.process_time() - cpu
            cpu, health = timed_simulation(run, folder, f"{rid}_contact")
            contact[str(phi)] = {
                "run": rid,
                "pre_shear_strain": args.pre_shear,
                "cpu_s_pre_shear": cpu_pre,
                "periods_timed": args.contact_periods,
                "cpu_s_per_period": cpu / args.contact_periods,
                **health,
            }
            print(
                f"{rid} from a {args.pre_shear}-strain pre-shear: "
                f"{cpu / args.contact_periods:.2f} CPU s per period, "
                f"{health['contacts_per_sample']:.1f} contacts per sample",
                flush=True,
            )
    return {"oscillatory": oscillatory, "steady": steady, "contact_state": contact}


def onset_costs(config: dict, save) -> list[dict]:
    """Every onset run of ``run_length``, in full, by the workflow rule's command; ``save``
    (called with the list after each run) keeps what is measured if the benchmark is stopped.
    The reference amplitude's runs come first, then the others' controls, then their attracting
    runs."""
    from sheared.onset_runs import ladder_runs

    section = config["run_length"]
    seed_file = str(ROOT / section["seed_file"]) if section.get("seed_file") else ""
    reference = section["gamma0"][0]
    # (the other amplitudes' controls before their attracting runs, whose contacts make them
    # the slowest: measured ones are kept if the benchmark has to be stopped)
    runs = sorted(
        ladder_runs(section).items(),
        key=lambda kv: (
            kv[1]["gamma0"] != reference,
            kv[1]["gamma0"] != reference and kv[1]["Sr"] != "inf",
        ),
    )
    out = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, spec in runs:
            record = Path(tmp) / f"{name}.json"
            options = {"--phi": spec["phi"], "-N": spec["N"], "--seed": spec["seed"]}
            options |= {"--gamma0": spec["gamma0"], "--Sr": spec["Sr"]}
            options |= {"--max-periods": spec["max_periods"], "--extra": section["extra_periods"]}
            command = [sys.executable, "-m", "sheared", "onset-run", "-o", str(record)]
            command += [str(x) for pair in options.items() for x in pair]
            if seed_file:
                command += ["--seed-file", seed_file]
            if spec["period_skipping"]:
                command.append("--period-skipping")
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            wall = time.perf_counter()
            subprocess.run(command, check=True)
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
            result = json.loads(record.read_text())
            runs = result.get("runs", [result])
            rec = runs[0]
            out.append(
                {
                    "run": name,
                    "command": shlex.join(command),
                    "cpu_s": cpu,
                    "cpu_s_run": rec.get("cpu_s"),
                    "wall_s": time.perf_counter() - wall,
                    "max_periods": spec["max_periods"],
                    "onset_period": rec.get("onset_period"),
                    "periods_simulated": rec.get("periods_simulated"),
                    "periods_extrapolated": rec.get("periods_extrapolated"),
                }
            )
            print(f"onset run {name}: {cpu:.0f} CPU s, onset {rec.get('onset_period')}")
            save(out)
    return out


def totals(config: dict, parts: dict, first_contact: float) -> dict:
    """Core-hour brackets of the sweeps (module docstring) and the measured onset runs."""
    periods = (
        config["sweeps"]["oscillatory"]["periods"] if config["sweeps"].get("oscillatory") else 0
    )
    contact = parts["contact_state"]
    low = high = 0.0
    for row in parts["oscillatory"]:
        free = row["cpu_s_per_period"]
        low += periods * free
        rich = contact.get(str(row["phi"]), {}).get("cpu_s_per_period", math.nan)
        before = min(first_contact, periods)
        high += before * free + (periods - before) * max(rich, free)
    strain = config["sweeps"]["steady"]["strain"] if config["sweeps"].get("steady") else 0.0
    steady = sum(row["cpu_s_per_strain"] * strain for row in parts["steady"])
    onsets = sum(row["cpu_s"] for row in parts.get("onsets", []))
    longest = max((periods * row["cpu_s_per_period"] for row in parts["oscillatory"]), default=0)
    return {
        "oscillatory_core_hours_low": low / 3600,
        "oscillatory_core_hours_high": high / 3600,
        "steady_core_hours_scaled": steady / 3600,
        "onset_core_hours_measured": onsets / 3600 if parts.get("onsets") else None,
        "total_core_hours_low": (low + steady + onsets) / 3600,
        "total_core_hours_high": (high + steady + onsets) / 3600,
        "longest_oscillatory_run_hours_low": longest / 3600,
        "first_contact_period_assumed": first_contact,
        "periods_per_oscillatory_run": periods,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--configfile", default="workflow/configs/authors.yaml")
    parser.add_argument("--periods", type=int, default=3, help="periods timed per sweep run")
    parser.add_argument("--contact-periods", type=int, default=2)
    parser.add_argument("--pre-shear", type=int, default=3, help="0: no contact-state timing")
    parser.add_argument("--strain", type=float, default=1.0, help="strain timed per steady run")
    parser.add_argument(
        "--first-contact",
        type=float,
        default=None,
        help="period of the sweeps' first contact (default: measured, inertia_onset_long.json)",
    )
    parser.add_argument(
        "--no-onsets", action="store_true", help="leave out the onset ladder (run in full)"
    )
    parser.add_argument("--name", default="workflow_cost")
    args = parser.parse_args()
    from sheared.cost import estimate_cost, resolved_config
    from sheared.onset_runs import ladder_runs

    config = resolved_config(args.configfile, ROOT)
    first_contact = args.first_contact or measured_first_contact()
    warm_up()
    started = machine()
    estimate = {c.rule: c.core_hours for c in estimate_cost(config)}
    onset_total = len(ladder_runs(config["run_length"])) if not args.no_onsets else 0

    def save(parts: dict, complete: bool) -> None:
        # written after every part, so that a stopped benchmark keeps what it measured
        done = len(parts.get("onsets", []))
        write_result(
            args.name,
            {
                "description": __doc__.splitlines()[0],
                "configfile": args.configfile,
                "config": config,
                "settings": {k: v for k, v in vars(args).items() if k != "configfile"},
                "machine_at_start": started,
                "complete": complete,
                "onset_runs_measured": f"{done} of {onset_total}",
                **parts,
                "totals": totals(config, parts, first_contact),
                "sheared_cost_estimate_core_hours": estimate,
                "command": shlex.join([sys.executable, *sys.argv]),
            },
        )

    with tempfile.TemporaryDirectory() as tmp:
        parts = sweep_costs(config, args, Path(tmp))
    save(parts, complete=args.no_onsets)
    if not args.no_onsets:
        parts["onsets"] = onset_costs(config, lambda runs: save({**parts, "onsets": runs}, False))
        save(parts, complete=True)
    print(json.dumps(totals(config, parts, first_contact), indent=1))


if __name__ == "__main__":
    main()
