"""Whole runs: dilute limits, free affine motion, two-sphere squeeze, restarts, health errors."""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr
from scipy.integrate import solve_ivp

from sheared.config import ConfigError
from sheared.dimensionless import code_parameters
from sheared.kernels import resistance as kr
from sheared.packing import Packing, write_seed_file
from sheared.simulation import (
    Schedule,
    Setup,
    SimulationError,
    State,
    Stepper,
    checkpoint_path,
    load_run_config,
    simulate,
)


def lattice_seed(tmp_path, box=20.0, per_side=2, name="lattice.dat"):
    grid = (np.arange(per_side) + 0.5) * box / per_side
    pos = np.array([[x, y, z] for x in grid for y in grid for z in grid])
    packing = Packing(positions=pos, radii=np.ones(len(pos)), box_length=box)
    path = tmp_path / name
    write_seed_file(packing, path)
    return path, packing


def base_config(seed_file, packing, **overrides):
    config = {
        "phi": packing.volume_fraction,
        "N": packing.n_particles,
        "initial": {"packing": "file", "file": str(seed_file)},
        "progress": False,
        "integrator": {"scheme": "verlet", "St": 0.01, "dt": 1e-3},
        "Sr": "inf",
    }
    for key, value in overrides.items():
        if isinstance(value, dict):
            config.setdefault(key, {}).update(value)
        else:
            config[key] = value
    return config


def initialised_stepper(config, packing):
    """(Setup, State, Stepper) of a run config, initialised at t = 0 (for kernel tests)."""
    run = load_run_config(config)
    params = code_parameters(run)
    setup = Setup(packing, params, run)
    state = State(packing, setup.capacity)
    stepper = Stepper(setup, state, Schedule(run, params))
    stepper.initialise()
    return setup, state, stepper


def project(ds, contribution=None):
    """eta', eta'' by the rectangle rule over whole periods (samples uniformly spaced)."""
    stress = ds.stress.sel(component="xy")
    stress = (
        stress.sum("contribution")
        if contribution is None
        else stress.sel(contribution=contribution)
    )
    phase = ds.attrs["omega"] * ds.time.values
    eta_p = 2 * np.mean(stress.values * np.cos(phase))
    eta_pp = 2 * np.mean(stress.values * np.sin(phase))
    return eta_p, eta_pp


def test_dilute_oscillatory_limit(tmp_path):
    seed, packing = lattice_seed(tmp_path)
    out = tmp_path / "osc.nc"
    simulate(
        base_config(
            seed,
            packing,
            protocol="oscillatory",
            gamma0=0.05,
            length={"periods": 2},
            sampling={"per_period": 40},
        ),
        out,
    )
    with xr.open_dataset(out) as ds:
        assert ds.n_contacts.max() == 0 and np.isinf(ds.min_gap).all()
        eta_p, eta_pp = project(ds)
        phi = float(ds.attrs["phi"])
        assert eta_p == pytest.approx(1 + 2.5 * phi, abs=1e-12)
        assert abs(eta_pp) < 1e-12
        assert not ds.stress.sel(contribution=["lub", "ctt", "vdw"]).values.any()


def test_dilute_steady_limit_and_exact_affine_motion(tmp_path):
    seed, packing = lattice_seed(tmp_path)
    out = tmp_path / "steady.nc"
    simulate(
        base_config(
            seed, packing, protocol="steady", length={"strain": 0.5}, sampling={"per_strain": 10}
        ),
        out,
    )
    with xr.open_dataset(out) as ds:
        phi = float(ds.attrs["phi"])
        eta = ds.stress.sel(component="xy").sum("contribution") / ds.gamma_dot
        np.testing.assert_allclose(eta, 1 + 2.5 * phi, rtol=0, atol=1e-12)
        box = packing.box_length
        expected = packing.positions.copy()
        expected[:, 0] = (expected[:, 0] + 0.5 * (expected[:, 1] - box / 2)) % box
        np.testing.assert_allclose(ds.final_position.values, expected, atol=1e-10)
        u_inf = ds.final_position.values[:, 1] - box / 2
        np.testing.assert_allclose(ds.final_velocity.values[:, 0], u_inf, atol=1e-10)
        np.testing.assert_allclose(ds.final_velocity.values[:, 1:], 0.0, atol=1e-12)
        np.testing.assert_allclose(ds.final_spin.values[:, 2], -0.5, atol=1e-10)


def test_free_particles_follow_oscillatory_flow_up_to_inertial_lag(tmp_path):
    seed, packing = lattice_seed(tmp_path)
    out = tmp_path / "free.nc"
    st = 1e-3
    simulate(
        base_config(
            seed,
            packing,
            protocol="oscillatory",
            gamma0=0.05,
            length={"periods": 1},
            sampling={"per_period": 16},
            integrator={"scheme": "verlet", "St": st, "dt": 1e-4},
        ),
        out,
    )
    with xr.open_dataset(out) as ds:
        # at t = T the box strain is back to zero: particles are back at their start
        lag = np.abs(ds.final_position.values - packing.positions).max()
        assert lag < 10 * st * 0.05 * packing.box_length


def shear_plane_pair_seed(tmp_path, separation, angle_degrees, name="pair.dat"):
    """Two unit spheres in the shear plane of a 12 a_1 box, centres ``separation`` apart, the
    second at ``angle_degrees`` from the flow axis (90-180: the compressional quadrant)."""
    angle = math.radians(angle_degrees)
    offset = separation * np.array([math.cos(angle), math.sin(angle), 0.0])
    centre = np.full(3, 6.0)
    pos = np.array([centre, centre + offset])
    packing = Packing(positions=pos, radii=np.ones(2), box_length=12.0)
    path = tmp_path / name
    write_seed_file(packing, path)
    return path, packing


def two_sphere_seed(tmp_path, gap0):
    box = 12.0
    pos = np.array([[6.0, 6.0, 4.0], [6.0, 6.0, 6.0 + gap0]])
    packing = Packing(positions=pos, radii=np.ones(2), box_length=box)
    path = tmp_path / "pair.dat"
    write_seed_file(packing, path)
    return path, packing


def test_two_sphere_squeeze_under_attraction_matches_overdamped_rate(tmp_path):
    """Spheres separated along the vorticity axis feel no relative flow; the van der Waals pull
    against drag plus squeeze lubrication gives dh/dt = -2 F_A(h) / (6 pi a + 2 X_A(h))."""
    gap0, eps2, sr = 0.15, 0.01, 0.01
    seed, packing = two_sphere_seed(tmp_path, gap0)
    out = tmp_path / "pair.nc"
    strain = 0.04
    config = base_config(
        seed,
        packing,
        protocol="steady",
        Sr=sr,
        eps2=eps2,
        mu_c=0.0,
        length={"strain": strain},
        sampling={"per_strain": 500},
        integrator={"scheme": "verlet", "St": 1e-4, "dt": 2e-7},
    )
    simulate(config, out)
    hamaker = 12 * math.pi * eps2 / sr

    def rate(_t, h):
        force = hamaker * 1.0 / (12 * (h[0] ** 2 + eps2))
        x_a = kr.r_xa1(1.0) / h[0] + kr.r_xa2(1.0) * math.log(1 / h[0])
        return [-2 * force / (6 * math.pi + 2 * x_a)]

    with xr.open_dataset(out) as ds:
        t = ds.time.values
        expected = solve_ivp(rate, (0, t[-1]), [gap0], t_eval=t, rtol=1e-10, atol=1e-12).y[0]
        got = ds.min_gap.values
        assert got[-1] < 0.6 * gap0, "the pair should approach substantially"
        np.testing.assert_allclose(got[5:], expected[5:], rtol=2e-3)


def small_run(tmp_path, **overrides):
    from sheared.packing import random_packing

    # gaps down to the lubrication cutoff: the restart must carry contacts and their springs
    packing = random_packing(40, 0.35, seed=3, min_gap=1e-3)
    seed = tmp_path / "small.dat"
    write_seed_file(packing, seed)
    config = base_config(
        seed,
        packing,
        protocol="oscillatory",
        gamma0=0.1,
        Sr=5.0,
        length={"periods": 2},
        sampling={"per_period": 20},
        integrator={"scheme": "verlet", "St": 0.05, "dt": 2e-5},
    )
    config.update(overrides)
    return config


def test_restart_gives_identical_arrays(tmp_path):
    config = small_run(tmp_path)
    whole = tmp_path / "whole.nc"
    simulate(config, whole)
    split = tmp_path / "split.nc"
    ckpt = simulate(config, split, stop_after_samples=13)
    assert ckpt == checkpoint_path(split) and ckpt.exists()
    assert not split.exists(), "an interrupted run must not leave a run file"
    simulate(config, split)
    assert not ckpt.exists()
    with xr.open_dataset(whole) as a, xr.open_dataset(split) as b:
        assert a.stress.values.any() and a.n_contacts.values.sum() > 0
        for name in a.data_vars:
            np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)


def test_checkpoint_of_another_config_is_refused(tmp_path):
    config = small_run(tmp_path)
    out = tmp_path / "run.nc"
    simulate(config, out, stop_after_samples=2)
    with pytest.raises(ConfigError, match="different run config"):
        simulate({**config, "Sr": 6.0}, out)


def test_unstable_step_stops_with_step_time_and_pair(tmp_path):
    config = small_run(tmp_path, integrator={"scheme": "verlet", "St": 0.05, "dt": 2e-3})
    with pytest.raises(SimulationError, match=r"particles \d+ and \d+ .* at step \d+ \(t = "):
        simulate(config, tmp_path / "bad.nc")
    assert not (tmp_path / "bad.nc").exists()


def test_run_file_carries_parameters_and_health(tmp_path):
    config = small_run(tmp_path, record={"stroboscopic": True})
    out = tmp_path / "run.nc"
    simulate(config, out)
    with xr.open_dataset(out) as ds:
        for name, var in ds.variables.items():
            assert "units" in var.attrs and "long_name" in var.attrs, name
        assert ds.attrs["protocol"] == "oscillatory"
        assert ds.attrs["hamaker"] == pytest.approx(6 * 1e-5 / 5.0)
        assert ds.positions.shape == (3, 40, 3)
        assert ds.active.shape == (2, 40)
        np.testing.assert_allclose(ds.frame_strain_total, [0.0, 0.4, 0.8], atol=1e-12)
        np.testing.assert_allclose(ds.strain_total[19], 0.4, atol=1e-12)
        assert ds.attrs["completed"] == "true"
        assert (ds.dt > 0).all() and (ds.max_overlap < 0.05).all()
        frames = ds.contact_frame.values
        assert set(np.unique(frames)) <= {1, 2}
        # the schedule is recorded, and the imposed motion is the kernels' own
        assert ds.attrs["samples_per_period"] == 20
        assert ds.attrs["sampling_interval"] == pytest.approx(2 * np.pi * 0.1 / 20, rel=1e-15)
        assert ds.attrs["steps_per_sample"] == int(np.ceil(2 * np.pi * 0.1 / 20 / 2e-5 - 1e-9))
        np.testing.assert_allclose(ds.strain, 0.1 * np.sin(ds.time / 0.1), rtol=0, atol=1e-15)
        assert isinstance(ds.attrs["Sr"], float) and ds.attrs["Sr"] == 5.0


def test_sr_inf_is_a_float_in_the_run_file(tmp_path):
    config = small_run(tmp_path, Sr="inf", length={"periods": 1}, sampling={"per_period": 8})
    out = tmp_path / "inf.nc"
    simulate(config, out)
    with xr.open_dataset(out) as ds:
        assert ds.attrs["Sr"] == math.inf and ds.attrs["hamaker"] == 0.0
        assert ds.attrs["title"].endswith("Sr = inf")


def test_stroboscopic_output_can_be_switched_off(tmp_path):
    config = small_run(tmp_path, record={"stroboscopic": False}, length={"periods": 1})
    out = tmp_path / "run.nc"
    simulate(config, out)
    with xr.open_dataset(out) as ds:
        assert "positions" not in ds and "active" not in ds


def test_run_config_errors_name_the_key():
    with pytest.raises(ConfigError, match="unknown key 'gama0'"):
        load_run_config({"gama0": 0.1})
    with pytest.raises(ConfigError, match=r"key 'integrator\.dt' = -1"):
        load_run_config({"integrator": {"dt": -1}})
    with pytest.raises(ConfigError, match=r"initial\.file"):
        load_run_config({"initial": {"packing": "file"}})


def attracting_pair(tmp_path, periods, integrator):
    """Run config: two spheres 0.02 a_1 apart along the vorticity axis, in oscillation at
    Sr = 0.002, which pulls them shut within a few periods (10 samples per period)."""
    seed, packing = two_sphere_seed(tmp_path, 0.02)
    return base_config(
        seed,
        packing,
        protocol="oscillatory",
        gamma0=0.05,
        Sr=0.002,
        length={"periods": periods},
        sampling={"per_period": 10},
        integrator=integrator,
    )


@pytest.mark.parametrize(
    "integrator",
    [
        {"scheme": "implicit"},
        {"scheme": "verlet", "St": 1e-3, "dt": 5e-7},
    ],
    ids=["implicit", "verlet"],
)
def test_closest_gap_per_period_is_the_smallest_gap_the_pair_reached(tmp_path, integrator):
    """Two spheres along the vorticity axis, pulled shut by the attraction over a few periods:
    each period's closest_gap of both spheres is the smallest min_gap of that period's samples,
    active is closest_gap < 0, and the pair does close (so the record is not vacuous)."""
    out = tmp_path / "pair.nc"
    simulate(attracting_pair(tmp_path, 4, integrator), out)
    with xr.open_dataset(out) as ds:
        per_sample = ds.min_gap.values.reshape(4, 10).min(axis=1)
        closest = ds.closest_gap.values
        assert closest.shape == (4, 2)
        np.testing.assert_array_equal(closest[:, 0], closest[:, 1])
        np.testing.assert_allclose(closest[:, 0], per_sample, rtol=1e-6)
        np.testing.assert_array_equal(ds.active.values, (closest < 0).astype(np.int8))
        assert closest[0, 0] > 0 > closest[-1, 0], closest[:, 0]


def test_verlet_step_beyond_the_squeeze_limit_stops_the_run_naming_the_pair(tmp_path):
    """At St = 1e-3 the limit is dt <= 2 m_red / (X_A(h_inner) + 3 pi a) = 8.8e-7: at
    dt = 2e-6 an attracting pair stalls near h = 0.0022 instead of closing (the squeeze velocity
    the forces see reverses every step), so the run must stop when the pair gets there; at
    5e-7 the same pair closes (the closest-gap test above)."""
    from sheared.dimensionless import largest_verlet_step, verlet_unstable_gap

    config = attracting_pair(tmp_path, 2, {"scheme": "verlet", "St": 1e-3, "dt": 2e-6})
    params = code_parameters(load_run_config(config))
    assert largest_verlet_step(1.0, params) == pytest.approx(8.816e-7, rel=1e-3)
    assert verlet_unstable_gap(1.0, params, 2e-6) == pytest.approx(0.002288, rel=1e-3)
    assert verlet_unstable_gap(1.0, params, 5e-7) == -math.inf
    with pytest.raises(SimulationError, match=r"particles 0 and 1 came within h = 0\.0022"):
        simulate(config, tmp_path / "pair.nc")
    assert not (tmp_path / "pair.nc").exists()
