"""The implicit solver's block assembly and preconditioners (kernels/solver.py).

Known answers: the assembled 6x6 blocks are the matrix-free operator's; block incomplete
Cholesky without fill (a chain, a closed triangle) is the exact Cholesky factor, so
preconditioned CG converges in one iteration; on a ring of four spheres it drops fill and is
then only a preconditioner, and CG reaches the same solution as with block Jacobi.
"""

from __future__ import annotations

import numpy as np
import pytest
from test_pair_laws import collect_at_start
from test_simulation import base_config, initialised_stepper

from sheared.kernels import active_set as ka
from sheared.kernels import forces as kf
from sheared.kernels import layout as kl
from sheared.kernels import solver as ksv
from sheared.kernels.threaded import apply_resistance_threaded
from sheared.packing import Packing, write_seed_file

DT = 2e-3


def active_system(tmp_path, positions, radii, box=14.0):
    """Active pairs and the dense 6N x 6N matrix of one implicit step (steady shear, contact
    springs implicit over DT, friction on) for spheres at ``positions``."""
    packing = Packing(positions=np.asarray(positions, float), radii=np.asarray(radii, float),
                      box_length=box)  # fmt: skip
    seed = tmp_path / "spheres.dat"
    write_seed_file(packing, seed)
    config = base_config(
        seed, packing, protocol="steady", Sr="inf", mu_c=0.4,
        integrator={"scheme": "implicit"}, limits={"max_overlap": 0.5},
    )  # fmt: skip
    setup, state, stepper = initialised_stepper(config, packing)
    m = collect_at_start(setup, state, stepper)
    params = setup.params
    ka.set_spring_terms(
        stepper.act, stepper.act_k, m, DT, params[kf.P_KT], True, stepper.plist[kl.PL_STRETCH]
    )
    mass_dt = stepper.solver[kl.SV_MASS_DT]
    n = len(radii)
    dense = np.zeros((6 * n, 6 * n))
    x = np.zeros((n, 6))
    y = np.zeros((n, 6))
    for c in range(6 * n):
        x[:] = 0.0
        x.flat[c] = 1.0
        ksv.apply_resistance(x, setup.radius, mass_dt, stepper.act_k, stepper.act, m,
                             state.pairs, y)  # fmt: skip
        dense[:, c] = y.ravel()
    system = (setup.radius, mass_dt, stepper.act_k, stepper.act, m, state.pairs)
    return system, dense, stepper


def factor(system, kind, drop_below=0.0):
    radius, _, _, act, _, _ = system
    precond = kl.new_preconditioner(radius.shape[0], act.shape[0], drop_below)
    built = ksv.factor_preconditioner(*system, precond, kind)
    return precond, built


def factor_matrix(precond, n):
    """The dense lower-triangular factor L stored in ``precond`` (incomplete Cholesky)."""
    diag, off, col, start, _, _ = precond
    lower = np.zeros((6 * n, 6 * n))
    for i in range(n):
        lower[6 * i : 6 * i + 6, 6 * i : 6 * i + 6] = np.linalg.inv(diag[i])  # holds L_ii^-1
        for q in range(start[i], start[i + 1]):
            j = col[q]
            lower[6 * j : 6 * j + 6, 6 * i : 6 * i + 6] = off[q]
    return lower


def cg(system, precond, rhs, kind, x=None, lazy=False):
    x = np.zeros_like(rhs) if x is None else x
    work = np.zeros((4, *rhs.shape))
    iters, res = ksv.solve_velocities(*system, rhs, x, precond, 1e-12, 1000, work, kind + 1, lazy)
    return x, iters, res


# a bent chain 0-1-2 (a tree: no fill) with gaps 0.003 and 0.15; 0 and 2 are 3.9 apart
CHAIN = ([[4.0, 4.0, 4.0], [6.003, 4.0, 4.0], [7.723, 5.29, 4.0]], [1.0, 1.0, 1.0])


def ring(gap):
    side = 2.0 + gap  # the diagonals, 2.84 apart, are beyond h_outer
    return [[4.0, 4.0, 4.0], [4.0 + side, 4.0, 4.0], [4.0 + side, 4.0 + side, 4.0],
            [4.0, 4.0 + side, 4.0]], [1.0] * 4  # fmt: skip


def test_assembled_blocks_are_the_matrix_free_operator(tmp_path):
    # unequal spheres, all three pairs active: gaps 0.01, 0.02 and 0.05
    positions = [[4.0, 4.0, 4.0], [6.41, 4.0, 4.0], [4.806224066390041, 5.852134648121865, 4.0]]
    system, dense, _ = active_system(tmp_path, positions, [1.0, 1.4, 1.0])
    _, _, _, act, m, _ = system
    assert m == 3
    precond = kl.new_preconditioner(3, act.shape[0], 0.0)
    ksv.assemble_blocks(*system, precond)
    diag, off, col, start, _, _ = precond
    scale = np.abs(dense).max()
    assert np.abs(dense - dense.T).max() < 1e-13 * scale
    for i in range(3):
        block = dense[6 * i : 6 * i + 6, 6 * i : 6 * i + 6]
        np.testing.assert_allclose(diag[i], block, atol=1e-13 * scale)
        for q in range(start[i], start[i + 1]):
            j = col[q]
            assert j > i
            block = dense[6 * j : 6 * j + 6, 6 * i : 6 * i + 6]
            np.testing.assert_allclose(off[q], block, atol=1e-13 * scale)
    assert start[3] == 3  # every active pair is in the pattern


@pytest.mark.parametrize(
    "spheres",
    [CHAIN, ([[4.0, 4.0, 4.0], [6.01, 4.0, 4.0], [5.005, 5.735, 4.0]], [1.0, 1.0, 1.0])],
    ids=["chain", "triangle"],
)
def test_incomplete_cholesky_without_fill_is_exact(tmp_path, spheres):
    system, dense, _ = active_system(tmp_path, *spheres)
    n = len(spheres[1])
    precond, built = factor(system, ksv.PC_INCOMPLETE_CHOLESKY)
    assert built == ksv.PC_INCOMPLETE_CHOLESKY
    lower = factor_matrix(precond, n)
    np.testing.assert_allclose(lower @ lower.T, dense, atol=1e-12 * np.abs(dense).max())
    rhs = np.random.default_rng(3).normal(size=(n, 6))
    x, iters, _ = cg(system, precond, rhs, ksv.PC_INCOMPLETE_CHOLESKY)
    assert iters == 1
    np.testing.assert_allclose(x.ravel(), np.linalg.solve(dense, rhs.ravel()), rtol=1e-10)


def test_incomplete_cholesky_on_a_ring_drops_fill_and_solves_the_same_system(tmp_path):
    system, dense, _ = active_system(tmp_path, *ring(0.002))
    precond, built = factor(system, ksv.PC_INCOMPLETE_CHOLESKY)
    assert built == ksv.PC_INCOMPLETE_CHOLESKY
    lower = factor_matrix(precond, 4)
    misfit = np.abs(lower @ lower.T - dense).max() / np.abs(dense).max()
    assert misfit > 1e-6  # the (1, 3) fill of the ring is dropped: not the exact factor
    rhs = np.random.default_rng(4).normal(size=(4, 6))
    exact = np.linalg.solve(dense, rhs.ravel())
    for kind in (ksv.PC_INCOMPLETE_CHOLESKY, ksv.PC_BLOCK_JACOBI):
        precond, built = factor(system, kind)
        assert built == kind
        x, iters, res = cg(system, precond, rhs, kind)
        assert iters > 0 and res <= 1e-12
        np.testing.assert_allclose(x.ravel(), exact, rtol=1e-9, atol=1e-12)


def test_a_lazy_factorisation_waits_for_a_solve_that_iterates(tmp_path):
    system, dense, _ = active_system(tmp_path, *ring(0.002))
    _, _, _, act, _, _ = system
    rhs = np.random.default_rng(5).normal(size=(4, 6))
    exact = np.linalg.solve(dense, rhs.ravel()).reshape(4, 6)
    kind = ksv.PC_INCOMPLETE_CHOLESKY
    precond = kl.new_preconditioner(4, act.shape[0], 0.0)
    built = precond[kl.PC_BUILT]
    # a warm start that already meets the tolerance: no iteration, nothing built yet
    x, iters, res = cg(system, precond, rhs, kind, x=exact.copy(), lazy=True)
    assert iters == 0 and res <= 1e-12
    assert built[0] == -1 and built[1] == kind + 1  # still asked for
    # a later solve that reuses the preconditioner (refactor 0) but must iterate builds it
    x = np.zeros_like(rhs)
    work = np.zeros((4, 4, 6))
    iters, res = ksv.solve_velocities(*system, rhs, x, precond, 1e-12, 1000, work, 0, True)
    assert iters > 0 and res <= 1e-12
    assert built[0] == kind and built[1] == 0
    eager, _ = factor(system, kind)
    np.testing.assert_array_equal(precond[kl.PC_DIAG], eager[kl.PC_DIAG])
    np.testing.assert_allclose(x, exact, rtol=1e-9, atol=1e-12)
    # a preconditioner never built cannot serve a solve that iterates: reported, not used
    fresh = kl.new_preconditioner(4, act.shape[0], 0.0)
    x = np.zeros_like(rhs)
    iters, _ = ksv.solve_velocities(*system, rhs, x, fresh, 1e-12, 1000, work, 0, True)
    assert iters == -1


def test_weak_pairs_are_left_out_of_the_factor_but_not_the_pivots(tmp_path):
    """Pairs whose normal resistance is below drop_below times the Stokes drag are left out
    of the pattern; their diagonal blocks still count them (block Jacobi on those pairs)."""
    system, _, _ = active_system(tmp_path, *CHAIN)  # gaps 0.003 and 0.15
    full, _ = factor(system, ksv.PC_BLOCK_JACOBI)
    precond, built = factor(system, ksv.PC_INCOMPLETE_CHOLESKY, drop_below=30.0)
    assert built == ksv.PC_INCOMPLETE_CHOLESKY
    _, _, col, start, _, _ = precond
    assert start[3] == 1 and (start[1], col[0]) == (1, 1)  # only the close pair (0, 1)
    # the last sphere couples to nothing kept: its pivot is its full diagonal block
    np.testing.assert_allclose(precond[kl.PC_DIAG][2], full[kl.PC_DIAG][2])


def test_a_pivot_that_is_not_positive_definite_is_reported():
    """An indefinite pattern [[I, 2I], [2I, I]] has no incomplete Cholesky factor."""
    diag = np.stack([np.eye(6), np.eye(6)])
    off = np.stack([2.0 * np.eye(6)])
    assert not ksv.incomplete_cholesky(
        diag, off, np.array([1]), np.array([0, 1, 1], dtype=np.int64)
    )


def test_threaded_product_is_the_assembled_matrix(tmp_path):
    """kernels/threaded.apply_resistance_threaded (pairs cut into 1, 2 or 3 chunks: more
    chunks than pairs included) is the assembled matrix applied to x, every entry written."""
    system, dense, _ = active_system(tmp_path, *ring(0.002))
    radius, mass_dt, act_k, act, m, pairs = system
    x = np.random.default_rng(5).normal(size=(4, 6))
    for chunks in (1, 2, 3):
        y = np.full((4, 6), np.nan)
        partial = np.full((chunks, 4, 6), np.nan)
        apply_resistance_threaded(x, radius, mass_dt, act_k, act, m, pairs, y, partial)
        np.testing.assert_allclose(y.ravel(), dense @ x.ravel(), rtol=1e-12, atol=1e-12)
