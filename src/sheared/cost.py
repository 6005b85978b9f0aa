"""The cost of a workflow run, per rule, from Snakemake's benchmark files.

Every rule writes ``results/benchmarks/rules/<rule>[/<wildcards>].tsv`` (Snakemake's
``benchmark:``: wall seconds ``s``, ``max_rss`` in MB, ``cpu_time`` in seconds, one row per
repeat). :func:`cost_table` sums them per rule; ``python -m sheared.cost DIR`` prints the table
in Markdown, the form docs/cluster.md quotes. Core-hours are wall time x one core, what a
cluster allocation of the workflow's rules charges: every rule declares ``threads: 1`` (the
benchmark files do not record threads; a rule given more would need its wall time scaled).
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from sheared.config import ConfigError


@dataclass(frozen=True)
class RuleCost:
    """Measured cost of all jobs of one rule (times in seconds, memory in MB)."""

    rule: str
    jobs: int
    wall_s: float
    max_wall_s: float
    cpu_s: float
    max_rss_mb: float

    @property
    def core_hours(self) -> float:
        return self.wall_s / 3600.0


def _read_benchmark(path: Path) -> tuple[float, float, float]:
    """(wall s, cpu s, max RSS MB) of one benchmark file, summed/maxed over its repeats."""
    with open(path, newline="") as handle:
        rows = list(csv.DictReader(handle, delimiter="\t"))
    if not rows or "s" not in rows[0]:
        raise ConfigError(f"{path}: not a Snakemake benchmark file (expected a header with 's')")

    def number(row: dict[str, str], key: str) -> float:
        value = row.get(key, "NA")
        try:
            return float(value)
        except ValueError:
            return 0.0  # Snakemake writes NA where psutil could not measure

    return (
        sum(number(r, "s") for r in rows),
        sum(number(r, "cpu_time") for r in rows),
        max(number(r, "max_rss") for r in rows),
    )


def cost_table(benchmark_dir: str | os.PathLike[str]) -> list[RuleCost]:
    """Per-rule cost of the benchmark files under ``benchmark_dir`` (the rules' folder:
    ``<rule>.tsv`` or ``<rule>/<wildcards...>.tsv``), sorted by core-hours, largest first."""
    root = Path(benchmark_dir)
    files = sorted(root.rglob("*.tsv"))
    if not files:
        raise ConfigError(f"{root}: no benchmark files (*.tsv); run the workflow first")
    per_rule: dict[str, list[tuple[float, float, float]]] = {}
    for path in files:
        rule = path.relative_to(root).parts[0].removesuffix(".tsv")
        per_rule.setdefault(rule, []).append(_read_benchmark(path))
    table = [
        RuleCost(
            rule=rule,
            jobs=len(rows),
            wall_s=sum(r[0] for r in rows),
            max_wall_s=max(r[0] for r in rows),
            cpu_s=sum(r[1] for r in rows),
            max_rss_mb=max(r[2] for r in rows),
        )
        for rule, rows in per_rule.items()
    ]
    return sorted(table, key=lambda c: (-c.wall_s, c.rule))


def markdown(table: Sequence[RuleCost]) -> str:
    """The table as Markdown, with a total row."""
    lines = [
        "| rule | jobs | core-hours | longest job (s) | CPU time (s) | max RSS (MB) |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for c in table:
        lines.append(
            f"| {c.rule} | {c.jobs} | {c.core_hours:.4f} | {c.max_wall_s:.1f} | "
            f"{c.cpu_s:.1f} | {c.max_rss_mb:.0f} |"
        )
    total_wall = sum(c.wall_s for c in table)
    lines.append(
        f"| **total** | {sum(c.jobs for c in table)} | {total_wall / 3600.0:.4f} | "
        f"{max(c.max_wall_s for c in table):.1f} | {sum(c.cpu_s for c in table):.1f} | "
        f"{max(c.max_rss_mb for c in table):.0f} |"
    )
    return "\n".join(lines)


#: Measured costs the estimate scales from (one core, NUMBA_NUM_THREADS=1): an oscillatory
#: period of the implicit scheme at N = 500 and 50 samples per period, 0.54 CPU s with the
#: creep-free trapezoidal settings (docs/integrators.md; results/benchmarks/run_length.json
#: measures it again on each run, 1.0-1.2 s on a contended 2-core machine); a unit of steady
#: strain at N = 500, 2.85 s (work_precision.nc: 0.57 s per 0.2 strain); the cost against N,
#: exponent 1.12 (scaling.nc, N = 100-4000).
SECONDS_PER_PERIOD_N500 = 0.54
#: the steps per period of the trapezoidal cost above (one per sample)
MEASURED_STEPS_PER_PERIOD = 50
#: the same for Heun (the default stepper): 0.23 s per period (work_precision.nc)
SECONDS_PER_PERIOD_N500_HEUN = 0.23
#: implicit_inertial (heun) at 100 steps per period, N = 500: 0.78 CPU s per period, measured
#: on a 2-core machine at load 5-6 (results/benchmarks/inertia.json, 2026-12-21; idle about
#: half, as for the trapezoidal runs): the estimate is an upper bound
SECONDS_PER_PERIOD_N500_INERTIAL_100 = 0.78
SECONDS_PER_STRAIN_N500 = 2.85
N_EXPONENT = 1.12


@dataclass(frozen=True)
class CostEstimate:
    """Estimated cost of the jobs of one rule (an upper bound for onset runs, which stop at
    their first contact but are counted to their cap)."""

    rule: str
    jobs: int
    cpu_s: float
    longest_s: float

    @property
    def core_hours(self) -> float:
        return self.cpu_s / 3600.0


def estimate_cost(
    config: dict,
    *,
    seconds_per_period: float | None = None,
    seconds_per_strain: float = SECONDS_PER_STRAIN_N500,
    exponent: float = N_EXPONENT,
) -> list[CostEstimate]:
    """Estimated CPU cost of the simulations of a resolved workflow ``config`` (simulate and
    onset_run jobs; the analysis rules are minutes and are left out): periods x the cost per
    period at N = 500 and 50 samples, scaled by (N/500)^exponent and samples/50; steady runs
    by strain. Onset runs are counted to their cap (an upper bound). ``seconds_per_period``
    defaults to the measured cost of the sweeps' stepper (trapezoidal 0.54 s, Heun 0.23 s);
    onset runs always use the trapezoidal settings. Below N ~ 200 a fixed per-step overhead
    makes the scaling underestimate (N = 100: 0.22-0.29 s measured, 0.09 s estimated)."""
    from sheared.onset_runs import ladder_runs, ladder_samples
    from sheared.sweeps import parse_run_id, run_ids, sweep_integrator

    defaults = config["run_defaults"]
    osc_integrator = sweep_integrator(config, "oscillatory")
    stepper = osc_integrator.get("stepper", "heun")
    sweep_period = seconds_per_period or (
        SECONDS_PER_PERIOD_N500 if stepper == "trapezoidal" else SECONDS_PER_PERIOD_N500_HEUN
    )
    onset_period = seconds_per_period or SECONDS_PER_PERIOD_N500
    n_scale = (defaults["N"] / 500.0) ** exponent
    inertial = osc_integrator.get("scheme") == "implicit_inertial"
    sims = []
    for rid in run_ids(config):
        values = parse_run_id(rid)
        if values["protocol"] == "oscillatory":
            periods = config["sweeps"]["oscillatory"]["periods"]
            steps = defaults["samples_per_period"] / 50.0
            per_period = sweep_period
            if inertial and seconds_per_period is None:
                # its steps are dt_max's (tolerance 1), whatever the sampling
                per_step = SECONDS_PER_PERIOD_N500_INERTIAL_100 / 100.0
                dt_max = float(osc_integrator.get("dt_max", 0.0035))
                per_period = per_step * max(2 * math.pi * values["gamma0"] / dt_max, 1.0)
                steps = 1.0
            sims.append(periods * per_period * n_scale * steps)
        else:
            strain = config["sweeps"]["steady"]["strain"]
            sims.append(
                strain * seconds_per_strain * n_scale * defaults["samples_per_strain"] / 125.0
            )
    out = [CostEstimate("simulate", len(sims), sum(sims), max(sims, default=0.0))]
    if "run_length" in config:
        section = config["run_length"]
        onset_scale = (section["N"] / 500.0) ** exponent
        # the cost of an onset run's period scales with its steps (ladder_samples), the
        # measured cost being at MEASURED_STEPS_PER_PERIOD
        onsets = [
            spec["max_periods"]
            * onset_period
            * onset_scale
            * ladder_samples(spec["gamma0"], spec["steps_per_period"])
            / MEASURED_STEPS_PER_PERIOD
            for spec in ladder_runs(section).values()
        ]
        out.append(CostEstimate("onset_run", len(onsets), sum(onsets), max(onsets, default=0.0)))
    return out


def estimate_markdown(table: Sequence[CostEstimate]) -> str:
    """The estimate as Markdown, with a total row (core-hours = CPU hours, one core a job)."""
    lines = [
        "| rule | jobs | estimated core-hours | longest job (h) |",
        "|---|---:|---:|---:|",
    ]
    for c in table:
        lines.append(f"| {c.rule} | {c.jobs} | {c.core_hours:.1f} | {c.longest_s / 3600:.2f} |")
    lines.append(
        f"| **total** | {sum(c.jobs for c in table)} | "
        f"{sum(c.core_hours for c in table):.1f} | "
        f"{max(c.longest_s for c in table) / 3600:.2f} |"
    )
    return "\n".join(lines)


def resolved_config(configfile: str | os.PathLike[str] | None, root: Path) -> dict:
    """The workflow config Snakemake would use: ``root``/config.yaml overlaid with
    ``configfile`` (as ``--configfile`` does), validated against the config schema."""
    from sheared.config import load_schema, load_yaml, merge_configs, validate

    base = load_yaml(root / "config.yaml")
    merged = merge_configs(base, load_yaml(configfile) if configfile else None)
    schema = load_schema(root / "workflow" / "schemas" / "config.schema.yaml")
    return validate(merged, schema, source=str(configfile or root / "config.yaml"))


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m sheared.cost",
        description="Per-rule cost (core-hours, longest job, memory) of a workflow run; with "
        "--estimate, the estimated simulation cost of a workflow config before running it.",
    )
    parser.add_argument(
        "benchmark_dir",
        nargs="?",
        default="results/benchmarks/rules",
        help="the rules' benchmark folder (default: results/benchmarks/rules)",
    )
    parser.add_argument(
        "--estimate",
        metavar="CONFIGFILE",
        help="estimate instead the cost of config.yaml overlaid with CONFIGFILE",
    )
    parser.add_argument("--root", type=Path, default=Path("."), help="workflow folder")
    parser.add_argument(
        "--seconds-per-period",
        type=float,
        default=None,
        help="CPU s per oscillation period at N = 500, 50 samples (default: the measured "
        f"{SECONDS_PER_PERIOD_N500} trapezoidal, {SECONDS_PER_PERIOD_N500_HEUN} Heun)",
    )
    args = parser.parse_args(argv)
    try:
        if args.estimate:
            config = resolved_config(args.estimate, args.root)
            table = estimate_cost(config, seconds_per_period=args.seconds_per_period)
            print(estimate_markdown(table))
            return 0
        print(markdown(cost_table(args.benchmark_dir)))
    except ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
