"""The ingestion on the command line and in the workflow, including real exports swapped in."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import xarray as xr
from experiments_helpers import ARES, manifest_text, osc_step, trios5_text

from sheared.cli import main
from sheared.experiments import SYNTHETIC_LABEL


def test_ingest_then_plot_with_label_on_every_panel(repo_root, tmp_path, capsys):
    out = tmp_path / "exp"
    manifest = repo_root / "data" / "experiments" / "manifest.yaml"
    assert main(["ingest", "--manifest", str(manifest), "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "wrote" in printed and "master_curve.nc (series = 81)" in printed
    assert "checks the pipeline, not the physics" in printed

    from sheared.figures import build_figure

    fig = build_figure("fig1", {"oscillatory": out / "oscillatory.nc", "steady": out / "steady.nc"})
    panels = fig.axes
    assert len(panels) == 4  # (a) eta_R, (b) N1, (c, d) the time sweeps
    for ax in panels:
        labels = [t.get_text().replace("\n", " ") for t in ax.texts if t.get_gid() == "data-label"]
        assert labels and labels[0] == SYNTHETIC_LABEL, ax
    assert [len(ax.get_lines()) > 0 for ax in panels] == [True] * 4

    stem = tmp_path / "fig1"
    argv = ["figure", "fig1", "--oscillatory", str(out / "oscillatory.nc"), "--steady"]
    argv += [str(out / "steady.nc"), "-o", str(stem), "--formats", "png"]
    assert main(argv) == 0
    assert (tmp_path / "fig1.png").stat().st_size > 10_000


def test_ingest_reports_bad_input_and_fails(tmp_path, capsys):
    (tmp_path / "run.txt").write_text(
        trios5_text(osc_step()).replace("Number of points\t3", "Number of points\t5")
    )
    (tmp_path / "m.yaml").write_text(manifest_text({"file": "run.txt"}))
    status = main(["ingest", "--manifest", str(tmp_path / "m.yaml"), "-o", str(tmp_path / "o")])
    assert status == 2
    err = capsys.readouterr().err
    assert f"{tmp_path / 'run.txt'}:7: column 'Number of points'" in err
    assert not (tmp_path / "o").exists()


def test_ingest_reports_manifest_errors(tmp_path, capsys):
    (tmp_path / "m.yaml").write_text(manifest_text({"file": "absent.txt"}))
    assert main(["ingest", "--manifest", str(tmp_path / "m.yaml"), "-o", str(tmp_path)]) == 2
    assert "manifest entry without its file" in capsys.readouterr().err


def snakemake(repo_root: Path, workdir: Path, *args: str) -> subprocess.CompletedProcess:
    exe = shutil.which("snakemake") or str(Path(sys.executable).with_name("snakemake"))
    # the rules call `sheared`, installed next to this interpreter
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}"}
    return subprocess.run(
        [exe, "--snakefile", str(repo_root / "Snakefile"), *args],
        cwd=workdir,
        capture_output=True,
        text=True,
        timeout=300,
        env=env,
    )


def test_workflow_ingests_a_real_export_without_code_change(repo_root, tmp_path):
    """Replace the synthetic files by a real TRIOS export and its manifest entry; re-run."""
    data = tmp_path / "data" / "experiments"
    data.mkdir(parents=True)
    shutil.copy(ARES, data / "ares_tts.txt")
    (data / "manifest.yaml").write_text(
        manifest_text({"file": "ares_tts.txt", "sample": "TTS polymer (hermes-rheo)", "phi": 0.1})
    )
    shutil.copy(repo_root / "config.yaml", tmp_path / "config.yaml")
    target = "results/experiments/oscillatory.nc"
    result = snakemake(repo_root, tmp_path, "--cores", "1", target)
    assert result.returncode == 0, result.stdout + result.stderr
    with xr.open_dataset(tmp_path / target) as ds:
        assert ds.sizes["series"] == 20
        assert ds.attrs["synthetic"] == "false"
        assert "ares_tts.txt" in ds.attrs["source_files"]
    # changed data make the rule run again (Snakemake compares content, not only mtimes)
    dry = snakemake(repo_root, tmp_path, "-n", target)
    assert "Nothing to be done" in dry.stdout + dry.stderr
    with open(data / "ares_tts.txt", "a", encoding="utf-8") as handle:
        handle.write("\n")
    later = (tmp_path / target).stat().st_mtime + 60
    os.utime(data / "ares_tts.txt", (later, later))
    dry = snakemake(repo_root, tmp_path, "-n", target)
    assert "ingest_experiments" in dry.stdout


def test_workflow_stops_on_a_bad_manifest_before_any_job(repo_root, tmp_path):
    data = tmp_path / "data" / "experiments"
    data.mkdir(parents=True)
    shutil.copy(ARES, data / "ares.txt")
    shutil.copy(ARES, data / "unlisted.txt")
    (data / "manifest.yaml").write_text(manifest_text({"file": "ares.txt"}))
    shutil.copy(repo_root / "config.yaml", tmp_path / "config.yaml")
    result = snakemake(repo_root, tmp_path, "-n")
    output = result.stdout + result.stderr
    assert result.returncode != 0
    assert "export file 'unlisted.txt'" in output and "missing from the manifest" in output
    assert "Job stats" not in output


@pytest.mark.parametrize("command", [["ingest", "--help"], ["figure", "fig1", "--help"]])
def test_subcommands_are_registered(command, capsys):
    with pytest.raises(SystemExit) as info:
        main(command)
    assert info.value.code == 0
    assert "usage: sheared" in capsys.readouterr().out
