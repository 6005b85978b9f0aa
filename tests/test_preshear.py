"""Pre-shear (initial.pre_shear_strain): steady shear at the same Hamaker constant first."""

from __future__ import annotations

import math

import pytest
import xarray as xr
from test_simulation import base_config

from sheared.config import ConfigError
from sheared.dimensionless import code_parameters
from sheared.packing import random_packing, write_seed_file
from sheared.preshear import pre_shear_config
from sheared.simulation import load_run_config, simulate


def oscillatory_config(tmp_path, **initial):
    packing = random_packing(50, 0.4, seed=3)
    seed = tmp_path / "p.dat"
    write_seed_file(packing, seed)
    return base_config(
        seed,
        packing,
        protocol="oscillatory",
        gamma0=0.05,
        Sr=1.0,
        length={"periods": 1},
        sampling={"per_period": 20},
        integrator={"scheme": "implicit"},
        initial=initial,
    )


def test_pre_shear_keeps_the_hamaker_constant(tmp_path):
    """Steady at gdot = gamma0 omega: Sr_ss = 2 pi Sr_os gives the same A in mu a^3 gamma0 omega."""
    config = load_run_config(oscillatory_config(tmp_path, pre_shear_strain=3))
    steady = load_run_config(pre_shear_config(config))
    assert steady["protocol"] == "steady" and steady["length"]["strain"] == 3.0
    assert steady["Sr"] == pytest.approx(2 * math.pi)
    assert code_parameters(steady).hamaker == pytest.approx(code_parameters(config).hamaker)
    assert steady["initial"]["pre_shear_strain"] == 0


def test_an_inertial_pre_shear_keeps_its_solver_tolerance(tmp_path):
    """The steady stage takes the default step control, but implicit_inertial's CG tolerance
    is part of the scheme's verified accuracy: the schema default (1e-5) would warn."""
    config = oscillatory_config(tmp_path, pre_shear_strain=1)
    config["integrator"] = {"scheme": "implicit_inertial", "St": 0.005, "cg_tolerance": 1e-8}
    steady = pre_shear_config(load_run_config(config))
    assert steady["integrator"]["cg_tolerance"] == 1e-8
    assert "dt_max" not in steady["integrator"]
    overdamped = pre_shear_config(load_run_config(oscillatory_config(tmp_path, pre_shear_strain=1)))
    assert "cg_tolerance" not in overdamped["integrator"]


def test_oscillation_starts_from_the_pre_sheared_state_and_reuses_it(tmp_path):
    config = oscillatory_config(tmp_path, pre_shear_strain=2)
    simulate(config, tmp_path / "run.nc")
    pre = tmp_path / "run.nc.preshear.nc"
    with xr.open_dataset(pre) as steady, xr.open_dataset(tmp_path / "run.nc") as run:
        assert steady.attrs["protocol"] == "steady"
        assert float(steady.strain_total.values[-1]) == pytest.approx(2.0)
        # the first stroboscopic frame of the oscillation is the steady run's end
        assert (run.positions.values[0] == steady.final_position.values).all()
        first = run.positions.values[0].copy()
    stamp = pre.stat().st_mtime_ns
    simulate(config, tmp_path / "run.nc")
    assert pre.stat().st_mtime_ns == stamp, "the pre-shear must be reused, not rerun"
    # a fresh packing is a different start
    simulate(oscillatory_config(tmp_path), tmp_path / "fresh.nc")
    with xr.open_dataset(tmp_path / "fresh.nc") as fresh:
        assert (fresh.positions.values[0] != first).any()


def test_pre_shear_of_a_steady_run_is_refused(tmp_path):
    config = oscillatory_config(tmp_path, pre_shear_strain=1)
    config["protocol"] = "steady"
    with pytest.raises(ConfigError, match="pre_shear_strain applies to oscillatory runs only"):
        simulate(config, tmp_path / "bad.nc")
