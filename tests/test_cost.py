"""Per-rule cost table from Snakemake benchmark files."""

from __future__ import annotations

import pytest

from sheared.config import ConfigError
from sheared.cost import cost_table, main, markdown

HEADER = "s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"


def _bench(path, rows):
    path.parent.mkdir(parents=True, exist_ok=True)
    body = "".join(f"{s}\t0:00:00\t{rss}\t0\t0\t0\t0\t0\t0\t{cpu}\n" for s, rss, cpu in rows)
    path.write_text(HEADER + body)


def test_cost_table_sums_jobs_per_rule(tmp_path):
    _bench(tmp_path / "simulate" / "osc" / "a.tsv", [(3600.0, 300.5, 3500.0)])
    _bench(tmp_path / "simulate" / "steady" / "b.tsv", [(1800.0, 400.0, 1700.0)])
    _bench(tmp_path / "numbers.tsv", [(36.0, "NA", 30.0)])
    table = cost_table(tmp_path)
    assert [c.rule for c in table] == ["simulate", "numbers"]
    sim = table[0]
    assert (sim.jobs, sim.wall_s, sim.max_wall_s, sim.cpu_s, sim.max_rss_mb) == (
        2,
        5400.0,
        3600.0,
        5200.0,
        400.0,
    )
    assert sim.core_hours == 1.5
    assert table[1].max_rss_mb == 0.0  # NA: not measured
    text = markdown(table)
    assert "| simulate | 2 | 1.5000 | 3600.0 | 5200.0 | 400 |" in text
    assert "| **total** | 3 | 1.5100 |" in text


def test_cost_table_names_a_folder_without_benchmarks(tmp_path, capsys):
    with pytest.raises(ConfigError, match="no benchmark files"):
        cost_table(tmp_path)
    assert main([str(tmp_path)]) == 1
    assert str(tmp_path) in capsys.readouterr().err


def test_cost_table_rejects_other_tsv(tmp_path):
    (tmp_path / "x.tsv").write_text("a\tb\n1\t2\n")
    with pytest.raises(ConfigError, match=r"x\.tsv: not a Snakemake benchmark file"):
        cost_table(tmp_path)


def test_estimate_scales_measured_costs(repo_root):
    from sheared.cost import (
        SECONDS_PER_PERIOD_N500,
        estimate_cost,
        estimate_markdown,
        resolved_config,
    )

    config = resolved_config(repo_root / "workflow" / "configs" / "authors.yaml", repo_root)
    table = {c.rule: c for c in estimate_cost(config)}
    osc = config["sweeps"]["oscillatory"]
    n_osc = len(osc["phi"]) * len(osc["gamma0"]) * len(osc["Sr"]) * len(osc["seeds"])
    steady = config["sweeps"]["steady"]
    n_steady = len(steady["phi"]) * len(steady["Sr"]) * len(steady["seeds"])
    assert table["simulate"].jobs == n_osc + n_steady
    # N = 500 and 50 samples: each oscillatory run is 5000 periods x the measured 0.54 s
    assert table["simulate"].longest_s >= 5000 * SECONDS_PER_PERIOD_N500 - 1e-6
    # onset runs are counted to their caps (an upper bound), at steps_per_period x
    # gamma0/0.05 steps per period, the measured cost being at 50
    from sheared.onset_runs import ladder_runs

    longest = max(
        s["max_periods"] * max(1.0, s["gamma0"] / 0.05) * s["steps_per_period"] / 50
        for s in ladder_runs(config["run_length"]).values()
    )
    assert table["onset_run"].longest_s == pytest.approx(longest * SECONDS_PER_PERIOD_N500)
    text = estimate_markdown(list(table.values()))
    assert text.splitlines()[-1].startswith("| **total** |")
    assert (
        main(
            [
                "--estimate",
                str(repo_root / "workflow/configs/authors.yaml"),
                "--root",
                str(repo_root),
            ]
        )
        == 0
    )
