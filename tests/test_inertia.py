"""The implicit-inertia scheme (integrator.scheme = implicit_inertial): relaxation of a free
sphere, an inertial squeeze against the reference integrator, the energy balance, its St
range."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
import xarray as xr
from test_integrators import free_sphere_error, n100_config, observed_order
from test_simulation import (
    base_config,
    initialised_stepper,
    lattice_seed,
    shear_plane_pair_seed,
    two_sphere_seed,
)

from sheared.config import ConfigError, ConfigWarning
from sheared.kernels import forces as kf
from sheared.simulation import simulate


def kicked_lattice(tmp_path, st, dt, per_strain):
    """Eight spheres 10 a_1 apart in steady shear, each kicked off the flow at t = 0 by a
    velocity 0.1 along the gradient and a spin 0.1 about the flow direction."""
    seed, packing = lattice_seed(tmp_path)
    config = base_config(
        seed,
        packing,
        protocol="steady",
        length={"strain": 0.2},
        sampling={"per_strain": per_strain},
        # a tight solve: the kicked velocities decay far below the affine ones
        integrator={
            "scheme": "implicit_inertial", "St": st, "dt_max": dt, "tolerance": 1.0,
            "cg_tolerance": 1e-12,
        },
    )  # fmt: skip
    setup, state, stepper = initialised_stepper(config, packing)
    state.vel6[:, 1] += 0.1
    state.vel6[:, 3] += 0.1
    # equal steps from the start, for backward Euler's closed form (no start-up ramp)
    state.dt_next[0] = dt
    return setup, state, stepper


def relaxation_errors(tmp_path, st, dt):
    """Over three relaxation times (tau = 2 St / 9 for translation, tau_r = St / 15 for
    rotation, a = 1): the largest relative errors of the kicked gradient velocity and spin
    against 0.1 exp(-t / tau), of the y displacement against 0.1 tau (1 - exp(-t / tau)), and
    of both velocities against backward Euler's closed form 0.1 (1 + dt / tau)^-n."""
    tau, tau_r = 2 * st / 9, st / 15
    per_strain = round(1 / (tau / 4))
    _setup, state, stepper = kicked_lattice(tmp_path, st, dt, per_strain)
    y0 = state.pos[:, 1].copy()
    errors = [0.0, 0.0, 0.0, 0.0]
    steps = 0
    for k in range(1, 13):
        steps += stepper.advance(k, kf.new_diagnostics())[0]
        t = k / per_strain
        step = t / steps
        v, w = state.vel6[:, 1], state.vel6[:, 3]
        errors[0] = max(errors[0], np.abs(v / (0.1 * math.exp(-t / tau)) - 1).max())
        errors[1] = max(errors[1], np.abs(w / (0.1 * math.exp(-t / tau_r)) - 1).max())
        exact = 0.1 * tau * (1 - math.exp(-t / tau))
        errors[2] = max(errors[2], np.abs((state.pos[:, 1] - y0) / exact - 1).max())
        closed_v = 0.1 * (1 + step / tau) ** -steps
        closed_w = 0.1 * (1 + step / tau_r) ** -steps
        errors[3] = max(errors[3], np.abs(v / closed_v - 1).max(), np.abs(w / closed_w - 1).max())
    return errors


def test_isolated_sphere_relaxes_to_the_flow_exponentially(tmp_path):
    """Backward-Euler velocities: exactly BE's closed form (which checks the mass, the moment
    of inertia and both drags), converging to the exponential at first order in dt / tau;
    the displacement within 1.5% at dt = tau / 40 (BE's own error there: 3.8% in the
    velocity at t = 3 tau, exp(3 dt / 2 tau) - 1)."""
    st = 0.05
    tau = 2 * st / 9
    steps = [tau / 10, tau / 20, tau / 40]
    errors = [relaxation_errors(tmp_path, st, dt) for dt in steps]
    for e in errors:
        assert e[3] < 1e-8, e
    for quantity in range(3):
        series = [e[quantity] for e in errors]
        assert observed_order(steps, series) == pytest.approx(1.0, abs=0.15), series
    assert errors[-1][0] < 0.04 and errors[-1][2] < 0.015, errors


def test_steps_far_beyond_the_relaxation_time_stay_stable(tmp_path):
    """L-stability: at dt = 20 tau the kicked velocity decays monotonically, without the sign
    flips of a merely A-stable (trapezoidal) velocity update."""
    st = 0.05
    tau = 2 * st / 9
    _setup, state, stepper = kicked_lattice(tmp_path, st, 20 * tau, round(1 / (20 * tau)))
    previous = 0.1
    for k in range(1, 6):
        stepper.advance(k, kf.new_diagnostics())
        v = state.vel6[:, 1]
        assert np.all(v > 0) and np.all(v < previous)
        previous = v.max()


def test_oscillatory_lag_of_free_spheres_converges_at_first_order(tmp_path):
    """Free spheres lagging an oscillatory flow (exact solution of m dv/dt = -6 pi a (v - U)):
    the period-end error falls at first order in dt and is below pi / (steps per period) of
    the lag amplitude tau * gamma0 * omega * |y - L/2|."""
    seed, packing = lattice_seed(tmp_path)
    st, gamma0 = 0.2, 0.05
    box, period, tau = packing.box_length, 2 * math.pi * gamma0, 2 / 9 * st
    amplitude = tau * np.abs(packing.positions[:, 1] - box / 2).max()
    steps, errors = [], []
    for per_period in (50, 100, 200):
        dt = period / per_period * (1 + 1e-7)
        integrator = {"scheme": "implicit_inertial", "St": st, "dt_max": dt, "tolerance": 1}
        errors.append(free_sphere_error(tmp_path, seed, packing, integrator, st, gamma0))
        steps.append(dt)
        assert errors[-1] < math.pi / per_period * amplitude, (per_period, errors[-1])
    assert observed_order(steps, errors) == pytest.approx(1.0, abs=0.15)


def squeeze_gap(tmp_path, integrator):
    """Gap history of two spheres pulled together along the vorticity axis by van der Waals
    attraction, starting from rest relative to each other."""
    seed, packing = two_sphere_seed(tmp_path, 0.15)
    config = base_config(
        seed,
        packing,
        protocol="steady",
        Sr=0.01,
        eps2=0.01,
        mu_c=0.0,
        length={"strain": 0.04},
        sampling={"per_strain": 500},
        integrator=integrator,
    )
    simulate(config, tmp_path / "pair.nc")
    with xr.open_dataset(tmp_path / "pair.nc") as ds:
        return ds.min_gap.values


def test_inertial_squeeze_follows_the_reference_integrator(tmp_path):
    """St = 0.05 (tau = 0.011, a quarter of the run): the implicit-inertia gap history agrees
    with a fine Verlet solution to a small fraction of how far the overdamped one is off."""
    st = 0.05
    reference = squeeze_gap(tmp_path, {"scheme": "verlet", "St": st, "dt": 2e-6})
    overdamped = squeeze_gap(tmp_path, {"scheme": "implicit", "tolerance": 1.0, "dt_max": 1e-4})
    inertial = squeeze_gap(
        tmp_path,
        {"scheme": "implicit_inertial", "St": st, "tolerance": 1.0, "dt_max": 1e-4},
    )
    inertia_effect = np.abs(overdamped - reference).max()
    assert inertia_effect > 1e-3, "the case must be inertial enough to tell the schemes apart"
    assert np.abs(inertial - reference).max() < 0.03 * inertia_effect


def test_energy_balance_with_inertia(tmp_path):
    """N = 100 with contacts, friction and attraction, one period: the balance, kinetic energy
    and inertial work included, closes to 1% per window."""
    config = n100_config(
        tmp_path, "implicit_inertial", St=0.005, tolerance=1.0, dt_max=2 * math.pi * 0.05 / 200
    )
    simulate(config, tmp_path / "inertial.nc")
    with xr.open_dataset(tmp_path / "inertial.nc") as ds:
        assert ds.n_contacts.max() > 0
        assert ds.attrs["integrator"] == "implicit_inertial" and ds.attrs["St"] == 0.005
        kinetic = ds.energy_stored.sel(store="kinetic").values
        assert kinetic.max() > 0
        assert np.abs(ds.energy_inertial.values).max() > 0
        assert np.abs(ds.energy_imbalance.values).max() < 0.01


def test_stokes_number_beyond_the_range_is_refused(tmp_path):
    """With springs 100 times the default, St = 0.5 lets touching spheres bounce (damping
    ratio 0.16 < 1, range St <= 0.013): the run is refused, naming St; St = 0.005 runs."""
    seed, packing = two_sphere_seed(tmp_path, 0.15)
    base = base_config(seed, packing, length={"strain": 0.01}, stiffness=1.06e7)
    base["integrator"] = {"scheme": "implicit_inertial", "St": 0.005}
    # the authors' jump at the lubrication cutoff is accepted, with a warning
    with pytest.warns(ConfigWarning, match="lubrication_taper = 0"):
        simulate(base, tmp_path / "accepted.nc")
    config = {**base, "integrator": {"scheme": "implicit_inertial", "St": 0.5}}
    with pytest.raises(ConfigError, match=r"integrator.St = 0.5 .*bounce"):
        simulate(config, tmp_path / "refused.nc")


def test_a_cg_tolerance_looser_than_the_measured_one_warns(tmp_path):
    """implicit_inertial was measured against Verlet at cg_tolerance <= 1e-6: the schema's
    default (1e-5, chosen for the overdamped scheme) warns, 1e-6 does not."""
    seed, packing = two_sphere_seed(tmp_path, 0.15)
    base = base_config(seed, packing, length={"strain": 0.01}, lubrication_taper=0.02)
    base["integrator"] = {"scheme": "implicit_inertial", "St": 0.005}
    with pytest.warns(ConfigWarning, match=r"cg_tolerance = 1e-05.*set cg_tolerance: 1e-06"):
        simulate(base, tmp_path / "default.nc")
    base["integrator"]["cg_tolerance"] = 1e-6
    with warnings.catch_warnings():
        warnings.simplefilter("error", ConfigWarning)
        simulate(base, tmp_path / "measured.nc")


def startup_gaps(tmp_path, integrator, ramp=True, samples=10):
    """Gaps of two spheres at gap 0.01 on the compressional axis of steady shear (no
    attraction, no contact reached), over ``samples`` samples 0.001 strain apart; the run
    starts at the affine velocities. ``ramp=False`` takes the first step at dt_max."""
    seed, packing = shear_plane_pair_seed(tmp_path, 2.01, 135, "startup.dat")
    config = base_config(
        seed,
        packing,
        protocol="steady",
        mu_c=0.0,
        lubrication_taper=0.02,
        length={"strain": samples * 0.001},
        sampling={"per_strain": 1000},
        integrator=integrator,
    )
    _setup, state, stepper = initialised_stepper(config, packing)
    if not ramp:
        state.dt_next[0] = integrator["dt_max"]
    gaps = []
    for k in range(1, samples + 1):
        stepper.advance(k, kf.new_diagnostics())
        gaps.append(np.linalg.norm(state.pos[1] - state.pos[0]) - 2.0)
    return np.array(gaps)


def test_start_from_the_affine_velocities_is_resolved(tmp_path):
    """The affine start is off the slow manifold: the squeeze velocity of a close pair relaxes
    within m_red / X_A (~1e-5 here), far below the step. Starting at dt_max, the trapezoid moves
    the pair by dt / 2 times that velocity jump, most of the gap change of the first samples;
    the start-up ramp (inertia.STEP_GROWTH) follows a fine Verlet solution 60 times closer
    (measured: 4.1e-6 against 2.5e-4)."""
    st = 0.005
    reference = startup_gaps(tmp_path, {"scheme": "verlet", "St": st, "dt": 1e-6})
    inertial = {"scheme": "implicit_inertial", "St": st, "tolerance": 1.0, "dt_max": 5e-4}
    ramped = startup_gaps(tmp_path, inertial)
    unramped = startup_gaps(tmp_path, inertial, ramp=False)
    closing = 0.01 - reference[-1]
    assert closing > 0, reference
    error_ramped = np.abs(ramped - reference).max()
    error_unramped = np.abs(unramped - reference).max()
    # the first step's trapezoid error: dt / 2 times the affine squeeze velocity (~1)
    assert error_unramped > 0.5 * 0.5 * 5e-4 * 0.5, (error_unramped, closing)
    assert error_ramped < 0.05 * error_unramped, (error_ramped, error_unramped)


def test_start_up_ramp_ends_on_dt_max_steps(tmp_path):
    """The run's first step is the squeeze time; the step target grows 1.25-fold per step up
    to dt_max, after which each 0.01-strain sample takes exactly one dt_max step (a ramp that
    grew the step instead of the target would stall: the equal cut of what is left of a
    sample rounds a 1.25-fold longer step back down)."""
    seed, packing = lattice_seed(tmp_path)
    config = base_config(
        seed,
        packing,
        protocol="steady",
        lubrication_taper=0.02,
        length={"strain": 0.2},
        sampling={"per_strain": 100},
        integrator={"scheme": "implicit_inertial", "St": 0.005, "dt_max": 0.01, "tolerance": 1},
    )
    setup, state, stepper = initialised_stepper(config, packing)
    assert setup.startup_dt == pytest.approx(2.2e-6, rel=0.01)
    assert state.dt_next[0] == setup.startup_dt
    counts = [stepper.advance(k, kf.new_diagnostics())[0] for k in range(1, 21)]
    # log(0.01 / 2.2e-6) / log(1.25) = 38 growing steps, spread over the first samples
    assert 30 < sum(counts[:10]) - 10 < 50, counts
    assert counts[10:] == [1] * 10, counts
