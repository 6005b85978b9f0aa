"""The command-line entry point."""

from __future__ import annotations

import os
import signal
import subprocess
import sys

import pytest
import xarray as xr

from sheared import __version__
from sheared.cli import main
from sheared.config import ConfigError, flatten_settings, unflatten_settings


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


NESTED = {
    "results_dir": "results",
    "run_defaults": {"N": 500, "eps2": 1e-5, "integrator": {"scheme": "implicit"}},
    "sweeps": {"oscillatory": {"Sr": [0.1, 1000.0]}, "steady": {}},
    "flag": True,
}


def test_settings_round_trip_and_name_their_keys():
    settings = flatten_settings(NESTED)
    assert 'run_defaults.integrator.scheme="implicit"' in settings
    assert "sweeps.oscillatory.Sr=[0.1,1000.0]" in settings
    assert "sweeps.steady={}" in settings
    assert settings == sorted(settings)
    assert unflatten_settings(settings) == NESTED


@pytest.mark.parametrize(
    ("settings", "message"),
    [
        (["a"], "is not KEY=JSON"),
        (["a={x"], "a: not valid JSON"),
        (["a=1", "a.b=2"], "is both a value and a section"),
        (["a=1", "a=2"], "a given twice"),
    ],
)
def test_bad_settings_are_named(settings, message):
    with pytest.raises(ConfigError, match=message):
        unflatten_settings(settings)


def test_record_config_from_settings_hashes_like_the_config(tmp_path):
    from sheared.provenance import config_sha256

    out = tmp_path / "config.nc"
    argv = ["record-config", "--settings", *flatten_settings(NESTED), "-o", str(out)]
    assert main(argv) == 0
    with xr.open_dataset(out) as ds:
        assert ds.attrs["config_sha256"] == config_sha256(NESTED)


def test_closed_pipe_ends_quietly_like_a_unix_tool(repo_root):
    """`sheared check-config config.yaml | head`: no BrokenPipeError traceback, exit 141."""
    read_end, write_end = os.pipe()
    os.close(read_end)  # the reader has gone, as `head` has after its lines
    try:
        result = subprocess.run(
            [sys.executable, "-m", "sheared", "check-config", "config.yaml"],
            cwd=repo_root,
            stdout=write_end,
            stderr=subprocess.PIPE,
            text=True,
            timeout=120,
        )
    finally:
        os.close(write_end)
    assert "Traceback" not in result.stderr and "BrokenPipe" not in result.stderr, result.stderr
    assert result.returncode == 128 + signal.SIGPIPE


def test_simulate_help_names_the_default_scheme(capsys):
    with pytest.raises(SystemExit):
        main(["simulate", "--help"])
    out = " ".join(capsys.readouterr().out.split())
    assert "default integrator.scheme is 'implicit'" in out


@pytest.mark.parametrize(
    "override", [None, "workflow/configs/ci.yaml", "workflow/configs/paper.yaml"]
)
def test_shipped_configs_round_trip_through_settings(repo_root, override):
    """record_config rebuilds the workflow config from its settings: the hash must not move."""
    from sheared.config import load_schema, load_yaml, merge_configs, validate

    config = load_yaml(repo_root / "config.yaml")
    if override:
        config = merge_configs(config, load_yaml(repo_root / override))
    resolved = validate(config, load_schema(repo_root / "workflow/schemas/config.schema.yaml"))
    assert unflatten_settings(flatten_settings(resolved)) == resolved
