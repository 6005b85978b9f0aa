"""Overdamped (St -> 0) integrator with implicit contact springs and adaptive steps.

Each step solves the force balance of every sphere for the velocities V = (u_i, w_i):

    (R_S + R_L + dt K_C) V = R_S V_inf - sum_p R_p V_off,p + F_C(x_n) + F_A(x_n)

R_S: one-body Stokes drag; R_L: the pair lubrication resistance (model.md §3); K_C: the
stiffness of the contact springs (normal k_n n n on the relative translation, tangential k_t on
the contact-point slip of sticking contacts), so that the contact forces are evaluated at the
end of the step, F_C(x_n) + dt K_C V (backward Euler in the springs): the step is not limited by
k_n or k_t. V_off,p carries the Lees-Edwards velocity offset of pairs across the sheared faces.
Coulomb sliding is enforced by an active-set iteration: a contact whose trial tangential force
exceeds mu_c |F_n| is re-solved with the tangential spring replaced by the sliding force.

The matrix is symmetric positive definite (drag is diagonal and positive, the pair terms are
positive semi-definite), so the solve is preconditioned conjugate gradients (6x6 block Jacobi,
warm-started from the last velocities), matrix-free over the pair list, fully compiled.

Positions advance by x_{n+1} = x_n + dt u (first order). The step is adapted so that no sphere
moves (non-affinely) by more than ``tol * a_1`` and no gap closes by more than
``tol * max(h, h_inner)`` per step, and always lands exactly on the end of the interval.

Energy balance (docs/energy_balance.md): after each stage's solve :func:`stage_power` evaluates
the power input and the dissipation at the stage's velocities; the step adds their trapezoid
average times dt to the accumulator, plus the Coulomb dissipation of sliding contacts.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from sheared.kernels import forces as kf
from sheared.kernels.lees_edwards import pair_vector, wrap_into_box
from sheared.kernels.verlet import (
    lees_edwards_shift,
    refresh_pair_list,
    shear_rate,
)

# Columns of the active-pair float table.
A_NX = 0
A_NY = 1
A_NZ = 2
A_GAP = 3
A_OFF = 4  # Lees-Edwards x-velocity offset of j's image
A_KN_DT = 5  # implicit normal stiffness times dt (0 if not touching)
A_KT_DT = 6  # implicit tangential stiffness times dt (0 unless a sticking frictional contact)
A_RES = 7  # 7 lubrication scalars (X_A ... Y_C_jj), zero when lubrication is off
A_FN = 14  # explicit normal spring + van der Waals force on i (3)
A_FT = 17  # explicit tangential force on i (3): -k_t xi (stick) or the sliding force
A_KN = 20  # k_n when touching (for the sliding test)
N_ACOL = 21

# Indices of the integrator control vector.
C_TOL = 0
C_DT_MAX = 1
C_DT_MIN = 2
C_CG_TOL = 3
C_CG_MAXITER = 4
N_CONTROL = 5

# Integrator statistics vector (accumulated by the caller over a sample).
I_STEPS = 0
I_CG_ITERS = 1
I_RESOLVES = 2
I_SLIDES = 3
I_DT_MIN = 4
I_DT_MAX = 5
I_LAST_DT = 6
I_MAX_RESIDUAL = 7
N_ISTAT = 8

STATUS_CG_FAILED = 4
STATUS_STEP_TOO_SMALL = 5


@nb.njit(cache=True)
def collect_pairs(
    pos,
    radius,
    species,
    lub_table,
    pairs,
    n_pairs,
    stretch,
    touching,
    shift,
    u_shift,
    params,
    flags,
    act_k,
    act,
    diag,
    active,
    gap_override,
    energy,
    attraction,
    special,
):
    """Geometry, resistances and explicit forces of every pair with gap < h_outer.

    ``gap_override[k]``, where finite, replaces the geometric gap of pair k (the corrector
    stage passes first-order predicted gaps, see :func:`advance_implicit`). Tangential
    stretches are projected onto the current tangent plane (and reset for new contacts). The
    stretch of a contact found open is cleared, its energy added to ``energy[E_FRICTION]``.
    For the energy balance (:func:`stage_power`) ``attraction`` (N, 3) receives the net van der
    Waals force on each sphere and ``special`` the active rows that are contacts or cross the
    sheared faces (``special[0]`` = their number, the rows in ``special[1:]``).
    Returns the number of active pairs written to ``act_k`` / ``act``.
    """
    box = params[kf.P_BOX]
    h_inner = params[kf.P_H_INNER]
    h_outer = params[kf.P_H_OUTER]
    hamaker = params[kf.P_HAMAKER]
    eps2 = params[kf.P_EPS2]
    k_n = params[kf.P_KN]
    k_t = params[kf.P_KT]
    use_lub = (flags & kf.USE_LUBRICATION) != 0
    use_contact = (flags & kf.USE_CONTACT) != 0
    use_friction = (flags & kf.USE_FRICTION) != 0
    use_vdw = (flags & kf.USE_ATTRACTION) != 0
    res = np.zeros(7)
    released = 0.0
    attraction[:] = 0.0
    n_special = 0
    m = 0
    n_contacts = 0
    for k in range(n_pairs):
        i = pairs[0, k]
        j = pairs[1, k]
        dx, dy, dz, image = pair_vector(pos, i, j, box, shift)
        dist = math.sqrt(dx * dx + dy * dy + dz * dz)
        gap = gap_override[k] if math.isfinite(gap_override[k]) else dist - radius[i] - radius[j]
        if gap >= h_outer:
            if use_friction and touching[k] != 0:
                released += _clear_stretch(stretch, k, k_t)
            touching[k] = 0
            continue
        nx = dx / dist
        ny = dy / dist
        nz = dz / dist
        row = act[m]
        row[A_NX] = nx
        row[A_NY] = ny
        row[A_NZ] = nz
        row[A_GAP] = gap
        row[A_OFF] = image * u_shift
        if use_lub:
            kf.lubrication_scalars(lub_table[species[i], species[j]], gap, h_inner, res)
            for c in range(7):
                row[A_RES + c] = res[c]
        else:
            for c in range(7):
                row[A_RES + c] = 0.0
        fnx = 0.0
        fny = 0.0
        fnz = 0.0
        row[A_FT] = 0.0
        row[A_FT + 1] = 0.0
        row[A_FT + 2] = 0.0
        row[A_KN_DT] = 0.0
        row[A_KT_DT] = 0.0
        row[A_KN] = 0.0
        if gap < diag[kf.D_MIN_GAP]:
            diag[kf.D_MIN_GAP] = gap
        if gap < 0.0:
            overlap = -gap
            n_contacts += 1
            active[i] = 1
            active[j] = 1
            if overlap > diag[kf.D_MAX_OVERLAP]:
                diag[kf.D_MAX_OVERLAP] = overlap
            if overlap > params[kf.P_LARGE_OVERLAP]:
                diag[kf.D_N_LARGE_OVERLAP] += 1
            if overlap > params[kf.P_OVERLAP_LIMIT] and diag[kf.D_BAD_I] < 0:
                diag[kf.D_BAD_I] = i
                diag[kf.D_BAD_J] = j
                diag[kf.D_BAD_VALUE] = overlap
            if use_contact:
                row[A_KN] = k_n
                fnx -= k_n * overlap * nx
                fny -= k_n * overlap * ny
                fnz -= k_n * overlap * nz
                if use_friction:
                    if touching[k] == 0:
                        stretch[k, 0] = 0.0
                        stretch[k, 1] = 0.0
                        stretch[k, 2] = 0.0
                    xn = stretch[k, 0] * nx + stretch[k, 1] * ny + stretch[k, 2] * nz
                    stretch[k, 0] -= xn * nx
                    stretch[k, 1] -= xn * ny
                    stretch[k, 2] -= xn * nz
                    row[A_FT] = -k_t * stretch[k, 0]
                    row[A_FT + 1] = -k_t * stretch[k, 1]
                    row[A_FT + 2] = -k_t * stretch[k, 2]
            touching[k] = 1
        else:
            if use_friction and touching[k] != 0:
                # A contact that opened without the active set noticing (the end-of-step gap
                # differs from its first-order estimate): clear its stretch, or a later contact
                # of the pair first seen in a corrector stage would start from it.
                released += _clear_stretch(stretch, k, k_t)
            touching[k] = 0
        if use_vdw:
            abar = 2.0 * radius[i] * radius[j] / (radius[i] + radius[j])
            fa = hamaker * abar / (12.0 * (gap * gap + eps2))
            fnx += fa * nx
            fny += fa * ny
            fnz += fa * nz
            attraction[i, 0] += fa * nx
            attraction[i, 1] += fa * ny
            attraction[i, 2] += fa * nz
            attraction[j, 0] -= fa * nx
            attraction[j, 1] -= fa * ny
            attraction[j, 2] -= fa * nz
        if image != 0 or row[A_KN] != 0.0:
            n_special += 1
            special[n_special] = m
        row[A_FN] = fnx
        row[A_FN + 1] = fny
        row[A_FN + 2] = fnz
        act_k[m] = k
        m += 1
    diag[kf.D_N_CONTACTS] = n_contacts
    energy[kf.E_FRICTION] += released
    special[0] = n_special
    return m


@nb.njit(cache=True, inline="always")
def _clear_stretch(stretch, k, k_t):
    """Zero the stretch of pair k; returns the spring energy k_t |xi|^2 / 2 it held."""
    e = 0.5 * k_t * (stretch[k, 0] ** 2 + stretch[k, 1] ** 2 + stretch[k, 2] ** 2)
    stretch[k, 0] = 0.0
    stretch[k, 1] = 0.0
    stretch[k, 2] = 0.0
    return e


@nb.njit(cache=True, inline="always")
def _pair_force_x(row, a_i, a_j, dux, duy, duz, un, vel, i, j):
    """The x component of the velocity-dependent pair force of :func:`_pair_response`."""
    nx = row[A_NX]
    ny = row[A_NY]
    nz = row[A_NZ]
    fx = -((row[A_RES] + row[A_KN_DT]) * un * nx + row[A_RES + 1] * (dux - un * nx))
    fx += row[A_RES + 2] * (vel[i, 4] * nz - vel[i, 5] * ny)
    fx += row[A_RES + 3] * (vel[j, 4] * nz - vel[j, 5] * ny)
    kt_dt = row[A_KT_DT]
    if kt_dt > 0.0:
        wx = a_i * vel[i, 3] + a_j * vel[j, 3]
        wy = a_i * vel[i, 4] + a_j * vel[j, 4]
        wz = a_i * vel[i, 5] + a_j * vel[j, 5]
        px = dux + wy * nz - wz * ny
        pn = px * nx + (duy + wz * nx - wx * nz) * ny + (duz + wx * ny - wy * nx) * nz
        fx -= kt_dt * (px - pn * nx)
    return fx


@nb.njit(cache=True)
def stage_power(
    pos,
    vel,
    radius,
    box,
    gdot,
    act_k,
    act,
    pairs,
    params,
    flags,
    residual,
    attraction,
    special,
    rates,
    tpow,
    phase,
):
    """Powers of the energy balance at the velocities ``vel`` (N, 6) of a solved stage.

    Overwrites rates[E_INPUT ... E_INERTIAL] (forces.py indices; E_INERTIAL is zero here):
    * P_in = gdot sum_pairs [F_x r_y + (T_i + T_j)_z / 2], the pair forces and torques being
      those of the stage's force balance: lubrication, the contact springs at the end of the
      step (F_C(x) + dt K_C V, or the Coulomb force of a sliding contact) and the attraction;
    * the drag dissipation sum_i 6 pi a_i |u_i - U_inf|^2 + 8 pi a_i^3 |w_i - Omega_inf|^2;
    * the lubrication dissipation -sum_pairs (F^L . du + T^L_i . w_i + T^L_j . w_j) >= 0;
    * the power absorbed by the contacts, F_n (du . n) - F_t . v_t, and by the attraction,
      -sum_pairs F_A (du . n).
    The pair force and torque on each sphere are F^P = r - F^S, with r = ``residual`` (the
    solve's b - A V, ~0) and F^S the drag. With u' = u - U_inf, w' = w - Omega_inf and
    du = u_i - u_j - image u_sh e_x (image = +-1 for the pairs across the sheared faces):
        sum_pairs F_x r_y = -sum_i F^P_x (y_i - L/2) + L sum_pairs image F_x,
        P_in + sum_pairs (F . du + T_i . w_i + T_j . w_j) = sum_i (F^P . u' + T^P . w')
                                                          = D_drag + sum_i r . V',
        sum_pairs F_A . du = sum_i F^A_i . u_i - u_sh sum_pairs image F_A,x,
    so the lubrication dissipation follows from the contact and attraction parts and only
    the contacts and the pairs across the faces (``special``, from :func:`collect_pairs`, with
    the net attraction on each sphere in ``attraction``) are visited: the memory traffic of a
    pass over all pairs would cost as much as a conjugate-gradient iteration. The balance
    P_in = D_drag + D_lub + W_contact + W_vdw then holds up to the residual's power sum r . V'.
    ``tpow[k, phase]`` receives the tangential power -F_t . v_t of contact k; with phase 0
    also ``tpow[k, 2]`` = 1 if the contact slides in this stage, else 0 (other pairs: unset).
    """
    half = 0.5 * box
    k_n = params[kf.P_KN]
    use_friction = (flags & kf.USE_FRICTION) != 0
    u_shift = gdot * box
    w_contact = 0.0
    image_fx = 0.0
    image_fa = 0.0
    for q in range(special[0]):
        p = special[1 + q]
        row = act[p]
        k = act_k[p]
        i = pairs[0, k]
        j = pairs[1, k]
        a_i = radius[i]
        a_j = radius[j]
        nx = row[A_NX]
        ny = row[A_NY]
        nz = row[A_NZ]
        dux = vel[i, 0] - vel[j, 0] - row[A_OFF]
        duy = vel[i, 1] - vel[j, 1]
        duz = vel[i, 2] - vel[j, 2]
        un = dux * nx + duy * ny + duz * nz
        power_t = 0.0
        slides = 0.0
        spring = 0.0  # explicit normal spring force magnitude held in A_FN
        if row[A_KN] != 0.0 and row[A_KT_DT] != -2.0:
            spring = k_n * (-row[A_GAP])
            w_contact += (spring + row[A_KN_DT] * un) * un
            if use_friction:
                wx = a_i * vel[i, 3] + a_j * vel[j, 3]
                wy = a_i * vel[i, 4] + a_j * vel[j, 4]
                wz = a_i * vel[i, 5] + a_j * vel[j, 5]
                sx = dux + wy * nz - wz * ny
                sy = duy + wz * nx - wx * nz
                sz = duz + wx * ny - wy * nx
                sn = sx * nx + sy * ny + sz * nz
                sx -= sn * nx
                sy -= sn * ny
                sz -= sn * nz
                power_t = -(row[A_FT] * sx + row[A_FT + 1] * sy + row[A_FT + 2] * sz)
                kt_dt = row[A_KT_DT]
                if kt_dt > 0.0:
                    power_t += kt_dt * (sx * sx + sy * sy + sz * sz)
                elif kt_dt == -1.0:
                    slides = 1.0
                w_contact += power_t
        if phase == 0:
            tpow[k, 0] = power_t
            tpow[k, 2] = slides
        else:
            tpow[k, 1] = power_t
        if row[A_OFF] != 0.0:
            # across the sheared faces (image = A_OFF / u_shift): the pair's total x force
            image = round(row[A_OFF] / u_shift)
            fx = _pair_force_x(row, a_i, a_j, dux, duy, duz, un, vel, i, j)
            image_fx += image * (fx + row[A_FN] + row[A_FT])
            image_fa += image * (row[A_FN] + spring * nx)  # A_FN = (F_A - spring) n
    d_drag = 0.0
    residual_power = 0.0
    moment = 0.0
    attraction_power = 0.0
    for i in range(pos.shape[0]):
        a = radius[i]
        ct = 6.0 * math.pi * a
        cr = 8.0 * math.pi * a * a * a
        yc = pos[i, 1] - half
        ux = vel[i, 0] - gdot * yc
        wz = vel[i, 5] + 0.5 * gdot
        r = residual[i]
        # one addition per accumulator and sphere: the sums are latency bound
        d_drag += ct * (ux * ux + vel[i, 1] ** 2 + vel[i, 2] ** 2) + cr * (
            vel[i, 3] ** 2 + vel[i, 4] ** 2 + wz * wz
        )
        residual_power += (r[0] * ux + r[1] * vel[i, 1] + r[2] * vel[i, 2]) + (
            r[3] * vel[i, 3] + r[4] * vel[i, 4] + r[5] * wz
        )
        moment += 0.5 * (r[5] + cr * wz) - (r[0] + ct * ux) * yc
        attraction_power += (
            attraction[i, 0] * vel[i, 0]
            + attraction[i, 1] * vel[i, 1]
            + attraction[i, 2] * vel[i, 2]
        )
    w_vdw = u_shift * image_fa - attraction_power
    p_in = gdot * (moment + box * image_fx)
    rates[kf.E_INPUT] = p_in
    rates[kf.E_DRAG] = d_drag
    rates[kf.E_LUB] = p_in - d_drag - residual_power - w_contact - w_vdw
    rates[kf.E_CONTACT] = w_contact
    rates[kf.E_VDW] = w_vdw
    rates[kf.E_INERTIAL] = 0.0


@nb.njit(cache=True, inline="always")
def _pair_response(row, a_i, a_j, dux, duy, duz, wix, wiy, wiz, wjx, wjy, wjz):
    """Velocity-dependent force on i and torques on i and j of one active pair.

    Lubrication (model.md §3) plus the implicit spring increments dt K_C of a touching pair;
    linear in (du, w_i, w_j) with du = u_i - u_j. Written out in scalars because it is the
    innermost operation of every conjugate-gradient iteration.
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
    fx += y_b_ii * (wiy * nz - wiz * ny) + y_b_ji * (wjy * nz - wjz * ny)
    fy += y_b_ii * (wiz * nx - wix * nz) + y_b_ji * (wjz * nx - wjx * nz)
    fz += y_b_ii * (wix * ny - wiy * nx) + y_b_ji * (wjx * ny - wjy * nx)
    dnx = duy * nz - duz * ny
    dny = duz * nx - dux * nz
    dnz = dux * ny - duy * nx
    sx = y_c_ii * wix + y_c_ij * wjx
    sy = y_c_ii * wiy + y_c_ij * wjy
    sz = y_c_ii * wiz + y_c_ij * wjz
    sn = sx * nx + sy * ny + sz * nz
    tix = -y_b_ii * dnx - (sx - sn * nx)
    tiy = -y_b_ii * dny - (sy - sn * ny)
    tiz = -y_b_ii * dnz - (sz - sn * nz)
    sx = y_c_ij * wix + y_c_jj * wjx
    sy = y_c_ij * wiy + y_c_jj * wjy
    sz = y_c_ij * wiz + y_c_jj * wjz
    sn = sx * nx + sy * ny + sz * nz
    tjx = -y_b_ji * dnx - (sx - sn * nx)
    tjy = -y_b_ji * dny - (sy - sn * ny)
    tjz = -y_b_ji * dnz - (sz - sn * nz)
    if kt_dt > 0.0:
        wx = a_i * wix + a_j * wjx
        wy = a_i * wiy + a_j * wjy
        wz = a_i * wiz + a_j * wjz
        px = dux + wy * nz - wz * ny
        py = duy + wz * nx - wx * nz
        pz = duz + wx * ny - wy * nx
        pn = px * nx + py * ny + pz * nz
        ftx = -kt_dt * (px - pn * nx)
        fty = -kt_dt * (py - pn * ny)
        ftz = -kt_dt * (pz - pn * nz)
        fx += ftx
        fy += fty
        fz += ftz
        cx = ny * ftz - nz * fty
        cy = nz * ftx - nx * ftz
        cz = nx * fty - ny * ftx
        tix += a_i * cx
        tiy += a_i * cy
        tiz += a_i * cz
        tjx += a_j * cx
        tjy += a_j * cy
        tjz += a_j * cz
    return fx, fy, fz, tix, tiy, tiz, tjx, tjy, tjz


@nb.njit(cache=True)
def apply_resistance(x, radius, act_k, act, m, pairs, y):
    """y = (R_S + R_L + dt K_C) x for the (N, 6) velocity array x = (u, w)."""
    n = x.shape[0]
    for i in range(n):
        a = radius[i]
        ct = 6.0 * math.pi * a
        cr = 8.0 * math.pi * a * a * a
        y[i, 0] = ct * x[i, 0]
        y[i, 1] = ct * x[i, 1]
        y[i, 2] = ct * x[i, 2]
        y[i, 3] = cr * x[i, 3]
        y[i, 4] = cr * x[i, 4]
        y[i, 5] = cr * x[i, 5]
    for p in range(m):
        k = act_k[p]
        i = pairs[0, k]
        j = pairs[1, k]
        fx, fy, fz, tix, tiy, tiz, tjx, tjy, tjz = _pair_response(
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
        y[i, 0] -= fx
        y[i, 1] -= fy
        y[i, 2] -= fz
        y[j, 0] += fx
        y[j, 1] += fy
        y[j, 2] += fz
        y[i, 3] -= tix
        y[i, 4] -= tiy
        y[i, 5] -= tiz
        y[j, 3] -= tjx
        y[j, 4] -= tjy
        y[j, 5] -= tjz


@nb.njit(cache=True)
def build_rhs(pos, radius, box, gdot, act_k, act, m, pairs, b):
    """Right-hand side: drag towards the imposed flow, Lees-Edwards offsets, explicit forces."""
    n = pos.shape[0]
    half = 0.5 * box
    for i in range(n):
        a = radius[i]
        b[i, 0] = 6.0 * math.pi * a * gdot * (pos[i, 1] - half)
        b[i, 1] = 0.0
        b[i, 2] = 0.0
        b[i, 3] = 0.0
        b[i, 4] = 0.0
        b[i, 5] = -8.0 * math.pi * a * a * a * 0.5 * gdot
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
        nx = row[A_NX]
        ny = row[A_NY]
        nz = row[A_NZ]
        tx = ny * row[A_FT + 2] - nz * row[A_FT + 1]
        ty = nz * row[A_FT] - nx * row[A_FT + 2]
        tz = nx * row[A_FT + 1] - ny * row[A_FT]
        b[i, 3] += a_i * tx
        b[i, 4] += a_i * ty
        b[i, 5] += a_i * tz
        b[j, 3] += a_j * tx
        b[j, 4] += a_j * ty
        b[j, 5] += a_j * tz
        if row[A_OFF] != 0.0:
            # j's image moves with the extra velocity A_OFF along x
            ox, oy, oz, oix, oiy, oiz, ojx, ojy, ojz = _pair_response(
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
        b[i, 0] += fx
        b[i, 1] += fy
        b[i, 2] += fz
        b[j, 0] -= fx
        b[j, 1] -= fy
        b[j, 2] -= fz


@nb.njit(cache=True)
def block_preconditioner(radius, act_k, act, m, pairs, blocks):
    """Cholesky factors of the 6x6 diagonal blocks of the matrix, one per sphere."""
    n = radius.shape[0]
    blocks[:] = 0.0
    for i in range(n):
        a = radius[i]
        for c in range(3):
            blocks[i, c, c] = 6.0 * math.pi * a
            blocks[i, c + 3, c + 3] = 8.0 * math.pi * a * a * a
    e = np.zeros(6)
    for p in range(m):
        k = act_k[p]
        i = pairs[0, k]
        j = pairs[1, k]
        a_i = radius[i]
        a_j = radius[j]
        row = act[p]
        for col in range(6):
            e[:] = 0.0
            e[col] = 1.0
            # unit velocity of sphere i: column col of the (i, i) block
            fx, fy, fz, tix, tiy, tiz, _, _, _ = _pair_response(
                row, a_i, a_j, e[0], e[1], e[2], e[3], e[4], e[5], 0.0, 0.0, 0.0
            )
            blocks[i, 0, col] -= fx
            blocks[i, 1, col] -= fy
            blocks[i, 2, col] -= fz
            blocks[i, 3, col] -= tix
            blocks[i, 4, col] -= tiy
            blocks[i, 5, col] -= tiz
            # unit velocity of sphere j: column col of the (j, j) block
            fx, fy, fz, _, _, _, tjx, tjy, tjz = _pair_response(
                row, a_i, a_j, -e[0], -e[1], -e[2], 0.0, 0.0, 0.0, e[3], e[4], e[5]
            )
            blocks[j, 0, col] += fx
            blocks[j, 1, col] += fy
            blocks[j, 2, col] += fz
            blocks[j, 3, col] -= tjx
            blocks[j, 4, col] -= tjy
            blocks[j, 5, col] -= tjz
    for i in range(n):
        b = blocks[i]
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
def _precondition(blocks, r, z):
    n = r.shape[0]
    tmp = np.empty(6)
    for i in range(n):
        b = blocks[i]
        for c in range(6):
            s = r[i, c]
            for q in range(c):
                s -= b[c, q] * tmp[q]
            tmp[c] = s / b[c, c]
        for c in range(5, -1, -1):
            s = tmp[c]
            for q in range(c + 1, 6):
                s -= b[q, c] * z[i, q]
            z[i, c] = s / b[c, c]


@nb.njit(cache=True)
def solve_velocities(radius, act_k, act, m, pairs, b, x, blocks, tol, maxiter, work, refactor):
    """Preconditioned CG for (R_S + R_L + dt K_C) x = b, warm-started from ``x``.

    With ``refactor`` False the block preconditioner of the previous call is reused: any
    symmetric positive definite preconditioner keeps CG exact, and within one step the
    matrix changes too little for a fresh factorisation to pay off.
    Returns (iterations, relative residual); iterations = -1 if not converged.
    """
    r = work[0]
    z = work[1]
    p = work[2]
    q = work[3]
    if refactor and not block_preconditioner(radius, act_k, act, m, pairs, blocks):
        return -1, np.inf
    n = b.shape[0]
    apply_resistance(x, radius, act_k, act, m, pairs, q)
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
    _precondition(blocks, r, z)
    rz = 0.0
    for i in range(n):
        for c in range(6):
            p[i, c] = z[i, c]
            rz += r[i, c] * z[i, c]
    res = math.sqrt(r2) / b_norm
    it = 0
    while res > tol:
        if it >= maxiter:
            return -1, res
        apply_resistance(p, radius, act_k, act, m, pairs, q)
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
        _precondition(blocks, r, z)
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


@nb.njit(cache=True)
def _set_spring_terms(act, act_k, m, dt, k_t, use_friction, stretch):
    """Implicit spring stiffnesses for step dt: every contact closed, every one sticking."""
    for p in range(m):
        row = act[p]
        if row[A_KT_DT] == -2.0:
            # re-close a contact opened by a previous attempt with another dt
            overlap = -row[A_GAP]
            row[A_FN] -= row[A_KN] * overlap * row[A_NX]
            row[A_FN + 1] -= row[A_KN] * overlap * row[A_NY]
            row[A_FN + 2] -= row[A_KN] * overlap * row[A_NZ]
        row[A_KN_DT] = row[A_KN] * dt
        if use_friction and row[A_KN] != 0.0:
            k = act_k[p]
            row[A_KT_DT] = k_t * dt
            row[A_FT] = -k_t * stretch[k, 0]
            row[A_FT + 1] = -k_t * stretch[k, 1]
            row[A_FT + 2] = -k_t * stretch[k, 2]
        else:
            row[A_KT_DT] = 0.0


@nb.njit(cache=True)
def _slip_and_normal(row, a_i, a_j, vel, i, j, dt):
    """Relative normal velocity du.n and contact-point slip (true image velocities)."""
    nx = row[A_NX]
    ny = row[A_NY]
    nz = row[A_NZ]
    dux = vel[i, 0] - vel[j, 0] - row[A_OFF]
    duy = vel[i, 1] - vel[j, 1]
    duz = vel[i, 2] - vel[j, 2]
    un = dux * nx + duy * ny + duz * nz
    wx = a_i * vel[i, 3] + a_j * vel[j, 3]
    wy = a_i * vel[i, 4] + a_j * vel[j, 4]
    wz = a_i * vel[i, 5] + a_j * vel[j, 5]
    sx = dux + wy * nz - wz * ny
    sy = duy + wz * nx - wx * nz
    sz = duz + wx * ny - wy * nx
    sn = sx * nx + sy * ny + sz * nz
    return un, sx - sn * nx, sy - sn * ny, sz - sn * nz


@nb.njit(cache=True)
def _contact_check(act, act_k, m, pairs, radius, vel, stretch, dt, k_t, mu_c, use_friction):
    """Active-set update of the contacts after a solve. Returns the number of changes.

    * A contact whose overlap would be gone by the end of the step (overlap + dt du.n < 0) is
      opened: a linearised spring would otherwise pull the spheres together, but a contact
      spring cannot carry tension. Its spring and friction are removed for this step
      (A_KN_DT = 0, no explicit normal spring, marker A_KT_DT = -2).
    * A sticking contact whose trial tangential force exceeds mu_c |F_n| slides: its
      tangential spring is replaced by the Coulomb force along the trial direction
      (marker A_KT_DT = -1).
    """
    changes = 0
    for p in range(m):
        row = act[p]
        if row[A_KN] == 0.0 or row[A_KT_DT] == -2.0:
            continue
        k = act_k[p]
        i = pairs[0, k]
        j = pairs[1, k]
        un, sx, sy, sz = _slip_and_normal(row, radius[i], radius[j], vel, i, j, dt)
        overlap_end = -row[A_GAP] + dt * un
        if overlap_end < 0.0:
            overlap = -row[A_GAP]
            kn = row[A_KN]
            row[A_FN] += kn * overlap * row[A_NX]
            row[A_FN + 1] += kn * overlap * row[A_NY]
            row[A_FN + 2] += kn * overlap * row[A_NZ]
            row[A_KN_DT] = 0.0
            row[A_KT_DT] = -2.0
            row[A_FT] = 0.0
            row[A_FT + 1] = 0.0
            row[A_FT + 2] = 0.0
            changes += 1
            continue
        if not use_friction or mu_c <= 0.0 or row[A_KT_DT] <= 0.0:
            continue
        fn = row[A_KN] * overlap_end
        ftx = -k_t * (stretch[k, 0] + dt * sx)
        fty = -k_t * (stretch[k, 1] + dt * sy)
        ftz = -k_t * (stretch[k, 2] + dt * sz)
        ft = math.sqrt(ftx * ftx + fty * fty + ftz * ftz)
        limit = mu_c * fn
        if ft > limit * (1.0 + 1e-12):
            scale = limit / ft if ft > 0.0 else 0.0
            row[A_FT] = ftx * scale
            row[A_FT + 1] = fty * scale
            row[A_FT + 2] = ftz * scale
            row[A_KT_DT] = -1.0
            changes += 1
    return changes


@nb.njit(cache=True)
def _update_stretch(
    act, act_k, m, pairs, radius, vel, stretch, dt, k_t, use_friction, diag, energy
):
    """xi <- xi + dt v_t for sticking contacts, or the Coulomb-limited value for sliding ones.

    A contact opened by the active set loses its stretch; the energy it held goes to
    ``energy[E_FRICTION]``."""
    if not use_friction:
        return
    for p in range(m):
        row = act[p]
        if row[A_KN] == 0.0:
            continue
        k = act_k[p]
        if row[A_KT_DT] == -2.0:
            energy[kf.E_FRICTION] += _clear_stretch(stretch, k, k_t)
        elif row[A_KT_DT] == -1.0:
            stretch[k, 0] = -row[A_FT] / k_t
            stretch[k, 1] = -row[A_FT + 1] / k_t
            stretch[k, 2] = -row[A_FT + 2] / k_t
        else:
            i = pairs[0, k]
            j = pairs[1, k]
            _, sx, sy, sz = _slip_and_normal(row, radius[i], radius[j], vel, i, j, dt)
            stretch[k, 0] += dt * sx
            stretch[k, 1] += dt * sy
            stretch[k, 2] += dt * sz
        xi = math.sqrt(stretch[k, 0] ** 2 + stretch[k, 1] ** 2 + stretch[k, 2] ** 2)
        if xi > diag[kf.D_MAX_STRETCH]:
            diag[kf.D_MAX_STRETCH] = xi


@nb.njit(cache=True)
def _allowed_step(act, act_k, m, pairs, vel, pos, box, gdot, tol, h_inner):
    """Largest dt keeping non-affine displacements <= tol a_1 and gap changes <= tol gap."""
    n = pos.shape[0]
    half = 0.5 * box
    worst = 0.0
    for i in range(n):
        ux = vel[i, 0] - gdot * (pos[i, 1] - half)
        s = math.sqrt(ux * ux + vel[i, 1] ** 2 + vel[i, 2] ** 2)
        if s > worst:
            worst = s
    dt = np.inf if worst == 0.0 else tol / worst
    for p in range(m):
        row = act[p]
        k = act_k[p]
        i = pairs[0, k]
        j = pairs[1, k]
        closing = (
            (vel[i, 0] - vel[j, 0] - row[A_OFF]) * row[A_NX]
            + (vel[i, 1] - vel[j, 1]) * row[A_NY]
            + (vel[i, 2] - vel[j, 2]) * row[A_NZ]
        )
        # opening pairs count too: the budget is then the same on the way back, which keeps
        # the step schedule of an oscillation mirror-symmetric (see advance_implicit)
        closing = abs(closing)
        if closing > 0.0:
            limit = tol * max(row[A_GAP], h_inner) / closing
            if limit < dt:
                dt = limit
    return dt


@nb.njit(cache=True)
def _solve_stage(
    pos,
    vel,
    t,
    dt,
    radius,
    species,
    lub_table,
    params,
    flags,
    shear,
    control,
    plist,
    solver,
    diag,
    active,
    stats,
    gap_override,
    refactor,
    energy,
):
    """Collect the pairs at ``pos``, then solve the force balance for a step ``dt`` with the
    contact active set iterated to consistency (``refactor``: build a fresh preconditioner).
    Returns (status, number of active pairs)."""
    pairs, stretch, touching = plist[0], plist[2], plist[3]
    n_pairs = plist[1][0]
    act_k, act, blocks, work, rhs, attraction, special = solver
    box = params[kf.P_BOX]
    k_t = params[kf.P_KT]
    mu_c = params[kf.P_MU_C]
    use_friction = (flags & kf.USE_FRICTION) != 0
    shift, u_shift = lees_edwards_shift(t, box, shear)
    gdot = shear_rate(t, shear)
    m = collect_pairs(
        pos,
        radius,
        species,
        lub_table,
        pairs,
        n_pairs,
        stretch,
        touching,
        shift,
        u_shift,
        params,
        flags,
        act_k,
        act,
        diag,
        active,
        gap_override,
        energy,
        attraction,
        special,
    )
    if diag[kf.D_BAD_I] >= 0:
        return kf.STATUS_OVERLAP, m
    _set_spring_terms(act, act_k, m, dt, k_t, use_friction, stretch)
    for _sweep in range(10):
        build_rhs(pos, radius, box, gdot, act_k, act, m, pairs, rhs)
        iters, residual = solve_velocities(
            radius,
            act_k,
            act,
            m,
            pairs,
            rhs,
            vel,
            blocks,
            control[C_CG_TOL],
            int(control[C_CG_MAXITER]),
            work,
            refactor and _sweep == 0,
        )
        if iters < 0:
            return STATUS_CG_FAILED, m
        stats[I_CG_ITERS] += iters
        if residual > stats[I_MAX_RESIDUAL]:
            stats[I_MAX_RESIDUAL] = residual
        changes = _contact_check(
            act, act_k, m, pairs, radius, vel, stretch, dt, k_t, mu_c, use_friction
        )
        stats[I_SLIDES] += changes
        if changes == 0:
            break
    if not math.isfinite(vel[0, 0]) or not math.isfinite(vel[vel.shape[0] - 1, 5]):
        return kf.STATUS_NONFINITE, m
    return kf.STATUS_OK, m


@nb.njit(cache=True)
def _store_slip(act, act_k, m, pairs, radius, vel, dt, slip, phase):
    """slip[k] (phase 0: overwrite, 1: add) of every touching pair; untouched pairs get 0."""
    for p in range(m):
        row = act[p]
        k = act_k[p]
        if phase == 0:
            slip[k, 0] = 0.0
            slip[k, 1] = 0.0
            slip[k, 2] = 0.0
        if row[A_KN] == 0.0 or row[A_KT_DT] == -2.0:
            continue
        i = pairs[0, k]
        j = pairs[1, k]
        _, sx, sy, sz = _slip_and_normal(row, radius[i], radius[j], vel, i, j, dt)
        slip[k, 0] += sx
        slip[k, 1] += sy
        slip[k, 2] += sz


@nb.njit(cache=True)
def advance_implicit(
    t_start,
    t_end,
    dt_proposal,
    pos,
    vel,
    radius,
    species,
    lub_table,
    params,
    flags,
    shear,
    control,
    plist,
    solver,
    diag,
    active,
    stats,
    energy,
):
    """Integrate the overdamped dynamics from ``t_start`` to exactly ``t_end``.

    Heun predictor-corrector: velocities V1 at (x_n, t_n), a predicted x* = x_n + dt u1 (kept
    unwrapped so that both stages see the same images), V2 at (x*, t_{n+1}), then
    x_{n+1} = x_n + dt (u1 + u2) / 2 and likewise for the tangential stretches. Second order:
    the O(dt^2)-per-step gap drift of a forward-Euler update of rotating close pairs, which
    would open contacts spuriously, becomes O(dt^3).

    ``plist`` is the pair-list state (see :data:`sheared.kernels.verlet.PAIR_LIST_FIELDS`),
    ``solver`` the workspace (act_k, act, blocks, work, rhs, attraction, special) of
    :func:`_solve_stage`.
    ``vel`` (N, 6) holds (u, w): on entry the warm start, on exit the corrector velocities.
    Returns (status, next proposed dt). ``stats`` accumulates steps, CG iterations, re-solves,
    active-set changes and the range of steps used. ``energy`` (forces.N_ENERGY) accumulates
    the energy integrals: dt times the mean of the two stages' powers (:func:`stage_power`),
    and for each contact that slid in the step (or was opened, or capped by the Coulomb limit
    at the end of the step) its tangential work minus the change of its stretch energy.
    """
    pairs, n_pairs_box, stretch, disp = plist[0], plist[1], plist[2], plist[4]
    act_k, act, attraction, special = solver[0], solver[1], solver[5], solver[6]
    residual = solver[3][0]  # the conjugate-gradient residual b - A V of the last solve
    n = pos.shape[0]
    box = params[kf.P_BOX]
    half = 0.5 * box
    h_inner = params[kf.P_H_INNER]
    k_t = params[kf.P_KT]
    mu_c = params[kf.P_MU_C]
    use_friction = (flags & kf.USE_FRICTION) != 0
    tol = control[C_TOL]
    dt_max = control[C_DT_MAX]
    dt_min = control[C_DT_MIN]
    n_pairs = n_pairs_box[0]
    pos_pred = np.empty((n, 3))
    vel_pred = np.empty((n, 6))
    stretch_old = np.empty_like(stretch)
    slip = np.zeros_like(stretch)
    no_override = np.full(stretch.shape[0], np.inf)
    gap_pred = np.full(stretch.shape[0], np.inf)
    gap_now = np.zeros(stretch.shape[0])
    no_velocity = np.zeros((n, 3))
    tpow = np.empty((stretch.shape[0], 3))  # written for every pair before it is read
    rates1 = np.zeros(kf.N_POWERS)
    rates2 = np.zeros(kf.N_POWERS)
    half_kt = 0.5 * k_t
    t = t_start
    # Equal steps across the interval, their number set by the budget at its start. In an
    # oscillation the schedule then repeats every period and mirrors itself between the
    # half-cycles, so the O(dt^2) errors of the forward and backward strokes cancel at the
    # stroboscopic instants; a freely growing step breaks that symmetry and raises the
    # numerical irreversibility floor ~100-fold (benchmarks/irreversibility_floor.py).
    dt_target = max(min(dt_proposal, dt_max), dt_min)
    allowed = dt_max
    while t < t_end:
        remaining = t_end - t
        n_left = max(1, math.ceil(remaining / dt_target * (1.0 - 1e-12)))
        dt = remaining / n_left
        last = n_left == 1
        gdot = shear_rate(t, shear)
        for _attempt in range(30):
            status, m = _solve_stage(
                pos,
                vel,
                t,
                dt,
                radius,
                species,
                lub_table,
                params,
                flags,
                shear,
                control,
                plist,
                solver,
                diag,
                active,
                stats,
                no_override,
                True,
                energy,
            )
            if status != kf.STATUS_OK:
                return status, dt
            allowed = _allowed_step(act, act_k, m, pairs, vel, pos, box, gdot, tol, h_inner)
            if dt <= 1.5 * allowed:
                break
            if dt <= dt_min * (1.0 + 1e-12):
                return STATUS_STEP_TOO_SMALL, dt
            # too long for the displacement budget: split what is left of the interval into
            # shorter equal steps and solve again (the implicit spring terms depend on dt, so
            # the velocities must be recomputed)
            stats[I_RESOLVES] += 1
            dt_target = max(allowed, dt_min)
            n_left = max(1, math.ceil(remaining / dt_target * (1.0 - 1e-12)))
            dt = remaining / n_left
            last = n_left == 1
        t_new = t_end if last else t + dt
        stage_power(
            pos, vel, radius, box, gdot, act_k, act, pairs, params, flags, residual, attraction,
            special, rates1, tpow, 0,
        )  # fmt: skip
        # predictor. The corrector sees each close pair at the gap of first-order kinematics,
        # h_n - dt (du1 . n): the Euler predictor x* = x_n + dt u1 would also open every
        # rotating pair by dt^2 |du_t|^2 / 2d, which at large steps exceeds the contact
        # overlaps themselves and would bias the corrector's springs.
        for p in range(m):
            row = act[p]
            k = act_k[p]
            i = pairs[0, k]
            j = pairs[1, k]
            closing = (
                (vel[i, 0] - vel[j, 0] - row[A_OFF]) * row[A_NX]
                + (vel[i, 1] - vel[j, 1]) * row[A_NY]
                + (vel[i, 2] - vel[j, 2]) * row[A_NZ]
            )
            gap_pred[k] = row[A_GAP] - dt * closing
            gap_now[k] = row[A_GAP]
        stretch_old[:n_pairs] = stretch[:n_pairs]
        _store_slip(act, act_k, m, pairs, radius, vel, dt, slip, 0)
        _update_stretch(
            act, act_k, m, pairs, radius, vel, stretch, dt, k_t, use_friction, diag, energy
        )
        for i in range(n):
            for c in range(3):
                pos_pred[i, c] = pos[i, c] + dt * vel[i, c]
        vel_pred[:] = vel
        # corrector: the same step from the predicted state
        status, m2 = _solve_stage(
            pos_pred,
            vel_pred,
            t_new,
            dt,
            radius,
            species,
            lub_table,
            params,
            flags,
            shear,
            control,
            plist,
            solver,
            diag,
            active,
            stats,
            gap_pred,
            False,
            energy,
        )
        if status != kf.STATUS_OK:
            return status, dt
        gdot_new = shear_rate(t_new, shear)
        stage_power(
            pos_pred, vel_pred, radius, box, gdot_new, act_k, act, pairs, params, flags,
            residual, attraction, special, rates2, tpow, 1,
        )  # fmt: skip
        for c in range(kf.N_POWERS):
            energy[c] += 0.5 * dt * (rates1[c] + rates2[c])
        _store_slip(act, act_k, m2, pairs, radius, vel_pred, dt, slip, 1)
        # average of the two stages; a contact that slid in the corrector keeps its Coulomb
        # force, and the stretches of contacts opened by the end of the step are cleared
        for p in range(m2):
            row = act[p]
            k = act_k[p]
            if row[A_KN] == 0.0 or not use_friction:
                continue
            # energy bookkeeping: the tangential work of both stages and the stretch energy at
            # the start of the step (a contact new in the corrector had neither in stage 1)
            in_stage1 = math.isfinite(gap_pred[k]) and gap_now[k] < 0.0  # a stage-1 contact
            work_t = 0.5 * dt * ((tpow[k, 0] if in_stage1 else 0.0) + tpow[k, 1])
            e_old = half_kt * (
                stretch_old[k, 0] ** 2 + stretch_old[k, 1] ** 2 + stretch_old[k, 2] ** 2
            )
            if row[A_KT_DT] == -2.0:
                stretch[k, 0] = 0.0
                stretch[k, 1] = 0.0
                stretch[k, 2] = 0.0
                energy[kf.E_FRICTION] += work_t + e_old
                continue
            slid = in_stage1 and tpow[k, 2] != 0.0
            xx = stretch_old[k, 0] + 0.5 * dt * slip[k, 0]
            xy = stretch_old[k, 1] + 0.5 * dt * slip[k, 1]
            xz = stretch_old[k, 2] + 0.5 * dt * slip[k, 2]
            xi = math.sqrt(xx * xx + xy * xy + xz * xz)
            # the normal force at the end of the step: gap h_n - dt (closing_1 + closing_2) / 2
            i = pairs[0, k]
            j = pairs[1, k]
            closing2 = (
                (vel_pred[i, 0] - vel_pred[j, 0] - row[A_OFF]) * row[A_NX]
                + (vel_pred[i, 1] - vel_pred[j, 1]) * row[A_NY]
                + (vel_pred[i, 2] - vel_pred[j, 2]) * row[A_NZ]
            )
            if math.isfinite(gap_pred[k]):
                gap_end = gap_now[k] - 0.5 * (gap_now[k] - row[A_GAP] + dt * closing2)
            else:
                gap_end = row[A_GAP]  # a contact new in the corrector: its gap at x*
            fn = row[A_KN] * max(-gap_end, 0.0)
            cap = mu_c * fn / k_t
            if row[A_KT_DT] == -1.0 or xi > cap:
                scale = cap / xi if xi > 0.0 else 0.0
                xx *= scale
                xy *= scale
                xz *= scale
                xi = cap
                slid = True
            if slid:
                # Coulomb dissipation: tangential work less the change of the stretch energy
                energy[kf.E_FRICTION] += work_t - (half_kt * xi * xi - e_old)
            stretch[k, 0] = xx
            stretch[k, 1] = xy
            stretch[k, 2] = xz
            if xi > diag[kf.D_MAX_STRETCH]:
                diag[kf.D_MAX_STRETCH] = xi
        # the overrides belong to this step only (and to this numbering of the pair list)
        gap_pred[:n_pairs] = np.inf
        max_disp2 = 0.0
        for i in range(n):
            ux = 0.5 * (vel[i, 0] + vel_pred[i, 0])
            affine = 0.5 * (gdot * (pos[i, 1] - half) + gdot_new * (pos_pred[i, 1] - half))
            disp[i, 0] += dt * (ux - affine)
            pos[i, 0] += dt * ux
            for c in range(1, 3):
                d = 0.5 * dt * (vel[i, c] + vel_pred[i, c])
                disp[i, c] += d
                pos[i, c] += d
            d2 = disp[i, 0] ** 2 + disp[i, 1] ** 2 + disp[i, 2] ** 2
            if d2 > max_disp2:
                max_disp2 = d2
        vel[:] = vel_pred
        shift_new, u_shift_new = lees_edwards_shift(t_new, box, shear)
        # the warm-start velocity of a sphere crossing a sheared face jumps with it
        wrap_into_box(pos, vel, no_velocity, box, shift_new, u_shift_new)
        if not refresh_pair_list(
            pos,
            box,
            shift_new,
            shear,
            max_disp2,
            0.5 * (abs(gdot) + abs(gdot_new)) * dt,
            plist,
        ):
            return kf.STATUS_NEIGHBOUR_OVERFLOW, dt
        n_pairs = n_pairs_box[0]
        stats[I_STEPS] += 1
        if dt < stats[I_DT_MIN]:
            stats[I_DT_MIN] = dt
        if dt > stats[I_DT_MAX]:
            stats[I_DT_MAX] = dt
        t = t_new
        stats[I_LAST_DT] = dt
        dt_target = dt
    # the next interval starts from the budget of the last first stage
    return kf.STATUS_OK, max(min(allowed, dt_max), dt_min)


@nb.njit(cache=True)
def sample_state(
    t,
    pos,
    vel,
    radius,
    species,
    lub_table,
    params,
    flags,
    shear,
    control,
    plist,
    solver,
    diag,
    active,
    stress,
    energy,
):
    """Solve the instantaneous force balance at time ``t`` (springs explicit, dt = 0) and add
    the pair stresslets (not divided by the volume) to ``stress``. Returns the CG iterations
    (negative on failure). ``energy`` receives the stretch energy of contacts found open."""
    pairs, n_pairs_box, stretch, touching = plist[0], plist[1], plist[2], plist[3]
    act_k, act, blocks, work, rhs, attraction, special = solver
    box = params[kf.P_BOX]
    shift, u_shift = lees_edwards_shift(t, box, shear)
    gdot = shear_rate(t, shear)
    m = collect_pairs(
        pos,
        radius,
        species,
        lub_table,
        pairs,
        n_pairs_box[0],
        stretch,
        touching,
        shift,
        u_shift,
        params,
        flags,
        act_k,
        act,
        diag,
        active,
        np.full(stretch.shape[0], np.inf),
        energy,
        attraction,
        special,
    )
    _set_spring_terms(act, act_k, m, 0.0, params[kf.P_KT], (flags & kf.USE_FRICTION) != 0, stretch)
    build_rhs(pos, radius, box, gdot, act_k, act, m, pairs, rhs)
    iters, _ = solve_velocities(
        radius,
        act_k,
        act,
        m,
        pairs,
        rhs,
        vel,
        blocks,
        control[C_CG_TOL],
        int(control[C_CG_MAXITER]),
        work,
        True,
    )
    if iters < 0:
        return iters
    k_n = params[kf.P_KN]
    hamaker = params[kf.P_HAMAKER]
    eps2 = params[kf.P_EPS2]
    use_vdw = (flags & kf.USE_ATTRACTION) != 0
    du = np.empty(3)
    lub = np.empty(9)
    for p in range(m):
        row = act[p]
        k = act_k[p]
        i = pairs[0, k]
        j = pairs[1, k]
        nx = row[A_NX]
        ny = row[A_NY]
        nz = row[A_NZ]
        gap = row[A_GAP]
        dist = gap + radius[i] + radius[j]
        rx = dist * nx
        ry = dist * ny
        rz = dist * nz
        du[0] = vel[i, 0] - vel[j, 0] - row[A_OFF]
        du[1] = vel[i, 1] - vel[j, 1]
        du[2] = vel[i, 2] - vel[j, 2]
        kf.lubrication_action(row[A_RES : A_RES + 7], nx, ny, nz, du, vel[i, 3:6], vel[j, 3:6], lub)
        kf.add_stress(stress, kf.C_LUB, lub[0], lub[1], lub[2], rx, ry, rz, True)
        if row[A_KN] != 0.0:
            fn = -k_n * (-gap)
            kf.add_stress(
                stress,
                kf.C_CTT,
                fn * nx + row[A_FT],
                fn * ny + row[A_FT + 1],
                fn * nz + row[A_FT + 2],
                rx,
                ry,
                rz,
                False,
            )
        if use_vdw:
            abar = 2.0 * radius[i] * radius[j] / (radius[i] + radius[j])
            fa = hamaker * abar / (12.0 * (gap * gap + eps2))
            kf.add_stress(stress, kf.C_VDW, fa * nx, fa * ny, fa * nz, rx, ry, rz, False)
    return iters
