"""The HLGD force law: resistance values, invariances, contacts, friction and attraction."""

from __future__ import annotations

import math

import numpy as np
import pytest
from forcefield import ForceField

from sheared.kernels import forces as kf
from sheared.kernels import resistance as kr

# model.md §3 table: lambda, R_xa1, R_xa2, R_ya, R_yb(l), R_yb(1/l), R_yc(l), R_ycij, R_yc(1/l)
TABLE = [
    (1.0, 4.7124, 4.2412, 3.1416, -3.1416, -3.1416, 5.0265, 1.2566, 5.0265),
    (1.4, 5.3451, 4.8717, 3.7263, -3.2987, -2.8798, 5.8643, 2.0525, 4.1888),
    (1 / 1.4, 3.8179, 3.4798, 2.6616, -2.8798, -3.2987, 4.1888, 0.7480, 5.8643),
]


@pytest.mark.parametrize("row", TABLE, ids=["1", "1.4", "1/1.4"])
def test_resistance_coefficients_match_table(row):
    lam, *expected = row
    got = [
        kr.r_xa1(lam),
        kr.r_xa2(lam),
        kr.r_ya(lam),
        kr.r_yb(lam),
        kr.r_yb(1 / lam),
        kr.r_yc(lam),
        kr.r_ycij(lam),
        kr.r_yc(1 / lam),
    ]
    np.testing.assert_allclose(got, expected, atol=1e-4)


@pytest.mark.parametrize("a_i,a_j", [(1.0, 1.0), (1.0, 1.4), (1.4, 1.0)])
def test_squeeze_and_shear_resistances_symmetric_under_swap(a_i, a_j):
    r_ij = kr.pair_resistances(a_i, a_j, 0.01, 1e-3)
    r_ji = kr.pair_resistances(a_j, a_i, 0.01, 1e-3)
    assert r_ij[0] == pytest.approx(r_ji[0], rel=1e-12)
    assert r_ij[1] == pytest.approx(r_ji[1], rel=1e-12)
    assert r_ij[5] == pytest.approx(r_ji[5], rel=1e-12)  # Y^C_ij = Y^C_ji


def two_spheres(a_i, a_j, gap, direction, **kwargs):
    box = 30.0
    n = np.asarray(direction, float) / np.linalg.norm(direction)
    centre = np.full(3, 0.5 * box)
    pos = np.array([centre, centre + (a_i + a_j + gap) * n])
    return ForceField(pos, [a_i, a_j], box, **kwargs), n


@pytest.mark.parametrize("seed", range(6))
def test_rigid_corotation_gives_no_lubrication(seed):
    rng = np.random.default_rng(seed)
    a_i, a_j = rng.choice([1.0, 1.4], size=2)
    gap = rng.uniform(0.002, 0.15)
    field, n = two_spheres(a_i, a_j, gap, rng.normal(size=3), flags=kf.USE_LUBRICATION)
    omega = rng.normal(size=3)
    base = rng.normal(size=3)
    r = field.pos[1] - field.pos[0]
    vel = np.array([base, base + np.cross(omega, r)])
    # leading-order theory makes the rotation exact at contact distance: use d = a_i + a_j
    vel[1] = base + np.cross(omega, (a_i + a_j) * n)
    spin = np.array([omega, omega])
    force, torque, _, _ = field.evaluate(vel, spin)
    drag_f, drag_t = field.drag(vel, spin)
    scale = np.abs(drag_f).max() + 1
    np.testing.assert_allclose(force - drag_f, 0.0, atol=1e-10 * scale)
    np.testing.assert_allclose(torque - drag_t, 0.0, atol=1e-10 * scale)


def random_cluster(seed, n=30, box=9.0):
    from sheared.packing import random_packing

    packing = random_packing(n, 0.45, seed=seed, min_gap=0.0)
    rng = np.random.default_rng(seed)
    pos = packing.positions + rng.normal(scale=0.02, size=packing.positions.shape)
    return pos % packing.box_length, packing.radii, packing.box_length, rng


@pytest.mark.parametrize("seed", range(4))
def test_internal_forces_sum_to_zero_and_pairs_are_opposite(seed):
    pos, radius, box, rng = random_cluster(seed)
    field = ForceField(pos, radius, box, hamaker=1e-4, shift=1.3, u_shift=0.7)
    vel = rng.normal(size=pos.shape)
    spin = rng.normal(size=pos.shape)
    force, _torque, _, diag = field.evaluate(vel, spin)
    assert diag[kf.D_N_CONTACTS] > 0, "the test needs contacts"
    drag_f, _ = field.drag(vel, spin)
    internal = force - drag_f
    assert np.abs(internal).max() > 1.0
    np.testing.assert_allclose(internal.sum(axis=0), 0.0, atol=1e-9 * np.abs(internal).max())


def test_pair_forces_equal_and_opposite_for_one_pair():
    field, _n = two_spheres(1.0, 1.4, -0.01, [0.3, 1.0, -0.2], hamaker=1e-3)
    rng = np.random.default_rng(3)
    vel, spin = rng.normal(size=(2, 3)), rng.normal(size=(2, 3))
    field.evaluate(vel, spin)  # first touching step: stretch starts at zero
    force, _, _, _ = field.evaluate(vel, spin)
    drag_f, _ = field.drag(vel, spin)
    pair = force - drag_f
    np.testing.assert_allclose(pair[0], -pair[1], atol=1e-12 * np.abs(pair).max())


def test_stokes_drag_alone_when_no_pairs_interact():
    field, _ = two_spheres(1.0, 1.0, 0.5, [1, 0, 0])
    vel = np.array([[1.0, 2.0, 3.0], [0.0, -1.0, 0.5]])
    spin = np.array([[0.1, 0.2, 0.3], [0.0, 0.0, -1.0]])
    force, torque, stress, _ = field.evaluate(vel, spin, gdot=0.7)
    drag_f, drag_t = field.drag(vel, spin, gdot=0.7)
    np.testing.assert_allclose(force, drag_f, rtol=1e-14)
    np.testing.assert_allclose(torque, drag_t, rtol=1e-14)
    assert not stress.any()


def test_squeeze_force_value():
    gap = 0.01
    field, n = two_spheres(1.0, 1.0, gap, [0, 0, 1], flags=kf.USE_LUBRICATION)
    vel = np.array([0.5 * n, -0.5 * n])  # approaching at unit relative speed
    force, _, _, _ = field.evaluate(vel)
    drag_f, _ = field.drag(vel, np.zeros((2, 3)))
    delta = gap  # 2 h / (a_i + a_j) with a = 1
    x_a = 4.7124 / delta + 4.2412 * math.log(1 / delta)
    np.testing.assert_allclose((force - drag_f)[0], -x_a * n, rtol=1e-4)


def test_lubrication_saturates_below_inner_cutoff():
    forces = []
    for gap in (1e-3, 5e-4, -0.01):
        field, n = two_spheres(1.0, 1.0, gap, [1, 0, 0], flags=kf.USE_LUBRICATION)
        vel = np.array([n, -n])
        f, _, _, _ = field.evaluate(vel)
        forces.append((f - field.drag(vel, np.zeros((2, 3)))[0])[0, 0])
    assert forces[0] == pytest.approx(forces[1], rel=1e-10)
    assert forces[0] == pytest.approx(forces[2], rel=1e-10)


def test_lubrication_truncated_beyond_outer_cutoff():
    for gap, nonzero in ((0.199, True), (0.201, False)):
        field, n = two_spheres(1.0, 1.0, gap, [1, 0, 0], flags=kf.USE_LUBRICATION)
        vel = np.array([n, -n])
        f, _, _, _ = field.evaluate(vel)
        pair = (f - field.drag(vel, np.zeros((2, 3)))[0])[0, 0]
        assert bool(pair != 0.0) is nonzero


def test_normal_contact_spring_and_compressive_stress():
    field, n = two_spheres(1.0, 1.4, -0.02, [0, 1, 0], flags=kf.USE_CONTACT, k_n=500.0)
    force, _, stress, diag = field.evaluate()
    np.testing.assert_allclose(force[0], -500.0 * 0.02 * n, rtol=1e-10)
    assert diag[kf.D_MAX_OVERLAP] == pytest.approx(0.02)
    assert stress[kf.C_CTT, 1] < 0, "repulsive contact must give negative normal stress"
    assert stress[kf.C_CTT, 1] == pytest.approx(-500 * 0.02 * 2.38, rel=1e-10)


def test_coulomb_stick_then_slide():
    k_n, k_t, mu_c, overlap, dt = 1000.0, 400.0, 0.3, 0.01, 1e-3
    field, _n = two_spheres(
        1.0,
        1.0,
        -overlap,
        [0, 1, 0],
        flags=kf.USE_CONTACT | kf.USE_FRICTION,
        k_n=k_n,
        k_t=k_t,
        mu_c=mu_c,
    )
    slip = 0.5  # relative tangential velocity of i w.r.t. j along x
    vel = np.array([[slip, 0, 0], [0, 0, 0]])
    limit = mu_c * k_n * overlap
    tangential = []
    for _ in range(40):
        force, _torque, _, _ = field.evaluate(vel, dt=dt)
        tangential.append(force[0, 0] - field.drag(vel, np.zeros((2, 3)))[0][0, 0])
    tangential = np.array(tangential)
    # first touching step: no stretch yet; then the spring loads linearly while sticking
    assert tangential[0] == 0.0
    sticking = np.abs(tangential) < limit * (1 - 1e-12)
    steps = np.arange(len(tangential))
    np.testing.assert_allclose(tangential[sticking], -k_t * slip * dt * steps[sticking], rtol=1e-10)
    # then it slides at exactly the Coulomb limit, opposing the slip
    assert (~sticking).sum() > 10
    np.testing.assert_allclose(tangential[~sticking], -limit, rtol=1e-12)
    assert np.isclose(field.stretch[0] @ field.stretch[0], (limit / k_t) ** 2)


def test_frictionless_contact_has_no_tangential_force():
    field, _n = two_spheres(1.0, 1.0, -0.01, [0, 1, 0], flags=kf.USE_CONTACT, mu_c=0.0)
    vel = np.array([[1.0, 0, 0], [0, 0, 0]])
    for _ in range(3):
        force, _torque, _, _ = field.evaluate(vel)
    pair = force - field.drag(vel, np.zeros((2, 3)))[0]
    assert pair[0, 0] == 0.0 and pair[0, 2] == 0.0
    assert not field.stretch.any()


@pytest.mark.parametrize("gap", [-0.005, 0.0, 0.003, 0.05, 0.1999])
def test_van_der_waals_law(gap):
    a_i, a_j, hamaker, eps2 = 1.0, 1.4, 2e-3, 1e-5
    field, n = two_spheres(
        a_i, a_j, gap, [1, 1, 0], flags=kf.USE_ATTRACTION, hamaker=hamaker, eps2=eps2
    )
    force, torque, stress, _ = field.evaluate()
    abar = 2 * a_i * a_j / (a_i + a_j)
    expected = hamaker * abar / (12 * (gap**2 + eps2))
    np.testing.assert_allclose(force[0], expected * n, rtol=1e-12)
    np.testing.assert_allclose(force[1], -expected * n, rtol=1e-12)
    assert not torque.any()
    assert stress[kf.C_VDW, 0] > 0, "attraction gives tensile stress"


def test_van_der_waals_range_is_outer_cutoff():
    field, _ = two_spheres(1.0, 1.0, 0.2001, [1, 0, 0], flags=kf.USE_ATTRACTION, hamaker=1.0)
    force, _, _, _ = field.evaluate()
    assert not force.any()


def test_switched_off_interactions_contribute_nothing():
    pos, radius, box, rng = random_cluster(1)
    field = ForceField(pos, radius, box, hamaker=1e-3, flags=kf.USE_LUBRICATION)
    _, _, stress, _ = field.evaluate(rng.normal(size=pos.shape))
    assert stress[kf.C_LUB].any()
    assert not stress[kf.C_CTT].any() and not stress[kf.C_VDW].any()


def test_lubrication_dissipation_is_non_negative():
    """The pair resistance matrix must be positive semi-definite: F.U + T.W <= 0."""
    rng = np.random.default_rng(11)
    for _ in range(200):
        a_i, a_j = rng.choice([1.0, 1.4], size=2)
        field, _ = two_spheres(
            a_i, a_j, rng.uniform(1e-3, 0.19), rng.normal(size=3), flags=kf.USE_LUBRICATION
        )
        vel, spin = rng.normal(size=(2, 3)), rng.normal(size=(2, 3))
        force, torque, _, _ = field.evaluate(vel, spin)
        drag_f, drag_t = field.drag(vel, spin)
        power = np.sum((force - drag_f) * vel) + np.sum((torque - drag_t) * spin)
        assert power <= 1e-9 * (np.abs(force).max() * np.abs(vel).max() + 1)
