"""The Snakemake workflow: bad configs stop it before any job; the default DAG resolves."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

SNAKEMAKE = shutil.which("snakemake") or str(Path(sys.executable).with_name("snakemake"))


def run_snakemake(repo_root: Path, *args: str, cwd: Path | None = None):
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    return subprocess.run(
        [SNAKEMAKE, "--snakefile", str(repo_root / "Snakefile"), *args],
        cwd=cwd or repo_root,
        capture_output=True,
        text=True,
        timeout=300,
        env=env,
    )


@pytest.fixture()
def workdir(tmp_path, repo_root):
    """A scratch working directory holding a copy of the default config."""
    shutil.copy(repo_root / "config.yaml", tmp_path / "config.yaml")
    return tmp_path


@pytest.mark.parametrize(
    ("bad_yaml", "expected"),
    [
        ("sweeps:\n  oscillatory:\n    gama0: [0.05]\n", "unknown key 'sweeps.oscillatory.gama0'"),
        ("run_defaults:\n  N: many\n", "key 'run_defaults.N' = 'many'"),
        ("run_defaults:\n  h_outer: 5.0\n", "key 'run_defaults.h_outer' = 5.0"),
    ],
)
def test_bad_config_stops_dry_run_with_message(repo_root, workdir, bad_yaml, expected):
    bad = workdir / "bad.yaml"
    bad.write_text(bad_yaml)
    result = run_snakemake(repo_root, "-n", "--configfile", str(bad), cwd=workdir)
    output = result.stdout + result.stderr
    assert result.returncode != 0, output
    assert expected in output, output
    assert "allowed" in output
    assert "Job stats" not in output, "jobs were scheduled despite the bad config"


def test_default_dry_run_succeeds(repo_root, workdir):
    result = run_snakemake(repo_root, "-n", cwd=workdir)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "Job stats" in result.stdout
