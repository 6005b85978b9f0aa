"""The SLURM workflow profile: it resolves the default workflow in a dry run, takes partition
and account from the environment, and declares no resources of its own (the rules do)."""

from __future__ import annotations

import importlib.util
import os
import shutil

import pytest
import yaml
from test_workflow import run_snakemake

needs_plugin = pytest.mark.skipif(
    importlib.util.find_spec("snakemake_executor_plugin_slurm") is None,
    reason='snakemake-executor-plugin-slurm not installed (pip install -e ".[slurm]")',
)


def test_profile_declares_no_rule_resources(repo_root):
    profile = yaml.safe_load((repo_root / "profiles" / "slurm" / "config.yaml").read_text())
    assert profile["executor"] == "slurm"
    assert "set-resources" not in profile  # per-rule resources live in the rules only
    assert set(profile["default-resources"]) == {"slurm_partition", "slurm_account"}
    assert profile["retries"] >= 1  # the rules' attempt scaling needs a retry


@needs_plugin
def test_slurm_profile_dry_run(repo_root, tmp_path, monkeypatch):
    shutil.copy(repo_root / "config.yaml", tmp_path / "config.yaml")
    monkeypatch.setitem(os.environ, "SHEARED_SLURM_PARTITION", "part-from-env")
    monkeypatch.delitem(os.environ, "SHEARED_SLURM_ACCOUNT", raising=False)
    result = run_snakemake(
        repo_root,
        "-n",
        "--workflow-profile",
        str(repo_root / "profiles" / "slurm"),
        "runs",
        cwd=tmp_path,
    )
    output = result.stdout + result.stderr
    assert result.returncode == 0, output
    assert "Job stats" in output
    assert "slurm" in output.lower()
    assert "slurm_partition=part-from-env" in output
    assert "slurm_account=," in output  # unset: empty, so the plugin falls back
    # The rule's own request, at attempt 1.
    assert "mem_mb=2000" in output and "runtime=1440" in output
