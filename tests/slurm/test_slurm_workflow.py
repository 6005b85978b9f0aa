"""The workflow on a real SLURM cluster (one node, started by tests/slurm/cluster.sh).

One module-scoped run does the expensive part once: a local reference run of
tests/slurm/tiny.yaml, then the same config through ``--workflow-profile profiles/slurm``,
with one ``simulate`` job cancelled (``scancel``) mid-run and the workflow rerun. The tests then
check that every job went through sbatch, that the products equal the local run's, that the
cancelled run resumed from its checkpoint, and that a job over its memory request fails with
SLURM's message and is retried with more memory.

Needs root, ``slurmctld``/``slurmd``/``munged`` (Debian: slurm-wlm, munge) and the ``slurm``
extra; marked ``slurm`` and excluded from the default ``pytest``. Otherwise it skips, saying
why, unless SHEARED_REQUIRE_SLURM=1 (as in .ci/run), which turns the skip into a failure.
"""

from __future__ import annotations

import csv
import importlib.util
import os
import re
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from sheared.figures import FIGURES

pytestmark = pytest.mark.slurm

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
CLUSTER = HERE / "cluster.sh"
CONFIG = HERE / "tiny.yaml"
SNAKEMAKE = shutil.which("snakemake") or str(Path(sys.executable).with_name("snakemake"))
# The run that is cancelled mid-way, and the one that is pushed over its memory request.
PREEMPTED = "steady/phi0.4_Sr0.1_seed1"  # the longest run of tiny.yaml (about 3 s)
OVER_MEMORY = "osc/phi0.4_gamma0.05_Sr0.3_seed1"
# Options for a cluster without accounting: squeue for job status (sacct has no database to
# ask), no account; status checks start after 1 s instead of 40 (jobs here last seconds).
NO_ACCOUNTING = [
    "--slurm-status-command",
    "squeue",
    "--slurm-no-account",
    "--slurm-init-seconds-before-status-checks",
    "1",
    "--slurm-keep-successful-logs",
]
TIMEOUT = 900


def _missing_prerequisite() -> str | None:
    if os.geteuid() != 0:
        return "needs root (slurmd launches the jobs)"
    for cmd in ("munged", "slurmctld", "slurmd", "sbatch", "squeue", "scancel"):
        if shutil.which(cmd) is None:
            return f"{cmd} not found (Debian packages slurm-wlm and munge)"
    if importlib.util.find_spec("snakemake_executor_plugin_slurm") is None:
        return 'snakemake-executor-plugin-slurm not installed (pip install -e ".[slurm]")'
    return None


def _skip_or_fail(reason: str):
    if os.environ.get("SHEARED_REQUIRE_SLURM") == "1":
        pytest.fail(f"SHEARED_REQUIRE_SLURM=1 but {reason}")
    pytest.skip(reason)


@dataclass
class Cluster:
    root: Path
    env: dict[str, str]

    def run(self, *args: str) -> str:
        out = subprocess.run(args, env=self.env, capture_output=True, text=True, check=True)
        return out.stdout


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    if reason := _missing_prerequisite():
        _skip_or_fail(reason)
    root = tmp_path_factory.mktemp("slurm-cluster")
    started = subprocess.run(
        ["bash", str(CLUSTER), "start", str(root)], capture_output=True, text=True
    )
    if started.returncode != 0:
        _skip_or_fail(f"cluster.sh could not start SLURM: {started.stderr.strip()[-2000:]}")
    env = dict(os.environ, SLURM_CONF=str(root / "etc" / "slurm.conf"), PYTHONUNBUFFERED="1")
    env["PATH"] = f"{root / 'bin'}:{env['PATH']}"
    try:
        yield Cluster(root, env)
    finally:
        subprocess.run(["bash", str(CLUSTER), "stop", str(root)], capture_output=True)


def snakemake(workdir: Path, *args: str, env=None, log: Path | None = None, background=False):
    """Run Snakemake on tiny.yaml in ``workdir``; its output goes to ``log`` (appended) or is
    returned. ``background`` returns the process instead of waiting."""
    cmd = [SNAKEMAKE, "--snakefile", str(REPO / "Snakefile"), "--configfile", str(CONFIG), *args]
    if log is None:
        proc = subprocess.Popen(
            cmd, cwd=workdir, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
        )
    else:
        with open(log, "a") as handle:
            proc = subprocess.Popen(cmd, cwd=workdir, env=env, stdout=handle, stderr=handle)
    if background:
        return proc
    out, _ = proc.communicate(timeout=TIMEOUT)
    return proc.returncode, (log.read_text() if log else out)


def slurm_snakemake(cluster: Cluster, workdir: Path, *args: str, **kw):
    profile = ["--workflow-profile", str(REPO / "profiles" / "slurm"), *NO_ACCOUNTING]
    return snakemake(workdir, *profile, *args, env=cluster.env, **kw)


def checkpoint_sample(path: Path) -> tuple[int, int] | None:
    """(samples done, integration steps done) of a checkpoint, None while none is readable."""
    try:
        with np.load(path) as data:
            k = int(data["meta_sample"])
            return k, int(np.sum(data["rec_steps"][:k]))
    except (OSError, ValueError, KeyError, EOFError):
        return None


def slurm_job_of(cluster: Cluster, rule: str, run: str) -> str | None:
    """The running SLURM job of ``rule`` for run ``run``: the plugin's job comment is
    ``rule_<rule>_wildcards_<wildcards, / as _>``."""
    comment = f"rule_{rule}_wildcards_{run.replace('/', '_')}"
    for line in cluster.run("squeue", "-h", "-t", "running", "-o", "%i|%k").splitlines():
        job_id, _, job_comment = line.partition("|")
        if job_comment.strip() == comment:
            return job_id.strip()
    return None


def job_records(cluster: Cluster) -> list[dict[str, str]]:
    """slurmctld's job completion records (jobcomp/filetxt), one dict per finished job."""
    path = cluster.root / "log" / "jobcomp.txt"
    lines = path.read_text().splitlines() if path.exists() else []
    return [dict(f.split("=", 1) for f in line.split() if "=" in f) for line in lines]


@dataclass
class Runs:
    local: Path
    slurm: Path
    local_wall: float
    slurm_wall: float
    preempted_job: str
    before: tuple[int, int]
    n_samples: int
    first_log: str
    records_before_memory: list[dict[str, str]]


@pytest.fixture(scope="module")
def runs(cluster, tmp_path_factory):
    # The local reference runs alongside the first SLURM pass, filling the pauses between
    # the cluster jobs (the test's wall time is what CI pays).
    local = tmp_path_factory.mktemp("local")
    local_log = local / "snakemake-local.log"
    t0 = time.perf_counter()
    local_proc = snakemake(local, "--cores", "2", log=local_log, background=True)

    work = tmp_path_factory.mktemp("slurm")
    log = work / "snakemake-slurm.log"
    target = f"results/runs/{PREEMPTED}.nc"
    ckpt = work / (target + ".checkpoint.npz")
    t0 = time.perf_counter()
    # First pass, without retries: the cancelled job fails the workflow, as a preemption
    # would; Snakemake lets the other running jobs finish and stops.
    proc = slurm_snakemake(cluster, work, "--retries", "0", log=log, background=True)
    job_id = None
    deadline = time.monotonic() + TIMEOUT
    cancelled = False
    while not cancelled and proc.poll() is None and time.monotonic() < deadline:
        if job_id is None:
            job_id = slurm_job_of(cluster, "simulate", PREEMPTED)
        else:
            state = checkpoint_sample(ckpt)
            if state and state[0] >= 5:
                cluster.run("scancel", job_id)
                cancelled = True
        time.sleep(0.02)
    code = proc.wait(timeout=TIMEOUT)
    assert local_proc.wait(timeout=TIMEOUT) == 0, local_log.read_text()[-5000:]
    local_wall = time.perf_counter() - t0
    assert cancelled, f"never caught {target} mid-run:\n{log.read_text()[-5000:]}"
    assert code != 0, "the workflow succeeded although a job was cancelled"
    assert f"SLURM-job '{job_id}' failed, SLURM status is: 'CANCELLED'" in log.read_text()
    assert not (work / target).exists()
    before = checkpoint_sample(ckpt)
    assert before is not None, "the cancelled run left no checkpoint"
    first_log = (work / f"results/logs/simulate/{PREEMPTED}.log").read_text()
    # The rerun: the same command as a user would type it (the profile's retries apply).
    code, out = slurm_snakemake(cluster, work, log=log)
    slurm_wall = time.perf_counter() - t0
    assert code == 0, out[-5000:]
    with xr.open_dataset(work / target) as ds:
        n_samples = int(ds.sizes["sample"])
    return Runs(
        local,
        work,
        local_wall,
        slurm_wall,
        job_id,
        before,
        n_samples,
        first_log,
        job_records(cluster),
    )


def _snakemake_jobs(log_text: str) -> list[str]:
    # "Job 12 has been submitted with SLURM jobid 34 (log: ...)"
    return re.findall(r"has been submitted with SLURM jobid (\d+)", log_text)


def test_every_job_went_through_sbatch(runs, cluster):
    log_text = (runs.slurm / "snakemake-slurm.log").read_text()
    submitted = _snakemake_jobs(log_text)
    records = {r["JobId"]: r for r in runs.records_before_memory}
    # Every Snakemake job of both passes has a SLURM job record, on this cluster's node, in
    # the workflow's directory; none ran locally (only the target rule `all`, which runs no
    # command, is a local rule).
    assert submitted, log_text[-3000:]
    assert set(submitted) <= set(records), set(submitted) - set(records)
    for job_id in submitted:
        assert records[job_id]["NodeList"] == os.uname().nodename.split(".")[0]
        assert records[job_id]["WorkDir"] == str(runs.slurm)
    assert set(re.findall(r"^localrule (\w+):", log_text, re.M)) == {"all"}
    states = sorted(records[j]["JobState"] for j in submitted)
    assert states.count("CANCELLED") == 1, states
    assert set(states) == {"COMPLETED", "CANCELLED"}, states
    # One SLURM job per job of the local run (the `all` target aside), plus the rerun of the
    # cancelled simulation.
    local_jobs = len(list((runs.local / "results" / "benchmarks").rglob("*.tsv")))
    assert len(submitted) == local_jobs + 1
    print(
        f"\nlocal reference run (beside the first SLURM pass) {runs.local_wall:.0f} s;"
        f" both SLURM passes done after {runs.slurm_wall:.0f} s"
    )
    print(f"{len(submitted)} SLURM jobs, records (jobcomp/filetxt):")
    for job_id in submitted:
        r = records[job_id]
        print(
            f"  {job_id} {r['JobState']} node={r['NodeList']} tres={r['Tres']} "
            f"start={r['StartTime']} end={r['EndTime']}"
        )


def _figure_bytes(path: Path) -> bytes:
    data = path.read_bytes()
    if path.suffix == ".pdf":
        # The only non-deterministic bytes of a matplotlib PDF: its creation date.
        data = re.sub(rb"/CreationDate \(D:[0-9+\-Z']+\)", b"/CreationDate ()", data)
    return data


def test_products_identical_to_local_run(runs):
    claims = "results/report/claims.csv"
    assert (runs.slurm / claims).read_bytes() == (runs.local / claims).read_bytes()
    with open(runs.local / claims, newline="") as handle:
        assert len(list(csv.reader(handle))) > 1
    figures = sorted((runs.local / "results" / "figures").glob("fig*.*"))
    assert len(figures) == 2 * len(FIGURES), figures  # every figure, PDF and PNG
    for local_figure in figures:
        slurm_figure = runs.slurm / local_figure.relative_to(runs.local)
        assert _figure_bytes(slurm_figure) == _figure_bytes(local_figure), local_figure.name
    assert (runs.slurm / "paper/numbers.tex").read_bytes() == (
        runs.local / "paper/numbers.tex"
    ).read_bytes()


def _data_identical(a: Path, b: Path):
    # Data and coordinates bit for bit; attributes carry wall times and may differ.
    with xr.open_dataset(a) as x, xr.open_dataset(b) as y:
        assert sorted(x.variables) == sorted(y.variables)
        for name in x.variables:
            u, v = x[name].values, y[name].values
            assert u.dtype == v.dtype and u.shape == v.shape, name
            if u.dtype.kind == "f":
                assert np.array_equal(u, v, equal_nan=True), f"{a.name}: {name}"
            else:
                assert np.array_equal(u, v), f"{a.name}: {name}"


def test_preempted_run_resumed_from_checkpoint(runs):
    done, steps = runs.before
    # Cancelled mid-run: some samples done, not all.
    assert 0 < done < runs.n_samples, (done, runs.n_samples)
    # The rerun's progress starts where the checkpoint left off, not at zero.
    rerun_log = (runs.slurm / f"results/logs/simulate/{PREEMPTED}.log").read_text()
    first = re.search(r"(\d+)/(\d+) \[", rerun_log)
    assert first, rerun_log
    assert int(first.group(1)) == done, (first.group(0), done)
    assert int(first.group(2)) == runs.n_samples
    progress = re.findall(r"(\d+)/\d+ \[", runs.first_log)
    print(f"\nprogress lines of the cancelled job's log: {progress}")
    print(
        f"cancelled SLURM job {runs.preempted_job} at sample {done}/{runs.n_samples} "
        f"({steps} integration steps); the rerun started at {first.group(0)[:-2]}"
    )
    # ... and its result is bit-identical to the uninterrupted local run.
    _data_identical(
        runs.slurm / f"results/runs/{PREEMPTED}.nc", runs.local / f"results/runs/{PREEMPTED}.nc"
    )
    assert not (runs.slurm / f"results/runs/{PREEMPTED}.nc.checkpoint.npz").exists()


def test_all_run_files_identical_to_local_run(runs):
    local_runs = sorted((runs.local / "results" / "runs").rglob("*.nc"))
    assert len(local_runs) == 8
    for path in local_runs:
        _data_identical(runs.slurm / path.relative_to(runs.local), path)


def test_over_memory_job_fails_naming_memory_and_is_retried_with_more(runs, cluster):
    target = f"results/runs/{OVER_MEMORY}.nc"
    log = runs.slurm / "snakemake-memory.log"
    # The rule asks for 2000 MB x attempt; this override keeps the attempt scaling but starts
    # far below what the job needs (python, numpy and snakemake alone exceed 150 MB; a
    # simulate job step peaks near 400 MB), so attempt 1 is killed and attempt 2 (600 MB)
    # passes.
    code, out = slurm_snakemake(
        cluster,
        runs.slurm,
        "--set-resources",
        "simulate:mem_mb=150 * 4 ** (attempt - 1)",
        "--retries",
        "1",
        "--forcerun",
        target,
        "--",
        target,
        log=log,
    )
    assert code == 0, out[-5000:]
    failed = re.findall(r"SLURM-job '(\d+)' failed, SLURM status is: '(\w+)'", out)
    assert len(failed) == 1, out[-5000:]
    failed_id, state = failed[0]
    records = {r["JobId"]: r for r in job_records(cluster)}
    submitted = _snakemake_jobs(out)
    assert len(submitted) == 2 and submitted[0] == failed_id, submitted
    assert records[submitted[0]]["Tres"].split(",")[1] == "mem=150M"
    assert records[submitted[1]]["Tres"].split(",")[1] == "mem=600M"
    assert records[submitted[0]]["JobState"] == state == "FAILED"
    assert records[submitted[1]]["JobState"] == "COMPLETED"
    # The SLURM log that Snakemake's error message points to names the resource.
    slurm_log = re.search(rf"(\S+/{failed_id}\.log)", out).group(1)
    assert "exceeded memory limit" in Path(slurm_log).read_text()
    assert f"{slurm_log}" in out
    _data_identical(runs.slurm / target, runs.local / target)
