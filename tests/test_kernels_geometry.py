"""Lees-Edwards geometry and the cell-list neighbour search."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sheared.kernels import protocol as kp
from sheared.kernels.lees_edwards import all_pair_vectors, pair_vector, wrap_into_box
from sheared.kernels.neighbours import build_pair_list, carry_pair_state


def shear_vector(protocol, gamma0=0.0, omega=0.0, rate=0.0):
    return kp.shear_vector(protocol == kp.OSCILLATORY, gamma0, omega, rate, 0.0, 0.0)


@pytest.mark.parametrize("t", [0.0, 0.3, 1.7, 12.25])
def test_steady_shift_and_velocity_offset(t):
    box = 10.0
    shift, u_shift = kp.lees_edwards_shift(t, box, shear_vector(kp.STEADY, rate=0.8))
    assert shift == pytest.approx((0.8 * box * t) % box, abs=1e-12)
    assert u_shift == pytest.approx(0.8 * box)


@pytest.mark.parametrize("t", [0.0, 0.1, 0.25 * 2 * math.pi / 3.0, 2.0, 7.5])
def test_oscillatory_shift_and_velocity_offset(t):
    box, gamma0, omega = 12.0, 0.3, 3.0
    shift, u_shift = kp.lees_edwards_shift(t, box, shear_vector(kp.OSCILLATORY, gamma0, omega))
    assert shift == pytest.approx((gamma0 * math.sin(omega * t) * box) % box, abs=1e-12)
    assert u_shift == pytest.approx(gamma0 * omega * math.cos(omega * t) * box, abs=1e-12)


def test_pair_vector_across_sheared_face():
    box, shift = 10.0, 3.0
    pos = np.array([[1.0, 9.5, 5.0], [3.6, 0.3, 5.2]])
    dx, dy, dz, image = pair_vector(pos, 0, 1, box, shift)
    # j's image above the box sits at (3.6 + 3.0, 10.3, 5.2)
    assert image == 1
    assert (dx, dy, dz) == pytest.approx((5.6 - box, 0.8, 0.2))
    dx, dy, dz, image = pair_vector(pos, 1, 0, box, shift)
    assert image == -1
    assert (dx, dy, dz) == pytest.approx((box - 5.6, -0.8, -0.2))


def test_wrap_applies_lees_edwards_jump():
    box, shift, u_shift = 10.0, 2.5, 4.0
    pos = np.array([[1.0, 10.2, 3.0], [9.0, -0.1, -0.5]])
    vel = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    pred = vel.copy()
    assert wrap_into_box(pos, vel, pred, box, shift, u_shift) == 2
    np.testing.assert_allclose(pos[0], [(1.0 - 2.5) % box, 0.2, 3.0], atol=1e-12)
    np.testing.assert_allclose(pos[1], [(9.0 + 2.5) % box, 9.9, 9.5], atol=1e-12)
    np.testing.assert_allclose(vel[:, 0], [1.0 - 4.0, 4.0])
    np.testing.assert_allclose(pred, vel)


def brute_force_pairs(pos, box, shift, r_list):
    vectors, _ = all_pair_vectors(pos, box, shift)
    i, j = np.triu_indices(pos.shape[0], 1)
    close = np.sum(vectors**2, axis=1) < r_list**2
    return set(zip(i[close].tolist(), j[close].tolist(), strict=True))


@pytest.mark.parametrize("seed", range(8))
def test_cell_list_equals_brute_force_at_random_shifts(seed):
    rng = np.random.default_rng(seed)
    box = rng.uniform(9.0, 20.0)
    n = int(rng.integers(50, 400))
    r_list = rng.uniform(2.0, 3.5)
    pos = rng.uniform(0.0, box, size=(n, 3))
    # crowd particles onto both gradient faces so the sheared boundary is well exercised
    third = n // 3
    pos[:third, 1] = rng.uniform(0.0, 0.5 * r_list, third)
    pos[third : 2 * third, 1] = box - rng.uniform(1e-9, 0.5 * r_list, third)
    shift = rng.uniform(0.0, box)
    pair_i = np.zeros(20 * n, dtype=np.int64)
    pair_j = np.zeros(20 * n, dtype=np.int64)
    m = build_pair_list(pos, box, shift, r_list, pair_i, pair_j)
    found = list(zip(pair_i[:m].tolist(), pair_j[:m].tolist(), strict=True))
    assert found == sorted(found), "pairs must come out sorted"
    assert len(found) == len(set(found)), "duplicate pairs"
    assert set(found) == brute_force_pairs(pos, box, shift, r_list)


def test_cell_list_reports_overflow():
    rng = np.random.default_rng(1)
    pos = rng.uniform(0, 10.0, size=(200, 3))
    small = np.zeros(5, dtype=np.int64)
    assert build_pair_list(pos, 10.0, 0.0, 3.0, small, small.copy()) == -1


def test_pair_history_survives_rebuild():
    old_i = np.array([0, 0, 2, 5])
    old_j = np.array([1, 4, 3, 6])
    old_stretch = np.arange(12.0).reshape(4, 3)
    old_flag = np.array([1, 0, 1, 1], dtype=np.int8)
    new_i = np.array([0, 1, 2, 5])
    new_j = np.array([1, 2, 3, 6])
    stretch = np.full((4, 3), -1.0)
    flag = np.full(4, 9, dtype=np.int8)
    carry_pair_state(old_i, old_j, 4, old_stretch, old_flag, new_i, new_j, 4, stretch, flag)
    np.testing.assert_array_equal(stretch, [[0, 1, 2], [0, 0, 0], [6, 7, 8], [9, 10, 11]])
    np.testing.assert_array_equal(flag, [1, 0, 1, 1])
