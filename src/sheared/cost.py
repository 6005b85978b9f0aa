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


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m sheared.cost",
        description="Per-rule cost (core-hours, longest job, memory) of a workflow run.",
    )
    parser.add_argument(
        "benchmark_dir",
        nargs="?",
        default="results/benchmarks/rules",
        help="the rules' benchmark folder (default: results/benchmarks/rules)",
    )
    args = parser.parse_args(argv)
    try:
        print(markdown(cost_table(args.benchmark_dir)))
    except ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
