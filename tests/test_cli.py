"""The command-line entry point."""

from __future__ import annotations

import subprocess
import sys

import pytest
import xarray as xr

from sheared import __version__
from sheared.cli import main


def test_version_flag(capsys):
    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out.startswith(f"sheared {__version__}")


def test_python_dash_m_runs_the_cli():
    out = subprocess.run(
        [sys.executable, "-m", "sheared", "--version"], capture_output=True, text=True, check=True
    )
    assert out.stdout.startswith("sheared ")


def test_no_command_prints_help_and_fails(capsys):
    assert main([]) == 2
    assert "usage: sheared" in capsys.readouterr().err


def test_check_config_reports_bad_key(tmp_path, repo_root, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("results_dirr: out\n")
    schema = repo_root / "workflow" / "schemas" / "config.schema.yaml"
    assert main(["check-config", str(bad), "--schema", str(schema)]) == 2
    err = capsys.readouterr().err
    assert "unknown key 'results_dirr'" in err and "did you mean 'results_dir'" in err


def test_record_config_writes_provenance(tmp_path):
    out = tmp_path / "config.nc"
    assert main(["record-config", "--config-json", '{"a": 1}', "-o", str(out)]) == 0
    with xr.open_dataset(out) as ds:
        assert ds.attrs["config_json"] == '{"a":1}'


def test_record_config_rejects_bad_json(tmp_path, capsys):
    assert main(["record-config", "--config-json", "{a", "-o", str(tmp_path / "x.nc")]) == 2
    assert "--config-json: not valid JSON" in capsys.readouterr().err
