"""Energy balance: power input = dissipation + rate of change of stored energy.

docs/energy_balance.md derives the identity; these tests check it on known answers (two spheres)
and on short many-body runs, and show that the recorded check fails where the integration does.
"""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr
from forcefield import ForceField
from test_simulation import base_config, initialised_stepper, shear_plane_pair_seed

from sheared.config import ConfigError
from sheared.kernels import forces as kf
from sheared.kernels import implicit as ki
from sheared.kernels import pair_laws as law
from sheared.kernels import protocol as kp
from sheared.kernels.lees_edwards import pair_vector
from sheared.kernels.neighbours import build_pair_list
from sheared.kernels.sampling import sample_state
from sheared.kernels.stage import stage_power
from sheared.packing import Packing, write_seed_file
from sheared.runfile import energy_imbalance
from sheared.simulation import SimulationError, simulate


def drag_of(pos, vel, spin, radius, box, gdot):
    """One-body drag force and torque and its dissipation (model.md §2)."""
    rel = vel.copy()
    rel[:, 0] -= gdot * (pos[:, 1] - 0.5 * box)
    rot = spin.copy()
    rot[:, 2] += 0.5 * gdot
    a = radius[:, None]
    dissipation = float(np.sum(6 * np.pi * a * rel**2) + np.sum(8 * np.pi * a**3 * rot**2))
    return -6 * np.pi * a * rel, -8 * np.pi * a**3 * rot, dissipation


def lubrication_of(table, species, radius, gap, n, du, w_i, w_j, h_inner=1e-3):
    """Lubrication force on i and torques on i and j of one pair (the force law itself)."""
    res = np.empty(7)
    law.lubrication_scalars(table[species[0], species[1]], gap, h_inner, res)
    out = np.empty(9)
    law.lubrication_action(res, n[0], n[1], n[2], np.asarray(du, float), w_i, w_j, out)
    return out[:3], out[3:6], out[6:]


def pair_power(f, t_i, t_j, du, w_i, w_j):
    """F . du + T_i . w_i + T_j . w_j: the rate of work of a pair's forces on the spheres."""
    return float(f @ du + t_i @ w_i + t_j @ w_j)


def test_force_kernel_powers_match_pair_sums():
    """compute_forces' powers, formed from per-sphere sums, equal the pair-by-pair expressions
    for an overlapping frictional, attracting, unequal pair across the sheared faces."""
    box, gdot = 12.0, 0.8
    shift, u_shift = 3.1, gdot * box
    a = np.array([1.0, 1.4])
    rng = np.random.default_rng(3)
    n = np.array([0.5, -0.8, 0.33])
    n /= np.linalg.norm(n)
    r = (a.sum() - 0.004) * n  # overlap 0.004: contact, friction, lubrication, attraction
    pos_i = np.array([4.0, 0.6, 5.0])
    pos_j = pos_i + r + np.array([shift, box, 0.0])  # j's image below the box is the partner
    pos_j[0] %= box
    field = ForceField(
        [pos_i, pos_j], a, box, hamaker=3e-4, shift=shift, u_shift=u_shift, k_n=2e3, k_t=600.0
    )
    dx, dy, dz, image = pair_vector(field.pos, 0, 1, box, shift)
    assert image == -1
    np.testing.assert_allclose([dx, dy, dz], r, atol=1e-12)
    vel = rng.normal(size=(2, 3))
    spin = rng.normal(size=(2, 3))
    field.evaluate(vel, spin, gdot=gdot, dt=1e-3)  # the contact starts, unstretched
    field.evaluate(vel, spin, gdot=gdot, dt=1e-3)  # now with a tangential spring
    force, torque, _, _ = field.evaluate(vel, spin, gdot=gdot, dt=1e-3)
    rates = field.energy[kf.E_RATE : kf.E_RATE + kf.N_POWERS]
    f_s, t_s, d_drag = drag_of(field.pos, vel, spin, a, box, gdot)
    f = force[0] - f_s[0]
    t_i, t_j = torque[0] - t_s[0], torque[1] - t_s[1]
    du = vel[0] - vel[1] - image * u_shift * np.array([1.0, 0.0, 0.0])
    p_in = gdot * (f[0] * r[1] + 0.5 * (t_i[2] + t_j[2]))
    total = pair_power(f, t_i, t_j, du, spin[0], spin[1])
    f_l, t_li, t_lj = lubrication_of(field.table, field.species, a, -0.004, n, du, spin[0], spin[1])
    d_lub = -pair_power(f_l, t_li, t_lj, du, spin[0], spin[1])
    abar = 2 * a[0] * a[1] / a.sum()
    w_vdw = -3e-4 * abar / (12 * (0.004**2 + 1e-5)) * float(du @ n)
    scale = abs(total) + abs(p_in)
    assert d_lub > 0
    assert rates[kf.E_INPUT] == pytest.approx(p_in, abs=1e-10 * scale)
    assert rates[kf.E_DRAG] == pytest.approx(d_drag, rel=1e-12)
    assert rates[kf.E_LUB] == pytest.approx(d_lub, abs=1e-10 * scale)
    assert rates[kf.E_VDW] == pytest.approx(w_vdw, rel=1e-10)
    assert rates[kf.E_CONTACT] == pytest.approx(-total - d_lub - w_vdw, abs=1e-10 * scale)


def pair_run(tmp_path, a_j, across_faces, *, t=0.3):
    """A solved overdamped two-sphere state at time t of steady shear (lubrication only)."""
    box = 10.0
    gap = 0.03  # lubrication only: no contact, no attraction
    n = np.array([0.6, 0.75, 0.28]) if not across_faces else np.array([-0.55, -0.8, 0.24])
    n /= np.linalg.norm(n)
    r = (1.0 + a_j + gap) * n
    pos_i = np.array([5.0, 5.0, 5.0]) if not across_faces else np.array([5.0, 0.7, 5.0])
    shift = (t * box) % box  # steady shear: x_sh = gdot L t mod L
    pos_j = pos_i + r
    if across_faces:
        pos_j += np.array([shift, box, 0.0])
    pos_j[0] %= box
    packing = Packing(
        positions=np.array([pos_i, pos_j]), radii=np.array([1.0, a_j]), box_length=box
    )
    seed = tmp_path / "pair.dat"
    write_seed_file(packing, seed)
    config = base_config(
        seed,
        packing,
        protocol="steady",
        mu_c=0.0,
        integrator={"scheme": "implicit", "cg_tolerance": 1e-13},
    )
    setup, state, stepper = initialised_stepper(config, packing)
    shift_t, u_shift = kp.lees_edwards_shift(t, box, setup.shear)
    assert shift_t == pytest.approx(shift)
    state.n_pairs[0] = build_pair_list(
        state.pos, box, shift_t, setup.shear[kp.S_R_LIST], state.pairs[0], state.pairs[1]
    )
    stress = np.zeros((4, 6))
    diag = kf.new_diagnostics()
    status = sample_state(
        t,
        state.pos,
        state.vel6,
        setup.model,
        setup.shear,
        setup.control,
        stepper.plist,
        stepper.solver,
        stepper.tally(diag),
        stress,
        stepper.heun[ki.H_NO_OVERRIDE],
    )
    assert status == kf.STATUS_OK
    gdot = kp.shear_rate(t, setup.shear)
    rates = np.zeros(kf.N_POWERS)
    stage_power(
        state.pos,
        state.vel6,
        setup.model,
        gdot,
        state.pairs,
        stepper.solver,
        rates,
        np.zeros((setup.capacity, 3)),
        0,
    )
    dx, dy, dz, image = pair_vector(state.pos, 0, 1, box, shift_t)
    assert image == (-1 if across_faces else 0)
    r = np.array([dx, dy, dz])
    return setup, state, stress, rates, gdot, r, image, u_shift


@pytest.mark.parametrize(
    "a_j,across", [(1.0, False), (1.4, True)], ids=["equal-interior", "unequal-across-faces"]
)
def test_overdamped_pair_power_input_equals_dissipation(tmp_path, a_j, across):
    """Force- and torque-free spheres: the work of the flow on the pair, gdot [F_x r_y +
    (T_i + T_j)_z / 2], equals the drag plus the lubrication dissipation (to solver precision);
    and relates to the recorded (symmetrised) lubrication stress through the pair's
    angular-momentum defect (T_i + T_j - r x F)_z / 2."""
    setup, state, stress, rates, gdot, r, image, u_shift = pair_run(tmp_path, a_j, across)
    u, w = state.vel6[:, :3], state.vel6[:, 3:]
    _, _, d_drag = drag_of(state.pos, u, w, setup.radius, setup.box, gdot)
    du = u[0] - u[1] - image * u_shift * np.array([1.0, 0.0, 0.0])
    n = r / np.linalg.norm(r)
    gap = np.linalg.norm(r) - setup.radius.sum()
    f, t_i, t_j = lubrication_of(
        setup.lub_table, setup.species, setup.radius, gap, n, du, w[0], w[1]
    )
    d_lub = -pair_power(f, t_i, t_j, du, w[0], w[1])
    p_in = gdot * (f[0] * r[1] + 0.5 * (t_i[2] + t_j[2]))
    assert d_drag > 0 and d_lub > 0
    assert p_in == pytest.approx(d_drag + d_lub, rel=1e-8)
    # the kernel's own powers
    assert rates[kf.E_INPUT] == pytest.approx(p_in, rel=1e-8)
    assert rates[kf.E_DRAG] == pytest.approx(d_drag, rel=1e-10)
    assert rates[kf.E_LUB] == pytest.approx(d_lub, abs=1e-8 * p_in)
    # relation to the recorded stress: V Sigma^lub_xy is the symmetrised stresslet
    defect = t_i + t_j - np.cross(r, f)
    assert stress[kf.C_LUB, 3] == pytest.approx(0.5 * (f[0] * r[1] + f[1] * r[0]), rel=1e-10)
    assert p_in == pytest.approx(gdot * (stress[kf.C_LUB, 3] + 0.5 * defect[2]), rel=1e-10)


def collision(tmp_path, integrator, mu_c=0.0):
    """Two spheres brought into contact by steady shear (no lubrication, no attraction)."""
    # j above-left of i: the compressional quadrant
    seed, packing = shear_plane_pair_seed(tmp_path, 2.05, 160, "collision.dat")
    config = base_config(
        seed,
        packing,
        protocol="steady",
        mu_c=mu_c,
        stiffness=100.0,
        interactions={"lubrication": False},
        length={"strain": 3.0},
        sampling={"per_strain": 50},
        integrator=integrator,
    )
    out = tmp_path / "collision.nc"
    simulate(config, out)
    ds = xr.load_dataset(out)
    springs = ds.energy_stored.sel(store=["spring_normal", "spring_tangential"]).sum("store")
    stored = ds.energy_stored.sum("store") - ds.energy_stored_initial.sum("store")
    residual = (
        ds.energy_input - ds.energy_dissipated.sum("dissipation") - stored - ds.energy_inertial
    )
    return ds, springs.values, residual.values


@pytest.mark.parametrize("mu_c", [0.0, 0.5], ids=["frictionless", "frictional"])
def test_spring_contact_work_is_stored_energy_overdamped(tmp_path, mu_c):
    """int P dt - int D dt = Delta E_spring: exactly in the instantaneous balance, to first
    order in the step for the backward-Euler springs of the implicit scheme."""
    errors = []
    for tol in (0.02, 0.004):
        integrator = {"scheme": "implicit", "tolerance": tol, "dt_max": 0.01, "cg_tolerance": 1e-10}
        ds, springs, residual = collision(tmp_path, integrator, mu_c)
        peak = int(np.argmax(springs))
        assert springs[peak] > 0.02 and float(ds.max_overlap.max()) > 0.004
        # the work absorbed by the contact is what the flow put in less what the drag took
        absorbed = float(ds.energy_absorbed.sel(absorber="contact")[peak])
        w_minus_drag = float(
            ds.energy_input[peak] - ds.energy_dissipated.sel(dissipation="drag")[peak]
        )
        assert absorbed == pytest.approx(w_minus_drag, rel=1e-9)
        errors.append(abs(residual[peak]) / springs[peak])
    if mu_c > 0:
        assert float(ds.energy_dissipated.sel(dissipation="friction")[-1]) > 0.1
    assert errors[1] < 3e-3
    assert 2.5 < errors[0] / errors[1] < 10  # first order: 5x finer steps, ~5x smaller error


@pytest.mark.parametrize("mu_c", [0.0, 0.5], ids=["frictionless", "frictional"])
def test_spring_contact_balance_with_inertia(tmp_path, mu_c):
    """The inertial scheme: input = dissipation + Delta(springs + kinetic) + inertial work."""
    ds, springs, residual = collision(tmp_path, {"scheme": "verlet", "St": 0.01, "dt": 2e-5}, mu_c)
    assert springs.max() > 0.02
    assert float(ds.energy_stored.sel(store="kinetic").max()) > 1e-3
    assert np.abs(residual).max() < 1e-2 * springs.max()


def many_body(tmp_path, integrator, gamma0=0.02, **overrides):
    config = {
        "protocol": "oscillatory",
        "phi": 0.4,
        "N": 50,
        "gamma0": gamma0,
        "Sr": 10.0,
        "mu_c": 0.5,
        "stiffness": 1e4,
        "progress": False,
        "seed": 1,
        "record": {"stroboscopic": False},
        "length": {"periods": 1},
        "sampling": {"per_period": 50},
        "integrator": integrator,
        **overrides,
    }
    out = tmp_path / "many.nc"
    simulate(config, out)
    return xr.load_dataset(out)


@pytest.mark.parametrize(
    "integrator,gamma0,limit",
    [
        ({"scheme": "implicit"}, 0.2, 1e-4),  # measured 2.9e-5, with contacts and sliding
        ({"scheme": "verlet", "St": 0.005, "dt": 1e-6}, 0.02, 5e-4),  # measured 7.4e-5
    ],
    ids=["implicit", "verlet"],
)
def test_many_body_period_is_balanced(tmp_path, integrator, gamma0, limit):
    ds = many_body(tmp_path, integrator, gamma0)
    assert ds.energy_imbalance.sizes["period"] == 1
    assert ds.attrs["energy_imbalance"] == pytest.approx(float(abs(ds.energy_imbalance[0])))
    assert ds.attrs["energy_imbalance"] < limit
    assert float(ds.energy_input[-1]) > 100.0
    for name in ("energy_input", "energy_dissipated", "energy_stored", "energy_imbalance"):
        assert {"units", "long_name"} <= set(ds[name].attrs), name


def test_unstable_verlet_step_is_stopped_before_the_balance_has_to_catch_it(tmp_path):
    """dt = 6e-6 at St = 0.005 exceeds the squeeze-mode limit 2 m_red / X_A(h_inner) = 4.4e-6:
    close pairs would ring and the scheme would create energy (the dissipation many times the
    input, with finite stresses and small overlaps, so no other check fires). The packing's
    smallest gap is h_inner, so the step check stops the run at its first force evaluation,
    naming the pair."""
    with pytest.raises(SimulationError, match=r"particles \d+ and \d+ came within .*limit of 4\.4"):
        many_body(
            tmp_path,
            {"scheme": "verlet", "St": 0.005, "dt": 6e-6},
            initial={"packing": "random", "min_gap": 1e-3},
        )
    assert not (tmp_path / "many.nc").exists()


def test_checkpoint_without_energy_state_is_refused(tmp_path):
    """A checkpoint from before the energy balance cannot be resumed consistently."""
    config = {
        "phi": 0.3,
        "N": 20,
        "gamma0": 0.1,
        "Sr": "inf",
        "progress": False,
        "length": {"periods": 1},
        "sampling": {"per_period": 8},
        "integrator": {"scheme": "implicit"},
    }
    out = tmp_path / "run.nc"
    ckpt = simulate(config, out, stop_after_samples=2)
    with np.load(ckpt) as data:
        arrays = {k: data[k] for k in data.files if k != "state_energy"}
    np.savez(ckpt, **arrays)
    with pytest.raises(ConfigError, match="older version of sheared lacks state_energy"):
        simulate(config, out)


def test_imbalance_detection_on_a_synthetic_record():
    n, per = 12, 4
    t = np.arange(1, n + 1, dtype=float)
    work = np.zeros((n, kf.N_WORK))
    work[:, kf.E_INPUT] = 10.0 * t
    work[:, kf.E_DRAG] = 3.0 * t
    work[:, kf.E_LUB] = 6.0 * t
    work[:, kf.E_INERTIAL] = 0.5 * t
    stored = np.zeros((n, kf.N_STORES))
    stored[:, kf.S_SPRING_N] = 0.5 * t  # 10 = 3 + 6 + 0.5 + 0.5 per unit time
    initial = np.zeros(kf.N_STORES)
    per_window, whole = energy_imbalance(work, stored, initial, per)
    np.testing.assert_allclose(per_window, 0.0, atol=1e-14)
    assert whole == pytest.approx(0.0, abs=1e-14)
    # the second window loses 2% of its input (e.g. a dissipative integrator) ...
    lossy = work.copy()
    lossy[4:, kf.E_INPUT] += 0.2 * per
    per_window, whole = energy_imbalance(lossy, stored, initial, per)
    assert per_window == pytest.approx([0.0, 0.2 * per / (40 + 0.2 * per), 0.0])
    # ... and a window that releases stored energy is measured against its dissipation
    release = stored.copy()
    release[8:, kf.S_SPRING_N] -= 30.0
    work2 = work.copy()
    work2[8:, kf.E_LUB] += 30.0
    per_window, _ = energy_imbalance(work2, release, initial, per)
    np.testing.assert_allclose(per_window, 0.0, atol=1e-12)
    work2[8:, kf.E_LUB] -= 3.0  # 3 of the released 30 unaccounted: energy lost
    per_window, _ = energy_imbalance(work2, release, initial, per)
    assert per_window[2] == pytest.approx(3.0 / 63.0)  # input 40, dissipation 63
    # a window with neither input nor dissipation is balanced, not NaN
    per_window, whole = energy_imbalance(np.zeros((4, kf.N_WORK)), np.zeros((4, 4)), initial, 2)
    np.testing.assert_array_equal(per_window, [0.0, 0.0])
