"""The SLURM workflow profile resolves the default workflow in a dry run."""

from __future__ import annotations

import importlib.util
import shutil

import pytest
from test_workflow import run_snakemake


@pytest.mark.skipif(
    importlib.util.find_spec("snakemake_executor_plugin_slurm") is None,
    reason="snakemake-executor-plugin-slurm not installed",
)
def test_slurm_profile_dry_run(repo_root, tmp_path):
    shutil.copy(repo_root / "config.yaml", tmp_path / "config.yaml")
    result = run_snakemake(
        repo_root, "-n", "--workflow-profile", str(repo_root / "profiles" / "slurm"), cwd=tmp_path
    )
    output = result.stdout + result.stderr
    assert result.returncode == 0, output
    assert "Job stats" in output
    assert "slurm" in output.lower()
