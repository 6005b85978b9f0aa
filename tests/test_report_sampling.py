"""The report's table of what the reduced sampling costs: the shipped configs, merged as
Snakemake merges an override file, give known counts and ratios."""

from __future__ import annotations

import math
import re

import pytest

from sheared.config import load_yaml, merge_configs, validate
from sheared.report.claims import evaluate_claims
from sheared.report.numbers import numbers_tex
from sheared.report.results import Results
from sheared.report.sampling import error_factor, sampling_rows, sweep_sampling


def _resolved(repo_root, *overlays):
    config = load_yaml(repo_root / "config.yaml")
    for name in overlays:
        config = merge_configs(config, load_yaml(repo_root / name))
    return validate(config, load_yaml(repo_root / "workflow" / "schemas" / "config.schema.yaml"))


def test_merge_replaces_lists_and_merges_mappings():
    base = {"a": {"x": 1, "y": [1, 2]}, "b": 2}
    merged = merge_configs(base, {"a": {"y": [3]}, "c": {"z": 1}})
    assert merged == {"a": {"x": 1, "y": [3]}, "b": 2, "c": {"z": 1}}
    assert base == {"a": {"x": 1, "y": [1, 2]}, "b": 2}  # the base is not modified
    assert merge_configs(base, None) == base


def test_shipped_configs_give_known_sampling(repo_root):
    default = sweep_sampling(_resolved(repo_root))
    paper = sweep_sampling(_resolved(repo_root, "workflow/configs/paper.yaml"))
    # read the counts off the YAML files themselves, not off the code under test
    osc = load_yaml(repo_root / "config.yaml")["sweeps"]["oscillatory"]
    assert default.particle_periods == 500 * osc["periods"] * len(osc["seeds"])
    assert default.n_oscillatory_runs == len(osc["phi"]) * len(osc["gamma0"]) * len(osc["Sr"])
    ref = load_yaml(repo_root / "workflow/configs/paper.yaml")["sweeps"]["oscillatory"]
    assert paper.periods == ref["periods"] and paper.seeds == len(ref["seeds"])
    ratio = paper.particle_periods / default.particle_periods
    assert error_factor(default, paper) == pytest.approx(math.sqrt(ratio))
    rows = dict((name, (a, b)) for name, a, b in sampling_rows(default, paper))
    assert rows["periods per run"] == (str(osc["periods"]), str(ref["periods"]))
    # the default's 50 samples at gamma0 = 0.05: 0.628% intervals in two equal steps of 0.314%
    assert default.largest_strain_per_step == pytest.approx(math.pi * 0.05 / 50)
    assert paper.largest_strain_per_step <= 0.0016 * (1 + 1e-12)
    assert rows["CG residual"] == ("1e-05", "1e-07")


def test_numbers_tex_writes_the_sampling_table(repo_root):
    default = sweep_sampling(_resolved(repo_root))
    paper = sweep_sampling(_resolved(repo_root, "workflow/configs/paper.yaml"))
    results = Results(gamma0_phi_c=0.82)
    text = numbers_tex(
        evaluate_claims(results), results, config_sha256="0" * 64, sampling=(default, paper)
    )
    macros = dict(re.findall(r"^\\newcommand\{\\([A-Za-z]+)\}\{(.*)\}$", text, re.M))
    assert macros["NumSamplingErrorFactor"] == f"{error_factor(default, paper):.2g}"
    assert macros["NumSamplingPeriodsRatio"] == f"{paper.periods / default.periods:.3g}"
    start = text.index(r"\newcommand{\RunSamplingTable}")
    table = text[start : text.index(r"\end{tabular}", start)]
    assert table.count(r"\tabularnewline") == 1 + len(sampling_rows(default, paper))
    without = numbers_tex(evaluate_claims(results), results, config_sha256="0" * 64)
    assert r"\newcommand{\RunSamplingTable}{\mbox{n/a}}" in without


def test_incomplete_config_is_named():
    with pytest.raises(ValueError, match="missing key 'sweeps'"):
        sweep_sampling({"run_defaults": {"N": 5}})
