"""The linear solve of the implicit scheme: (M/dt + R_S + R_L + dt K_C) V = b by preconditioned CG.

M/dt is the inertial scheme's diagonal (``mass_dt`` (N, 2): m_i/dt and I_i/dt, the mass and
moment of inertia over the step, inertia.py); zero for the overdamped scheme.

The matrix is symmetric positive definite (drag is diagonal and positive, the pair terms are
positive semi-definite), so the solve is conjugate gradients, warm-started from the last
velocities, matrix-free over the active pairs (active_set.py), fully compiled. The
preconditioner is a block incomplete Cholesky factor over the pair pattern (6x6 blocks, one
per sphere; the run config's integrator.preconditioner), or the 6x6 block-Jacobi one.
``V`` and ``b`` are (N, 6) arrays: (u, w) per sphere.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from sheared.kernels import pair_laws as law
from sheared.kernels.active_set import (
    A_FN,
    A_FT,
    A_KN_DT,
    A_KT_DT,
    A_NX,
    A_NY,
    A_NZ,
    A_OFF,
    A_RES,
)


@nb.njit(cache=True, inline="always")
def pair_response(row, a_i, a_j, dux, duy, duz, wix, wiy, wiz, wjx, wjy, wjz):
    """Velocity-dependent force on i and torques on i and j of one active pair.

    Lubrication (model.md §3, :func:`sheared.kernels.pair_laws.lubrication_action`) plus the
    implicit spring increments dt K_C of a touching pair; linear in (du, w_i, w_j) with
    du = u_i - u_j. Written out in scalars because it is the innermost operation of every
    conjugate-gradient iteration (the spin terms of the force are summed before they are
    added, unlike lubrication_action: the two agree to rounding).
    Returns (fx, fy, fz, tix, tiy, tiz, tjx, tjy, tjz).
    """
    nx = row[A_NX]
    ny = row[A_NY]
    nz = row[A_NZ]
    x_a = row[A_RES]
    y_a = row[A_RES + 1]
    y_b_ii = row[A_RES + 2]
    y_b_ji = row[A_RES + 3]
    y_c_ii = row[A_RES + 4]
    y_c_ij = row[A_RES + 5]
    y_c_jj = row[A_RES + 6]
    kn_dt = row[A_KN_DT]
    kt_dt = row[A_KT_DT]
    un = dux * nx + duy * ny + duz * nz
    cn = x_a + kn_dt
    fx = -(cn * un * nx + y_a * (dux - un * nx))
    fy = -(cn * un * ny + y_a * (duy - un * ny))
    fz = -(cn * un * nz + y_a * (duz - un * nz))
    cix, ciy, ciz = law.cross(wix, wiy, wiz, nx, ny, nz)
    cjx, cjy, cjz = law.cross(wjx, wjy, wjz, nx, ny, nz)
    fx += y_b_ii * cix + y_b_ji * cjx
    fy += y_b_ii * ciy + y_b_ji * cjy
    fz += y_b_ii * ciz + y_b_ji * cjz
    dn = law.cross(dux, duy, duz, nx, ny, nz)
    wi = (wix, wiy, wiz)
    wj = (wjx, wjy, wjz)
    tix, tiy, tiz = law.lubrication_torque(y_b_ii, dn, y_c_ii, wi, y_c_ij, wj, nx, ny, nz)
    tjx, tjy, tjz = law.lubrication_torque(y_b_ji, dn, y_c_jj, wj, y_c_ij, wi, nx, ny, nz)
    if kt_dt > 0.0:
        wx, wy, wz = law.contact_spin(a_i, wix, wiy, wiz, a_j, wjx, wjy, wjz)
        px, py, pz = law.tangential_slip(dux, duy, duz, wx, wy, wz, nx, ny, nz)
        ftx = -kt_dt * px
        fty = -kt_dt * py
        ftz = -kt_dt * pz
        fx += ftx
        fy += fty
        fz += ftz
        cx, cy, cz = law.cross(nx, ny, nz, ftx, fty, ftz)
        tix += a_i * cx
        tiy += a_i * cy
        tiz += a_i * cz
        tjx += a_j * cx
        tjy += a_j * cy
        tjz += a_j * cz
    return fx, fy, fz, tix, tiy, tiz, tjx, tjy, tjz


@nb.njit(cache=True, inline="always")
def _set_drag_rows(x, radius, mass_dt, i, y):
    """y[i] = (M/dt + R_S)_ii x[i]: the diagonal part of one sphere's rows."""
    ct = law.translational_drag(radius[i]) + mass_dt[i, 0]
    cr = law.rotational_drag(radius[i]) + mass_dt[i, 1]
    y[i, 0] = ct * x[i, 0]
    y[i, 1] = ct * x[i, 1]
    y[i, 2] = ct * x[i, 2]
    y[i, 3] = cr * x[i, 3]
    y[i, 4] = cr * x[i, 4]
    y[i, 5] = cr * x[i, 5]


@nb.njit(cache=True, inline="always")
def _add_pair_rows(x, radius, act_k, act, pairs, p, y):
    """y += the rows of active pair ``p`` (R_L + dt K_C) applied to x."""
    k = act_k[p]
    i = pairs[0, k]
    j = pairs[1, k]
    fx, fy, fz, tix, tiy, tiz, tjx, tjy, tjz = pair_response(
        act[p],
        radius[i],
        radius[j],
        x[i, 0] - x[j, 0],
        x[i, 1] - x[j, 1],
        x[i, 2] - x[j, 2],
        x[i, 3],
        x[i, 4],
        x[i, 5],
        x[j, 3],
        x[j, 4],
        x[j, 5],
    )
    law.add_pair_force(y, j, i, fx, fy, fz)  # y = -F: minus the force on i
    y[i, 3] -= tix
    y[i, 4] -= tiy
    y[i, 5] -= tiz
    y[j, 3] -= tjx
    y[j, 4] -= tjy
    y[j, 5] -= tjz


@nb.njit(cache=True)
def apply_resistance(x, radius, mass_dt, act_k, act, m, pairs, y):
    """y = (M/dt + R_S + R_L + dt K_C) x for the (N, 6) velocity array x = (u, w)."""
    for i in range(x.shape[0]):
        _set_drag_rows(x, radius, mass_dt, i, y)
    for p in range(m):
        _add_pair_rows(x, radius, act_k, act, pairs, p, y)


@nb.njit(cache=True)
def build_rhs(pos, radius, box, gdot, act_k, act, m, pairs, b):
    """Right-hand side: drag towards the imposed flow, Lees-Edwards offsets, explicit forces."""
    n = pos.shape[0]
    half = 0.5 * box
    for i in range(n):
        a = radius[i]
        b[i, 0] = law.translational_drag(a) * gdot * (pos[i, 1] - half)
        b[i, 1] = 0.0
        b[i, 2] = 0.0
        b[i, 3] = 0.0
        b[i, 4] = 0.0
        b[i, 5] = -law.rotational_drag(a) * 0.5 * gdot
    for p in range(m):
        k = act_k[p]
        i = pairs[0, k]
        j = pairs[1, k]
        row = act[p]
        fx = row[A_FN] + row[A_FT]
        fy = row[A_FN + 1] + row[A_FT + 1]
        fz = row[A_FN + 2] + row[A_FT + 2]
        a_i = radius[i]
        a_j = radius[j]
        # tangential explicit force exerts n x F_t torques on both spheres
        tx, ty, tz = law.cross(
            row[A_NX], row[A_NY], row[A_NZ], row[A_FT], row[A_FT + 1], row[A_FT + 2]
        )
        b[i, 3] += a_i * tx
        b[i, 4] += a_i * ty
        b[i, 5] += a_i * tz
        b[j, 3] += a_j * tx
        b[j, 4] += a_j * ty
        b[j, 5] += a_j * tz
        if row[A_OFF] != 0.0:
            # j's image moves with the extra velocity A_OFF along x
            ox, oy, oz, oix, oiy, oiz, ojx, ojy, ojz = pair_response(
                row, a_i, a_j, -row[A_OFF], 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
            )
            fx += ox
            fy += oy
            fz += oz
            b[i, 3] += oix
            b[i, 4] += oiy
            b[i, 5] += oiz
            b[j, 3] += ojx
            b[j, 4] += ojy
            b[j, 5] += ojz
        law.add_pair_force(b, i, j, fx, fy, fz)


#: ``control`` values of the preconditioner (stage.C_PRECONDITIONER)
PC_BLOCK_JACOBI = 0
PC_INCOMPLETE_CHOLESKY = 1
#: Pairs whose normal resistance X_A + dt k_n is below this many Stokes drags 6 pi a of the
#: smaller sphere stay out of the incomplete factor (their share of the pivots is kept). Near
#: pairs and contacts carry the ill-conditioning; the many distant ones cost work in every
#: iteration and buy almost nothing. Chosen by a one-off scan on the pre-sheared N = 500
#: contact state at 400 steps per period (not a shipped benchmark): 161 CG iterations per
#: step with every pair kept, 165 / 167 / 169 / 245 with the pairs above 20 / 35 / 50 / 200
#: drags, 404 for block Jacobi; the step's CPU was lowest between 20 and 50 (16-17 ms, against
#: 26 ms with every pair and 33 ms for block Jacobi, before the pivots were stored inverted).
DROP_BELOW_DRAGS = 30.0


@nb.njit(cache=True)
def assemble_blocks(radius, mass_dt, act_k, act, m, pairs, precond):
    """The matrix in 6x6 blocks: diagonal blocks A_ii and, per active pair i < j, A_ji.

    ``precond`` (layout.PRECOND_FIELDS): diag (N, 6, 6) receives A_ii; the pairs kept in the
    pattern (normal resistance at least ``drop_below`` Stokes drags, :func:`_kept`) are sorted
    by their first sphere i, off[q] = A_ji and col[q] = j for q in start[i]:start[i + 1].
    A_ij = A_ji^T (the matrix is symmetric), so the lower triangle is the whole matrix.
    """
    diag, off, col, start, _, drop_below = precond
    n = radius.shape[0]
    weakest = drop_below[0]
    diag[:] = 0.0
    for i in range(n):
        a = radius[i]
        for c in range(3):
            diag[i, c, c] = law.translational_drag(a) + mass_dt[i, 0]
            diag[i, c + 3, c + 3] = law.rotational_drag(a) + mass_dt[i, 1]
    # counting sort of the active pairs by i (act_k is ascending, so this keeps j ascending)
    start[:] = 0
    for p in range(m):
        i = pairs[0, act_k[p]]
        j = pairs[1, act_k[p]]
        if _kept(act[p], radius[i], radius[j], weakest):
            start[i + 1] += 1
    for i in range(n):
        start[i + 1] += start[i]
    fill = start[:n].copy()
    e = np.zeros(6)
    dropped = np.empty((6, 6))
    for p in range(m):
        k = act_k[p]
        i = pairs[0, k]
        j = pairs[1, k]
        a_i = radius[i]
        a_j = radius[j]
        row = act[p]
        if _kept(row, a_i, a_j, weakest):
            blk = off[fill[i]]
            col[fill[i]] = j
            fill[i] += 1
        else:
            blk = dropped
        for c in range(6):
            e[:] = 0.0
            e[c] = 1.0
            # unit velocity of sphere i: column c of the (i, i) and (j, i) blocks
            fx, fy, fz, tix, tiy, tiz, tjx, tjy, tjz = pair_response(
                row, a_i, a_j, e[0], e[1], e[2], e[3], e[4], e[5], 0.0, 0.0, 0.0
            )
            diag[i, 0, c] -= fx
            diag[i, 1, c] -= fy
            diag[i, 2, c] -= fz
            diag[i, 3, c] -= tix
            diag[i, 4, c] -= tiy
            diag[i, 5, c] -= tiz
            blk[0, c] = fx
            blk[1, c] = fy
            blk[2, c] = fz
            blk[3, c] = -tjx
            blk[4, c] = -tjy
            blk[5, c] = -tjz
            # unit velocity of sphere j: column c of the (j, j) block
            fx, fy, fz, _, _, _, tjx, tjy, tjz = pair_response(
                row, a_i, a_j, -e[0], -e[1], -e[2], 0.0, 0.0, 0.0, e[3], e[4], e[5]
            )
            diag[j, 0, c] += fx
            diag[j, 1, c] += fy
            diag[j, 2, c] += fz
            diag[j, 3, c] -= tjx
            diag[j, 4, c] -= tjy
            diag[j, 5, c] -= tjz


@nb.njit(cache=True, inline="always")
def _kept(row, a_i, a_j, weakest):
    """Whether an active pair's off-diagonal block enters the incomplete factor."""
    return row[A_RES] + row[A_KN_DT] >= weakest * law.translational_drag(min(a_i, a_j))


@nb.njit(cache=True)
def factor_preconditioner(radius, mass_dt, act_k, act, m, pairs, precond, kind):
    """Build the preconditioner of the matrix over the active pairs.

    ``kind`` PC_INCOMPLETE_CHOLESKY: the block incomplete Cholesky factor L (A ~ L L^T, no
    fill beyond the pair pattern, spheres in index order), which keeps the long-range
    coupling of the lubrication network that the block-Jacobi preconditioner drops. A pivot
    block that is not positive definite (incomplete factorisations of matrices that are not
    M-matrices can break down) falls back to block Jacobi for this factorisation.
    PC_BLOCK_JACOBI: Cholesky factors of the 6x6 diagonal blocks only.
    Returns the kind built (stored in ``precond``'s kind), or -1 if even a diagonal block
    is not positive definite. On return ``diag`` holds the inverses L_ii^-1 of the pivot
    factors (lower triangular; upper triangle zero): the solves then multiply, and do not
    divide, in every CG iteration.
    """
    diag, off, col, start, built, _ = precond
    assemble_blocks(radius, mass_dt, act_k, act, m, pairs, precond)
    built[0] = -1
    if kind == PC_INCOMPLETE_CHOLESKY:
        if incomplete_cholesky(diag, off, col, start):
            built[0] = PC_INCOMPLETE_CHOLESKY
        else:
            # a breakdown is rare: assemble again rather than keep a copy of every pivot
            assemble_blocks(radius, mass_dt, act_k, act, m, pairs, precond)
    if built[0] < 0:
        for i in range(diag.shape[0]):
            if not _cholesky6(diag[i]):
                return -1
        built[0] = PC_BLOCK_JACOBI
    scratch = np.empty((6, 6))
    for i in range(diag.shape[0]):
        _invert_lower6(diag[i], scratch)
    return built[0]


@nb.njit(cache=True)
def _invert_lower6(b, x):
    """b <- b^-1 for the lower triangle of a 6x6 block (its upper triangle is ignored and
    zeroed); ``x`` is a 6x6 scratch."""
    x[:] = 0.0
    for c in range(6):
        x[c, c] = 1.0 / b[c, c]
        for r in range(c + 1, 6):
            s = 0.0
            for q in range(c, r):
                s += b[r, q] * x[q, c]
            x[r, c] = -s / b[r, r]
    b[:] = x


@nb.njit(cache=True)
def incomplete_cholesky(diag, off, col, start):
    """Right-looking block IC(0) in place: diag[k] <- L_kk, off[q] <- L_jk (j = col[q]);
    the pattern as :func:`assemble_blocks` leaves it.

    Updates that would fill a block outside the pair pattern are dropped.
    Returns False at a pivot block that is not positive definite."""
    n = diag.shape[0]
    for k in range(n):
        lkk = diag[k]
        if not _cholesky6(lkk):
            return False
        for q in range(start[k], start[k + 1]):
            _solve_right_lt(lkk, off[q])  # L_ik = W_ik L_kk^-T
        for q in range(start[k], start[k + 1]):
            i = col[q]
            lik = off[q]
            _subtract_abt(diag[i], lik, lik)
            for r in range(q + 1, start[k + 1]):
                j = col[r]
                # W_ji -= L_jk L_ik^T where (i, j) is a pair of the pattern
                lo, hi = (i, j) if i < j else (j, i)
                for s in range(start[lo], start[lo + 1]):
                    if col[s] == hi:
                        if i < j:
                            _subtract_abt(off[s], off[r], lik)
                        else:
                            _subtract_abt(off[s], lik, off[r])
                        break
    return True


@nb.njit(cache=True, inline="always")
def _subtract_abt(c, a, b):
    """c -= a b^T for 6x6 blocks."""
    for r in range(6):
        for s in range(6):
            acc = 0.0
            for t in range(6):
                acc += a[r, t] * b[s, t]
            c[r, s] -= acc


@nb.njit(cache=True, inline="always")
def _solve_right_lt(lkk, w):
    """w <- w L^-T for a lower-triangular factor L: each row x of w solves L x^T = w_row^T."""
    for r in range(6):
        for c in range(6):
            s = w[r, c]
            for q in range(c):
                s -= lkk[c, q] * w[r, q]
            w[r, c] = s / lkk[c, c]


@nb.njit(cache=True)
def _cholesky6(b):
    """In-place lower Cholesky factor of one symmetric 6x6 block (read symmetrised: the
    rounding of its two triangles may differ); False if it is not positive definite."""
    for c in range(6):
        s = b[c, c]
        for q in range(c):
            s -= b[c, q] * b[c, q]
        if s <= 0.0:
            return False
        d = math.sqrt(s)
        b[c, c] = d
        for r in range(c + 1, 6):
            s = 0.5 * (b[r, c] + b[c, r])
            for q in range(c):
                s -= b[r, q] * b[c, q]
            b[r, c] = s / d
    return True


@nb.njit(cache=True, inline="always")
def _lower_solve(inv, v, out):
    """out = L^-1 v for one 6x6 block, from ``inv`` = L^-1 (lower triangular)."""
    for c in range(6):
        s = 0.0
        for q in range(c + 1):
            s += inv[c, q] * v[q]
        out[c] = s


@nb.njit(cache=True, inline="always")
def _upper_solve(inv, v, out):
    """out = L^-T v for one 6x6 block, from ``inv`` = L^-1; ``out`` must not alias ``v``."""
    for c in range(6):
        s = 0.0
        for q in range(c, 6):
            s += inv[q, c] * v[q]
        out[c] = s


@nb.njit(cache=True, inline="always")
def _precondition(precond, r, z):
    """z = (L L^T)^-1 r with the factor of :func:`factor_preconditioner`."""
    diag, off, col, start, built, _ = precond
    n = r.shape[0]
    tmp = np.empty(6)
    if built[0] != PC_INCOMPLETE_CHOLESKY:
        for i in range(n):
            _lower_solve(diag[i], r[i], tmp)
            _upper_solve(diag[i], tmp, z[i])
        return
    z[:] = r
    # forward: L y = r, each solved block pushed to the later spheres it couples to
    for i in range(n):
        _lower_solve(diag[i], z[i], tmp)
        for c in range(6):
            z[i, c] = tmp[c]
        for q in range(start[i], start[i + 1]):
            j = col[q]
            blk = off[q]
            for rr in range(6):
                acc = 0.0
                for c in range(6):
                    acc += blk[rr, c] * tmp[c]
                z[j, rr] -= acc
    # backward: L^T z = y, each block pulling from the later spheres already solved
    for i in range(n - 1, -1, -1):
        for c in range(6):
            tmp[c] = z[i, c]
        for q in range(start[i], start[i + 1]):
            j = col[q]
            blk = off[q]
            for c in range(6):
                acc = 0.0
                for rr in range(6):
                    acc += blk[rr, c] * z[j, rr]
                tmp[c] -= acc
        _upper_solve(diag[i], tmp, z[i])


@nb.njit(cache=True)
def _factor_pending(radius, mass_dt, act_k, act, m, pairs, precond):
    """Build the preconditioner that a solve asked for and that is still pending (its kind
    + 1 in ``built[1]``). False if the factorisation fails, or if none was ever built."""
    _, _, _, _, built, _ = precond
    if built[1] > 0:
        kind = built[1] - 1
        built[1] = 0
        return factor_preconditioner(radius, mass_dt, act_k, act, m, pairs, precond, kind) >= 0
    return built[0] >= 0


@nb.njit(cache=True)
def solve_velocities(
    radius, mass_dt, act_k, act, m, pairs, b, x, precond, tol, maxiter, work, refactor, lazy
):
    """Preconditioned CG for (M/dt + R_S + R_L + dt K_C) x = b, warm-started from ``x``.

    ``refactor``: 0 reuses the preconditioner of the previous call (any symmetric positive
    definite preconditioner keeps CG exact, and within one step the matrix changes too
    little for a fresh factorisation to pay off); otherwise the kind to build
    (PC_BLOCK_JACOBI + 1 or PC_INCOMPLETE_CHOLESKY + 1). ``lazy``: a factorisation asked
    for waits until a solve needs a CG iteration (a warm start that already meets ``tol``
    needs none); it is then built from that solve's matrix, the latest. ``work`` (4, N, 6)
    holds the CG vectors; on return work[0] is the residual b - A x.
    Returns (iterations, relative residual); iterations = -1 if not converged, or if no
    preconditioner was ever built when one is needed.
    """
    r = work[0]
    z = work[1]
    p = work[2]
    q = work[3]
    _, _, _, _, built, _ = precond
    if refactor > 0:
        built[1] = refactor
    if not lazy and not _factor_pending(radius, mass_dt, act_k, act, m, pairs, precond):
        return -1, np.inf
    n = b.shape[0]
    apply_resistance(x, radius, mass_dt, act_k, act, m, pairs, q)
    b2 = 0.0
    r2 = 0.0
    for i in range(n):
        for c in range(6):
            b2 += b[i, c] * b[i, c]
            r[i, c] = b[i, c] - q[i, c]
            r2 += r[i, c] * r[i, c]
    if b2 == 0.0:
        x[:] = 0.0
        r[:] = 0.0
        return 0, 0.0
    b_norm = math.sqrt(b2)
    res = math.sqrt(r2) / b_norm
    if res <= tol:
        return 0, res
    if not _factor_pending(radius, mass_dt, act_k, act, m, pairs, precond):
        return -1, np.inf
    _precondition(precond, r, z)
    rz = 0.0
    for i in range(n):
        for c in range(6):
            p[i, c] = z[i, c]
            rz += r[i, c] * z[i, c]
    it = 0
    while res > tol:
        if it >= maxiter:
            return -1, res
        apply_resistance(p, radius, mass_dt, act_k, act, m, pairs, q)
        pq = 0.0
        for i in range(n):
            for c in range(6):
                pq += p[i, c] * q[i, c]
        alpha = rz / pq
        r2 = 0.0
        for i in range(n):
            for c in range(6):
                x[i, c] += alpha * p[i, c]
                r[i, c] -= alpha * q[i, c]
                r2 += r[i, c] * r[i, c]
        res = math.sqrt(r2) / b_norm
        _precondition(precond, r, z)
        rz_new = 0.0
        for i in range(n):
            for c in range(6):
                rz_new += r[i, c] * z[i, c]
        beta = rz_new / rz
        for i in range(n):
            for c in range(6):
                p[i, c] = z[i, c] + beta * p[i, c]
        rz = rz_new
        it += 1
    return it, res
