"""The trapezoidal (time-symmetric) implicit stepper and the continuous lubrication cutoff."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from test_simulation import base_config

from sheared.kernels.pair_laws import lubrication_taper
from sheared.packing import Packing, read_seed_file, write_seed_file
from sheared.simulation import simulate


def test_lubrication_taper_known_values():
    h_outer, width = 0.2, 0.02
    assert lubrication_taper(0.1, h_outer, width) == 1.0
    assert lubrication_taper(0.19, h_outer, width) == 1.0
    assert lubrication_taper(0.2, h_outer, width) == pytest.approx(0.5, abs=1e-14)
    assert lubrication_taper(0.205, h_outer, width) == pytest.approx(0.5 - 0.5**1.5, abs=1e-14)
    assert lubrication_taper(0.21, h_outer, width) == 0.0
    assert lubrication_taper(0.25, h_outer, width) == 0.0
    # width 0: the plain truncation
    assert lubrication_taper(0.1999, h_outer, 0.0) == 1.0
    assert lubrication_taper(0.2, h_outer, 0.0) == 0.0
    # continuous at both ends of the taper, and centred: it integrates to the jump's h_outer
    assert lubrication_taper(0.19 + 1e-9, h_outer, width) == pytest.approx(1.0, abs=1e-12)
    assert lubrication_taper(0.21 - 1e-9, h_outer, width) == pytest.approx(0.0, abs=1e-12)
    gaps = np.linspace(0.15, 0.25, 100_001)
    area = np.trapezoid([lubrication_taper(h, h_outer, width) for h in gaps], gaps)
    assert area == pytest.approx(h_outer - 0.15, rel=1e-6)


def triple_seed(tmp_path, y_offset=0.0):
    """Three spheres, one pair at gap 2.5e-3, the others beyond or near the cutoff."""
    box = 12.0
    pos = np.array([[5.0, 5.0, 6.0], [6.2, 6.6, 6.1], [4.0, 7.05, 6.3]])
    pos[:, 1] = np.mod(pos[:, 1] + y_offset, box)
    packing = Packing(positions=pos, radii=np.ones(3), box_length=box)
    path = tmp_path / "triple.dat"
    write_seed_file(packing, path)
    return path, packing


def largest_period_displacement(tmp_path, stepper, y_offset=0.0, taper=0.02):
    seed, packing = triple_seed(tmp_path, y_offset)
    samples = 50
    period = 2 * np.pi * 0.1  # units of 1/gdot_ref, gamma0 = 0.1
    config = base_config(
        seed,
        packing,
        protocol="oscillatory",
        gamma0=0.1,
        lubrication_taper=taper,
        length={"periods": 3},
        sampling={"per_period": samples},
        integrator={
            "scheme": "implicit",
            "stepper": stepper,
            "tolerance": 1.0,
            "dt_max": 1.0001 * period / samples,
            "cg_tolerance": 1e-12,
        },
    )
    out = tmp_path / f"{stepper}.nc"
    simulate(config, out)
    with xr.open_dataset(out) as ds:
        frames = ds.positions.values
        assert ds.min_gap.values.min() > 0.0  # contact-free: the exact period map is the identity
        # the corrector iteration is recorded: it ran, and converged at every step
        assert (ds.fp_iterations.values.sum() > 0) == (stepper == "trapezoidal")
        assert ds.fp_unconverged.values.max() == 0.0
    steps = np.diff(frames, axis=0)
    steps -= packing.box_length * np.round(steps / packing.box_length)
    return np.abs(steps).max()


@pytest.mark.parametrize("y_offset", [0.0, -5.0])
def test_trapezoidal_period_map_is_the_identity_in_a_reversible_state(tmp_path, y_offset):
    """Stokes flow without contact or attraction is reversible, so each period must return
    every sphere to where it was. The symmetric stepper does so to round-off at 50 steps per
    period; Heun, at the same steps, leaves an O(dt^2) creep. y_offset = -5 puts the first
    sphere near the sheared face, which it crosses (the affine advection must match the
    Lees-Edwards shift)."""
    trapezoidal = largest_period_displacement(tmp_path, "trapezoidal", y_offset)
    heun = largest_period_displacement(tmp_path, "heun", y_offset)
    assert trapezoidal < 1e-11
    assert heun > 1e-8


CONTACT_RICH = Path(__file__).parent / "fixtures" / "states" / "contact_rich_phi0.4_N100.dat"


def contact_rich_period(tmp_path, stall, contact_steps="iterate"):
    """One period (Sr = 0.1, mu_c = 0.5) from a state with ~5 frictional contacts, at the
    creep-free trapezoidal settings, ``fp_stall_iterations`` = ``stall`` and
    ``fp_contact_steps`` = ``contact_steps``: (eta', extra corrector solves, largest
    unconverged position change)."""
    packing = read_seed_file(CONTACT_RICH)
    samples = 50
    period = 2 * np.pi * 0.05
    config = base_config(
        CONTACT_RICH,
        packing,
        protocol="oscillatory",
        gamma0=0.05,
        Sr=0.1,
        mu_c=0.5,
        lubrication_taper=0.02,
        length={"periods": 1},
        sampling={"per_period": samples},
        integrator={
            "scheme": "implicit",
            "stepper": "trapezoidal",
            "tolerance": 1.0,
            "dt_max": 1.0001 * period / samples,
            "cg_tolerance": 1e-9,
            "fp_stall_iterations": stall,
            "fp_contact_steps": contact_steps,
        },
    )
    out = tmp_path / f"stall{stall}_{contact_steps}.nc"
    simulate(config, out)
    with xr.open_dataset(out) as ds:
        assert ds.n_contacts.values.mean() > 2.0
        sxy = ds.stress.sel(component="xy").values.sum(axis=1)
        eta = 2.0 * np.mean(sxy * np.cos(ds.attrs["omega"] * ds.time.values)) / 0.05
        return eta, int(ds.fp_iterations.values.sum()), float(ds.fp_unconverged.values.max())


def test_stalled_corrector_iteration_stops_early_with_the_same_stress(tmp_path):
    """With frictional contacts the trapezoidal corrector iteration stagnates short of
    fp_tolerance. fp_stall_iterations stops it after 3 solves without progress: far fewer
    solves, and the stress of the period is unchanged (the iterates it skips do not
    converge either). Contact-free steps never stall (the three-sphere test above records
    no unconverged step with the default of 3)."""
    eta_stop, solves_stop, left_stop = contact_rich_period(tmp_path, 3)
    eta_full, solves_full, left_full = contact_rich_period(tmp_path, 0)
    assert left_full > 1e-6  # the stagnation exists without the stop
    assert left_stop > 1e-6
    assert solves_stop < 0.75 * solves_full
    assert eta_stop == pytest.approx(eta_full, rel=1e-3)


def test_heun_contact_steps_make_fewer_corrector_solves_with_the_same_stress(tmp_path):
    """fp_contact_steps: heun leaves a step that starts with a contact at Heun's single
    corrector. In the contact-rich state most steps start touching, so far fewer extra solves
    are made (steps that only end in contact still iterate); the stress of the period is the
    iterated steps' to the accuracy of either second-order step (the iterated ones stall
    short of their fixed point anyway)."""
    eta_heun, solves_heun, _ = contact_rich_period(tmp_path, 3, "heun")
    eta_iter, solves_iter, left_iter = contact_rich_period(tmp_path, 3, "iterate")
    assert left_iter > 1e-6 and solves_iter > 100
    assert solves_heun < 0.2 * solves_iter  # measured 48 against 419
    assert eta_heun == pytest.approx(eta_iter, rel=1e-3)  # measured 2.2e-4


def test_period_recall_round_trip_and_re_imaged_sphere():
    """recall_guess inverts remember_step: the same start gives back the stored end point
    and velocities; a start re-imaged across the sheared face (y - L, x - gamma(t) L) gives
    the image of the end point at t_new, whose flow velocity differs by gdot L."""
    from sheared.kernels import implicit as ki
    from sheared.kernels import protocol as kp

    rng = np.random.default_rng(3)
    n, box = 4, 10.0
    half = 0.5 * box
    shear = kp.shear_vector(True, 0.05, 20.0, 0.0, 3.0, 0.3)
    times = (0.31, 0.3163, 0.0063)
    pos = rng.uniform(0.0, box, (n, 3))
    pos_end = pos + rng.normal(0.0, 1e-3, (n, 3))
    vel_end = rng.normal(0.0, 1.0, (n, 6))
    recall = (np.zeros(2), np.zeros((2, n, 3)), np.zeros((2, n, 6)))
    ki.remember_step(times, pos, pos_end, vel_end, recall, 1, shear, half)
    guess_pos = np.zeros((n, 3))
    guess_vel = np.zeros((n, 6))
    assert not ki.recall_guess(times, pos, recall, 0, shear, half, guess_pos, guess_vel)
    assert ki.recall_guess(times, pos, recall, 1, shear, half, guess_pos, guess_vel)
    np.testing.assert_allclose(guess_pos, pos_end, rtol=0, atol=1e-14)
    np.testing.assert_allclose(guess_vel, vel_end, rtol=0, atol=1e-14)
    # a step of another length is another step
    other = (0.31, 0.3164, 0.0064)
    assert not ki.recall_guess(other, pos, recall, 1, shear, half, guess_pos, guess_vel)

    t, t_new, _ = times
    image = pos.copy()
    image[:, 1] -= box
    image[:, 0] -= kp.box_strain(t, shear) * box
    ki.recall_guess(times, image, recall, 1, shear, half, guess_pos, guess_vel)
    expected = pos_end.copy()
    expected[:, 1] -= box
    expected[:, 0] -= kp.box_strain(t_new, shear) * box
    np.testing.assert_allclose(guess_pos, expected, rtol=0, atol=1e-12)
    np.testing.assert_allclose(
        guess_vel[:, 0], vel_end[:, 0] - kp.shear_rate(t_new, shear) * box, rtol=0, atol=1e-12
    )


def recall_run(tmp_path, recall):
    """Three periods of a contact-free N = 60 packing at Sr = inf, trapezoidal, with or
    without the period recall: (final positions, CG iterations of the last two periods)."""
    config = {
        "protocol": "oscillatory",
        "phi": 0.3,
        "N": 60,
        "seed": 4,
        "gamma0": 0.05,
        "Sr": "inf",
        "progress": False,
        "lubrication_taper": 0.02,
        "initial": {"packing": "random", "min_gap": 0.02},
        "length": {"periods": 3},
        "sampling": {"per_period": 50},
        "integrator": {
            "scheme": "implicit",
            "stepper": "trapezoidal",
            "tolerance": 1.0,
            "dt_max": 1.0001 * 2 * np.pi * 0.05 / 50,
            "cg_tolerance": 1e-9,
            "recall_period": recall,
        },
    }
    out = tmp_path / f"recall_{recall}.nc"
    simulate(config, out)
    with xr.open_dataset(out) as ds:
        assert ds.n_contacts.values.max() == 0
        assert ds.fp_unconverged.values.max() == 0.0
        return ds.final_position.values, int(ds.cg_iterations.values[50:].sum())


def test_period_recall_reaches_the_same_fixed_point_with_fewer_iterations(tmp_path):
    """In an absorbing state each step repeats the same step of the last period, so the
    recall starts its corrector next to the fixed point: the same end state (to within the
    corrector and CG tolerances) for a fraction of the CG iterations."""
    with_recall, cg_recall = recall_run(tmp_path, True)
    without, cg_plain = recall_run(tmp_path, False)
    np.testing.assert_allclose(with_recall, without, rtol=0, atol=1e-8)
    assert cg_recall < 0.2 * cg_plain
