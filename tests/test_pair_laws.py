"""The pair laws (kernels/pair_laws.py): known answers per law, and both integrators using them.

The explicit force kernel (Verlet) and the implicit scheme's active set, solver and stress
sampling evaluate their forces through the same functions; the last tests check that the two
paths give the same stresslets and the same Coulomb limit for the same state.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_simulation import base_config, initialised_stepper

from sheared.kernels import active_set as ka
from sheared.kernels import forces as kf
from sheared.kernels import layout as kl
from sheared.kernels import pair_laws as law
from sheared.kernels import protocol as kp
from sheared.kernels import resistance as kr
from sheared.kernels.sampling import add_pair_stresslets
from sheared.kernels.solver import pair_response
from sheared.packing import Packing, write_seed_file


def test_stokes_drag_coefficients():
    assert law.translational_drag(1.4) == pytest.approx(6 * math.pi * 1.4, rel=1e-15)
    assert law.rotational_drag(1.4) == pytest.approx(8 * math.pi * 1.4**3, rel=1e-15)


@pytest.mark.parametrize("a_i,a_j,gap", [(1.0, 1.0, 0.01), (1.0, 1.4, 0.05), (1.4, 1.0, 5e-4)])
def test_lubrication_scalars_equal_the_direct_resistances(a_i, a_j, gap):
    """The tabulated path of the kernels equals resistance.pair_resistances, which evaluates
    the model.md §3 functions directly (gap 5e-4 is below h_inner = 1e-3: regularised)."""
    species, radii = kr.species_of(np.array([a_i, a_j]))
    table = kr.resistance_table(radii)
    out = np.empty(law.N_LUB)
    law.lubrication_scalars(table[species[0], species[1]], gap, 1e-3, out)
    np.testing.assert_allclose(out, kr.pair_resistances(a_i, a_j, gap, 1e-3), rtol=1e-13)


def test_normal_spring_is_linear_in_the_overlap():
    assert law.normal_spring(2.0e3, 0.004) == pytest.approx(8.0, rel=1e-15)
    assert law.normal_spring(2.0e3, 0.0) == 0.0


def test_contact_slip_is_the_relative_velocity_of_the_contact_points():
    """Sphere i at the origin, j along n: the contact point moves with u_i + w_i x (a_i n) on i
    and u_j + w_j x (-a_j n) on j; the slip is their difference."""
    rng = np.random.default_rng(5)
    a_i, a_j = 1.0, 1.4
    n = rng.normal(size=3)
    n /= np.linalg.norm(n)
    u_i, u_j, w_i, w_j = rng.normal(size=(4, 3))
    expected = (u_i + np.cross(w_i, a_i * n)) - (u_j + np.cross(w_j, -a_j * n))
    w = law.contact_spin(a_i, *w_i, a_j, *w_j)
    got = law.contact_slip(*(u_i - u_j), *w, *n)
    np.testing.assert_allclose(got, expected, rtol=1e-13, atol=1e-14)
    tangential = law.tangential_slip(*(u_i - u_j), *w, *n)
    np.testing.assert_allclose(tangential, expected - (expected @ n) * n, atol=1e-14)
    assert abs(np.dot(tangential, n)) < 1e-14


def test_coulomb_cap_scales_to_the_limit_along_the_force():
    assert law.coulomb_cap(3.0, -4.0, 0.0, 5.0, 1.0) == pytest.approx((0.6, -0.8, 0.0))
    assert law.coulomb_cap(0.0, 0.0, 0.0, 0.0, 1.0) == (0.0, 0.0, 0.0)


def test_stretch_energy():
    assert law.stretch_energy(4.0, 0.1, 0.2, -0.2) == pytest.approx(0.5 * 4.0 * 0.09)


@pytest.mark.parametrize("a_i,a_j", [(1.0, 1.0), (1.0, 1.4)])
def test_vdw_force_and_its_potential(a_i, a_j):
    """F_A = A abar / (12 (h^2 + eps^2)) and U(h) with dU/dh = F_A, U(h_outer) = 0."""
    hamaker, eps2, h_outer, gap = 3e-4, 1e-4, 0.2, 0.03
    abar = 2 * a_i * a_j / (a_i + a_j)
    assert law.reduced_radius(a_i, a_j) == pytest.approx(abar, rel=1e-15)
    force = law.vdw_force(hamaker, a_i, a_j, gap, eps2)
    assert force == pytest.approx(hamaker * abar / (12 * (gap**2 + eps2)), rel=1e-15)
    eps = math.sqrt(eps2)
    d = 1e-6
    slope = (
        law.vdw_energy(hamaker, a_i, a_j, gap + d, eps, h_outer)
        - law.vdw_energy(hamaker, a_i, a_j, gap - d, eps, h_outer)
    ) / (2 * d)
    assert slope == pytest.approx(force, rel=1e-7)
    assert law.vdw_energy(hamaker, a_i, a_j, h_outer, eps, h_outer) == 0.0
    assert law.vdw_energy(hamaker, a_i, a_j, gap, eps, h_outer) < 0.0


def test_solver_pair_response_applies_the_lubrication_law():
    """With no spring terms the implicit solver's matrix-free pair operator is the lubrication
    law of the explicit force kernel (the two sum the spin terms in another order)."""
    rng = np.random.default_rng(11)
    species, radii = kr.species_of(np.array([1.0, 1.4]))
    table = kr.resistance_table(radii)
    res = np.empty(law.N_LUB)
    law.lubrication_scalars(table[species[0], species[1]], 0.02, 1e-3, res)
    n = rng.normal(size=3)
    n /= np.linalg.norm(n)
    du, w_i, w_j = rng.normal(size=(3, 3))
    expected = np.empty(9)
    law.lubrication_action(res, *n, du, w_i, w_j, expected)
    row = np.zeros(ka.N_ACOL)
    row[ka.A_NX : ka.A_NZ + 1] = n
    row[ka.A_RES : ka.A_RES + law.N_LUB] = res
    got = pair_response(row, 1.0, 1.4, *du, *w_i, *w_j)
    np.testing.assert_allclose(got, expected, rtol=1e-13, atol=1e-13 * np.abs(expected).max())


def three_sphere_state(tmp_path):
    """Three spheres at t = 0 of steady shear: (0, 1) overlapping by 0.004, (1, 2) at gap 0.03
    (attraction and lubrication), frictional contacts, all pairs inside the box."""
    box = 12.0
    n01 = np.array([0.6, 0.7, 0.39])
    n01 /= np.linalg.norm(n01)
    n12 = np.array([-0.2, 0.5, 0.84])
    n12 /= np.linalg.norm(n12)
    p0 = np.array([4.0, 4.0, 4.0])
    p1 = p0 + (1.0 + 1.4 - 0.004) * n01
    p2 = p1 + (1.4 + 1.0 + 0.03) * n12
    packing = Packing(
        positions=np.array([p0, p1, p2]), radii=np.array([1.0, 1.4, 1.0]), box_length=box
    )
    seed = tmp_path / "three.dat"
    write_seed_file(packing, seed)
    config = base_config(
        seed,
        packing,
        protocol="steady",
        Sr=0.5,
        mu_c=0.4,
        integrator={"scheme": "implicit"},
        limits={"max_overlap": 0.5},
    )
    setup, state, stepper = initialised_stepper(config, packing)
    return setup, state, stepper


def collect_at_start(setup, state, stepper, diag=None):
    """The active rows at the state's positions at t = 0 (no gap override); their number."""
    shift, u_shift = kp.lees_edwards_shift(0.0, setup.box, setup.shear)
    tally = stepper.tally(kf.new_diagnostics() if diag is None else diag)
    return ka.collect_pairs(
        state.pos, setup.model, stepper.plist, shift, u_shift, stepper.solver,
        np.full(setup.capacity, np.inf), tally,
    )  # fmt: skip


def test_implicit_sampling_and_force_kernel_give_the_same_stresslets(tmp_path):
    """For the same state and velocities, the implicit scheme's stress sampling (active-set
    rows, explicit springs) and the explicit force kernel give the same lubrication, contact
    (normal spring plus a tangential spring below its Coulomb limit) and vdW stresslets."""
    setup, state, stepper = three_sphere_state(tmp_path)
    rng = np.random.default_rng(2)
    vel6 = 0.1 * rng.normal(size=(3, 6))
    m_pairs = int(state.n_pairs[0])
    assert m_pairs >= 2
    k01 = next(k for k in range(m_pairs) if tuple(state.pairs[:, k]) == (0, 1))
    stretch0 = np.zeros_like(state.stretch)
    stretch0[k01] = [1e-6, -2e-6, 1.5e-6]
    touching0 = np.zeros_like(state.touching)
    touching0[k01] = 1
    shift, u_shift = kp.lees_edwards_shift(0.0, setup.box, setup.shear)
    gdot = kp.shear_rate(0.0, setup.shear)

    # implicit path: the rows of the active set and the sampling's stresslets
    state.stretch[:] = stretch0
    state.touching[:] = touching0
    diag = kf.new_diagnostics()
    m = ka.collect_pairs(
        state.pos, setup.model, stepper.plist, shift, u_shift, stepper.solver,
        np.full(setup.capacity, np.inf), stepper.tally(diag),
    )  # fmt: skip
    assert m == 2
    ka.set_spring_terms(
        stepper.act, stepper.act_k, m, 0.0, setup.params[kf.P_KT], True, state.stretch
    )
    implicit = np.zeros((4, 6))
    add_pair_stresslets(vel6, setup.model, state.pairs, stepper.solver, m, implicit)

    # explicit path: the force kernel at the same velocities (dt = 0: the stretch as given)
    stretch = stretch0.copy()
    touching = touching0.copy()
    force = np.zeros((3, 3))
    torque = np.zeros((3, 3))
    explicit = np.zeros((4, 6))
    status, _ = kf.compute_forces(
        state.pos,
        vel6[:, :3].copy(),
        vel6[:, 3:].copy(),
        setup.model,
        (state.pairs, state.n_pairs, stretch, touching),
        (shift, u_shift, gdot),
        0.0,
        True,
        (force, torque, explicit),
        (kf.new_diagnostics(), np.zeros(3, np.int8), np.zeros(kf.N_ENERGY), np.zeros(0)),
        True,
    )
    assert status == kf.STATUS_OK
    assert setup.flags == kf.USE_LUBRICATION | kf.USE_CONTACT | kf.USE_FRICTION | (
        kf.USE_ATTRACTION
    )
    for c in (kf.C_LUB, kf.C_CTT, kf.C_VDW):
        assert np.abs(explicit[c]).max() > 0
        np.testing.assert_allclose(implicit[c], explicit[c], rtol=1e-10, atol=0)


def test_implicit_active_set_caps_a_sliding_contact_at_the_coulomb_limit(tmp_path):
    """A sticking contact whose trial tangential force exceeds mu_c F_n slides, with exactly
    the Coulomb force mu_c k_n (overlap at the end of the step) along the trial force."""
    setup, state, stepper = three_sphere_state(tmp_path)
    m = collect_at_start(setup, state, stepper)
    dt = 1e-3
    ka.set_spring_terms(
        stepper.act, stepper.act_k, m, dt, setup.params[kf.P_KT], True, state.stretch
    )
    p = next(q for q in range(m) if stepper.act[q, ka.A_KN] != 0.0)
    row = stepper.act[p]
    vel6 = np.zeros((3, 6))
    vel6[0, 5] = 50.0  # a fast spin of sphere 0: a large tangential slip
    changes = ka.contact_check(
        stepper.act, stepper.act_k, m, state.pairs, setup.radius, vel6, state.stretch, dt,
        setup.params, True, False,
    )  # fmt: skip
    assert changes == 1
    assert row[ka.A_KT_DT] == ka.CONTACT_SLIDING
    un, sx, sy, sz = ka.row_slip(row, 1.0, 1.4, vel6, 0, 1)
    fn = law.normal_spring(setup.params[kf.P_KN], -row[ka.A_GAP] + dt * un)
    ft = row[ka.A_FT : ka.A_FT + 3]
    assert np.linalg.norm(ft) == pytest.approx(setup.params[kf.P_MU_C] * fn, rel=1e-12)
    trial = -np.array([sx, sy, sz])  # zero initial stretch: the trial force is -k_t dt v_t
    np.testing.assert_allclose(ft / np.linalg.norm(ft), trial / np.linalg.norm(trial), rtol=1e-12)
    assert kl.SV_ACT == 1 and stepper.solver[kl.SV_ACT] is stepper.act


def test_a_predicted_slide_is_the_checked_one_and_sticks_again_when_not_borne_out(tmp_path):
    """predict_slides at a warm start with a fast spin makes the same Coulomb row as the check
    after a sticking solve would; the first check after it returns the contact to sticking
    (its stick spring and explicit stretch force restored) when the solved velocities are
    within the limit, and a later check (may_stick False) leaves it sliding."""
    setup, state, stepper = three_sphere_state(tmp_path)
    m = collect_at_start(setup, state, stepper)
    dt = 1e-3
    k_t = setup.params[kf.P_KT]
    p = next(q for q in range(m) if stepper.act[q, ka.A_KN] != 0.0)
    row = stepper.act[p]
    state.stretch[stepper.act_k[p]] = [0.0, 1e-7, 0.0]  # a small stretch, within the limit
    ka.set_spring_terms(stepper.act, stepper.act_k, m, dt, k_t, True, state.stretch)
    stick = row.copy()
    spinning = np.zeros((3, 6))
    spinning[0, 5] = 50.0
    args = (stepper.act, stepper.act_k, m, state.pairs, setup.radius)
    checked = ka.contact_check(*args, spinning, state.stretch, dt, setup.params, True, False)
    assert checked == 1
    slid = row.copy()
    ka.set_spring_terms(stepper.act, stepper.act_k, m, dt, k_t, True, state.stretch)
    np.testing.assert_array_equal(row, stick)
    assert ka.predict_slides(*args, spinning, state.stretch, dt, setup.params) == 1
    np.testing.assert_array_equal(row, slid)
    at_rest = np.zeros((3, 6))
    kept = ka.contact_check(*args, at_rest, state.stretch, dt, setup.params, True, False)
    assert kept == 0 and row[ka.A_KT_DT] == ka.CONTACT_SLIDING
    back = ka.contact_check(*args, at_rest, state.stretch, dt, setup.params, True, True)
    assert back == 1
    np.testing.assert_array_equal(row, stick)
    # nothing to predict at rest: the contact starts sticking
    assert ka.predict_slides(*args, at_rest, state.stretch, dt, setup.params) == 0


def test_a_predicted_gap_drives_the_row_but_not_the_gap_record(tmp_path):
    """The corrector's first-order gap estimate (gap_override) makes pair (1, 2) a contact row,
    but the smallest-gap diagnostic, the closest-gap tally, the largest overlap and the count
    of large overlaps keep the gaps of the positions: an estimate below zero where the
    positions stay open is no contact in the record."""
    setup, state, stepper = three_sphere_state(tmp_path)
    shift, u_shift = kp.lees_edwards_shift(0.0, setup.box, setup.shear)
    m_pairs = int(state.n_pairs[0])
    k12 = next(k for k in range(m_pairs) if tuple(state.pairs[:, k]) == (1, 2))
    override = np.full(setup.capacity, np.inf)
    override[k12] = -0.06  # beyond limits.large_overlap (0.05), within limits.max_overlap
    diag = kf.new_diagnostics()
    state.closest[:] = np.inf
    m = ka.collect_pairs(
        state.pos, setup.model, stepper.plist, shift, u_shift, stepper.solver, override,
        stepper.tally(diag),
    )  # fmt: skip
    row12 = next(p for p in range(m) if stepper.act_k[p] == k12)
    assert stepper.act[row12, ka.A_KN] != 0.0  # the estimate is a contact for the solve
    # pair (0, 1) overlaps by 0.004 (recorded); pair (1, 2) entered as an estimate only
    assert diag[kf.D_MIN_GAP] == pytest.approx(-0.004, abs=1e-12)
    assert state.closest[1] == pytest.approx(-0.004, abs=1e-12)
    assert np.isinf(state.closest[2])
    assert diag[kf.D_MAX_OVERLAP] == pytest.approx(0.004, abs=1e-12)
    assert diag[kf.D_N_LARGE_OVERLAP] == 0
    # at the positions (no estimate) the pair's gap of 0.03 is recorded
    ka.collect_pairs(
        state.pos, setup.model, stepper.plist, shift, u_shift, stepper.solver,
        np.full(setup.capacity, np.inf), stepper.tally(diag),
    )  # fmt: skip
    assert state.closest[2] == pytest.approx(0.03, abs=1e-12)
