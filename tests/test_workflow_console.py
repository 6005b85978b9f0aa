"""What a person reads on the console: the rerun reason of record_config, the onerror message,
and the interrupted-run recovery of the default profile (profiles/default)."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import time
from pathlib import Path

import xarray as xr
from test_workflow import SNAKEMAKE, run_snakemake


def test_record_config_rerun_reason_names_the_changed_key(repo_root, tmp_path):
    shutil.copy(repo_root / "config.yaml", tmp_path / "config.yaml")
    target = "results/provenance/config.nc"
    first = run_snakemake(repo_root, "--cores", "1", target, cwd=tmp_path)
    assert first.returncode == 0, first.stdout + first.stderr
    override = tmp_path / "n400.yaml"
    override.write_text("run_defaults:\n  N: 400\n")
    dry = run_snakemake(repo_root, "-n", target, "--configfile", str(override), cwd=tmp_path)
    output = dry.stdout + dry.stderr
    assert dry.returncode == 0, output
    reasons = [line for line in output.splitlines() if "Params have changed" in line]
    assert reasons, output
    reason = reasons[0]
    assert "run_defaults.N=500" in reason and "run_defaults.N=400" in reason, reason
    # only the changed setting, not the whole config
    assert "results_dir" not in reason and "sweeps" not in reason, reason


def test_onerror_names_the_failed_jobs_log(repo_root, tmp_path):
    shutil.copy(repo_root / "config.yaml", tmp_path / "config.yaml")
    data = tmp_path / "data" / "experiments"
    shutil.copytree(repo_root / "data" / "experiments", data)
    (data / "synthetic_phi20.txt").write_text("not an instrument export\n")
    result = run_snakemake(
        repo_root, "--cores", "1", "ingest_experiments", "--workflow-profile", "none", cwd=tmp_path
    )
    output = result.stdout + result.stderr
    assert result.returncode != 0, output
    log = (tmp_path / "results" / "logs" / "ingest_experiments.log").resolve()
    assert "== sheared: workflow FAILED" in output, output
    assert f"rule ingest_experiments failed; its log: {log}" in output, output
    assert "synthetic_phi20.txt" in output  # the tail of that log names the bad file


# A run that takes some seconds (so that it can be killed mid-way) with a checkpoint every two
# samples; the smallest sweep the workflow accepts.
RECOVERY_CONFIG = """\
run_defaults:
  N: 50
  checkpoint: {every_samples: 2}
  samples_per_period: 20
sweeps:
  oscillatory: {phi: [0.4], gamma0: [0.05], Sr: [1.0], periods: 40, seeds: [1]}
  steady: {phi: [0.4], Sr: [], strain: 1.0, seeds: [1]}
analysis: {microstructure_phi: [0.4], budget_phi: 0.4}
"""
RUN = "results/runs/osc/phi0.4_gamma0.05_Sr1.0_seed1.nc"


def snakemake_command(repo_root: Path) -> list[str]:
    # the same command both times, as a user would retype it; the default profile applies
    return [SNAKEMAKE, "--snakefile", str(repo_root / "Snakefile"), "--cores", "1", "runs"]


def test_killed_run_resumes_from_its_checkpoint(repo_root, tmp_path):
    (tmp_path / "config.yaml").write_text(RECOVERY_CONFIG)
    checkpoint = tmp_path / f"{RUN}.checkpoint.npz"
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    first = subprocess.Popen(
        snakemake_command(repo_root),
        cwd=tmp_path,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,  # its own process group: the kill takes the job with it
    )
    try:
        deadline = time.monotonic() + 240
        while not checkpoint.exists():
            assert first.poll() is None, "the run ended before it could be interrupted"
            assert time.monotonic() < deadline, "no checkpoint written within 240 s"
            time.sleep(0.1)
        # Kill at once: on a quiet machine the whole run takes only seconds.
    finally:
        os.killpg(first.pid, signal.SIGKILL)  # as a crash or `kill -9` would
        first.wait()
    assert checkpoint.exists() and not (tmp_path / RUN).exists()

    # A hard kill leaves Snakemake's lock behind: the README's one extra step.
    unlock = subprocess.run(
        [*snakemake_command(repo_root), "--unlock"], cwd=tmp_path, capture_output=True, text=True
    )
    assert unlock.returncode == 0, unlock.stdout + unlock.stderr

    second = subprocess.run(
        snakemake_command(repo_root), cwd=tmp_path, env=env, capture_output=True, text=True
    )
    assert second.returncode == 0, second.stdout + second.stderr
    log = (tmp_path / "results/logs/simulate/osc/phi0.4_gamma0.05_Sr1.0_seed1.log").read_text()
    assert "resuming from checkpoint" in log, log
    assert not checkpoint.exists()
    with xr.open_dataset(tmp_path / RUN) as ds:
        assert ds.sizes["sample"] == 40 * 20
        assert bool(ds.stress.notnull().all())
    # and the workflow considers the runs complete
    dry = subprocess.run(
        [*snakemake_command(repo_root), "-n"], cwd=tmp_path, capture_output=True, text=True
    )
    assert "Nothing to be done" in dry.stdout + dry.stderr, dry.stdout + dry.stderr
