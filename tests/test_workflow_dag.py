"""The workflow's DAG, by dry runs in scratch working directories (nothing is computed).

* the default and the CI configs resolve to the whole chain;
* a figure target schedules only the runs and analyses that figure needs;
* adding one sweep point reruns only the new runs and what is downstream of them;
* a cosmetic change to a figure script redraws figures, never reruns a simulation.

For the last two the outputs are faked: empty files, marked up to date with
``snakemake --touch --forceall`` (which also records the params and inputs Snakemake compares).
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from collections import Counter
from pathlib import Path

import pytest
import yaml

from sheared.config import load_yaml, validate
from sheared.figures import FIGURES
from sheared.sweeps import budget_run_ids, microstructure_run_ids, run_ids

SNAKEMAKE = shutil.which("snakemake") or str(Path(sys.executable).with_name("snakemake"))
REPO = Path(__file__).resolve().parents[1]
CI_CONFIG = REPO / "workflow" / "configs" / "ci.yaml"


def snakemake(*args: str, cwd: Path, env: dict | None = None) -> subprocess.CompletedProcess:
    result = subprocess.run(
        [SNAKEMAKE, "--snakefile", str(REPO / "Snakefile"), *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, **(env or {})},
    )
    assert result.returncode == 0, result.stdout + result.stderr
    return result


def planned(*args: str, cwd: Path, env: dict | None = None) -> tuple[Counter, list[str]]:
    """Jobs of a dry run: rule -> count (a job of the one figure rule as ``figure:<fig>``),
    and the run wildcards of the simulate jobs."""
    out = snakemake("-n", *args, cwd=cwd, env=env).stdout
    rules = Counter(re.findall(r"^(?:local)?rule (\w+):$", out, flags=re.M))
    rules.pop("figure", None)
    runs = []
    for block in re.split(r"\n(?=(?:local)?rule \w+:)", out):
        if block.startswith("rule simulate:"):
            runs += re.findall(r"wildcards: run=(\S+)", block)
        if block.startswith("rule figure:"):
            rules["figure:" + re.search(r"wildcards: fig=(\w+)", block).group(1)] += 1
    return rules, sorted(runs)


def resolved(path: Path) -> dict:
    schema = load_yaml(REPO / "workflow" / "schemas" / "config.schema.yaml")
    return validate(load_yaml(path), schema)


def fake_outputs(cwd: Path, config: Path, env: dict | None = None) -> None:
    """Create every output of the DAG empty and mark all of them up to date."""
    summary = snakemake("--configfile", str(config), "--summary", cwd=cwd, env=env).stdout
    for line in summary.splitlines()[1:]:
        path = cwd / line.split("\t")[0]
        path.parent.mkdir(parents=True, exist_ok=True)
        path.touch()
    snakemake(
        "--configfile",
        str(config),
        "--touch",
        "--forceall",
        "--cores",
        "1",
        "--quiet",
        cwd=cwd,
        env=env,
    )
    rules, _ = planned("--configfile", str(config), cwd=cwd, env=env)
    assert not rules, f"faked outputs are not up to date: {rules}"


@pytest.fixture()
def ci_copy(tmp_path) -> Path:
    """A scratch working directory with an editable copy of the CI config."""
    shutil.copy(CI_CONFIG, tmp_path / "ci.yaml")
    return tmp_path / "ci.yaml"


ALL_STAGES = {
    "packing",
    "simulate",
    "analyse_run",
    "aggregate_viscosity",
    "aggregate_microstructure",
    "stress_budget",
    "fit_rheology",
    "fit_microstructure",
    "ingest_experiments",
    "hamaker",
    "phase_diagram",
    "cluster_snapshot",
    "onset_run",
    "run_length",
    "protocol_effects",
    *(f"figure:{name}" for name in FIGURES),
    "contact_sheet",
    "numbers",
    "record_config",
    "all",
}


def test_default_config_resolves_to_the_whole_chain(tmp_path):
    shutil.copy(REPO / "config.yaml", tmp_path / "config.yaml")
    rules, runs = planned(cwd=tmp_path)
    assert set(rules) == ALL_STAGES
    assert runs == sorted(run_ids(resolved(REPO / "config.yaml")))


def test_ci_config_resolves_to_the_whole_chain(ci_copy):
    rules, runs = planned("--configfile", str(ci_copy), cwd=ci_copy.parent)
    assert set(rules) == ALL_STAGES
    assert runs == sorted(run_ids(resolved(ci_copy)))
    assert rules["analyse_run"] == len(runs)


def test_a_figure_schedules_only_what_it_needs(ci_copy):
    config = resolved(ci_copy)
    cwd = ci_copy.parent
    rules, runs = planned("results/figures/fig2.pdf", "--configfile", str(ci_copy), cwd=cwd)
    assert set(rules) == {
        "packing",
        "simulate",
        "analyse_run",
        "aggregate_viscosity",
        "fit_rheology",
        "ingest_experiments",
        "hamaker",
        "figure:fig2",
    }
    assert runs == sorted(run_ids(config))
    rules, runs = planned("results/figures/fig3.pdf", "--configfile", str(ci_copy), cwd=cwd)
    assert set(rules) == {"packing", "simulate", "analyse_run", "stress_budget", "figure:fig3"}
    assert runs == sorted(budget_run_ids(config)) and all("phi0.4_" in r for r in runs)
    rules, _ = planned("results/figures/fig1.png", "--configfile", str(ci_copy), cwd=cwd)
    assert set(rules) == {"ingest_experiments", "figure:fig1"}


def test_only_microstructure_runs_record_stroboscopic_data(ci_copy):
    text = yaml.safe_load(ci_copy.read_text())
    text["sweeps"]["oscillatory"]["phi"] = [0.3, 0.4, 0.5]
    ci_copy.write_text(yaml.safe_dump(text))
    config = resolved(ci_copy)
    # The microstructure table reads only them (Fig. 4 also needs Sr_c, from every OS run).
    _, runs = planned(
        "results/tables/microstructure.nc", "--configfile", str(ci_copy), cwd=ci_copy.parent
    )
    assert runs == sorted(microstructure_run_ids(config))
    assert runs and not any("phi0.3_" in r for r in runs)
    from sheared.sweeps import run_config

    flags = {rid: run_config(config, rid)["record"]["stroboscopic"] for rid in run_ids(config)}
    assert {rid for rid, on in flags.items() if on} == set(microstructure_run_ids(config))
    assert not flags["osc/phi0.3_gamma0.05_Sr1.0_seed1"]


def test_a_selection_outside_the_sweeps_stops_the_workflow(ci_copy):
    text = yaml.safe_load(ci_copy.read_text())
    text["analysis"]["microstructure_phi"] = [0.45]
    ci_copy.write_text(yaml.safe_dump(text))
    result = subprocess.run(
        [SNAKEMAKE, "--snakefile", str(REPO / "Snakefile"), "-n", "--configfile", str(ci_copy)],
        cwd=ci_copy.parent,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode != 0
    assert "analysis.microstructure_phi: 0.45 is not in sweeps.oscillatory.phi" in (
        result.stdout + result.stderr
    )


def test_adding_a_sweep_point_reruns_only_the_new_runs_and_downstream(ci_copy):
    cwd = ci_copy.parent
    fake_outputs(cwd, ci_copy)
    before = set(run_ids(resolved(ci_copy)))
    text = yaml.safe_load(ci_copy.read_text())
    text["sweeps"]["oscillatory"]["Sr"].append(30.0)
    ci_copy.write_text(yaml.safe_dump(text))
    new = set(run_ids(resolved(ci_copy))) - before
    assert len(new) == 2
    rules, runs = planned("--configfile", str(ci_copy), cwd=cwd)
    assert set(runs) == new
    assert rules["simulate"] == rules["analyse_run"] == len(new)
    # downstream of the new runs; the packings, the experiments, Fig. 1, the snapshot
    # (of the smallest Sr), the run-length analysis (its own runs, Fig. 6) and the protocol
    # effects (committed benchmark results) are not
    assert set(rules) == ALL_STAGES - {
        "packing",
        "ingest_experiments",
        "figure:fig1",
        "cluster_snapshot",
        "onset_run",
        "run_length",
        "protocol_effects",
        "figure:fig6",
    }


def test_a_cosmetic_figure_change_never_reruns_a_simulation(ci_copy):
    cwd = ci_copy.parent
    # An editable copy of the package, imported instead of the installed one.
    src = cwd / "src"
    shutil.copytree(
        REPO / "src" / "sheared", src / "sheared", ignore=shutil.ignore_patterns("__pycache__")
    )
    env = {"PYTHONPATH": str(src)}
    fake_outputs(cwd, ci_copy, env=env)
    script = src / "sheared" / "figures" / "fig2.py"
    script.write_text(script.read_text() + "\n# a cosmetic change\n")
    rules, runs = planned("--configfile", str(ci_copy), cwd=cwd, env=env)
    assert not runs
    assert set(rules) == {"figure:fig2", "contact_sheet", "numbers", "all"}
