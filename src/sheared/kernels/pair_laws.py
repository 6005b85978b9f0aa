"""The force laws of the HLGD model (model.md §2-§6), one function per law.

Both integrators evaluate their forces through these functions: the explicit force kernel
(forces.py, used by the Verlet scheme) and the implicit scheme's active set, energy balance and
stress sampling. Code units a_1 = mu = 1. Vectors are passed as 3-tuples of floats (numba keeps
them in registers); ``n`` is the unit vector from i to j, ``du = u_i - u_j`` the relative
velocity (of j's nearest image) and ``w`` a spin.

Each law is written so that both callers evaluate it in the same floating-point order as
before it was factored out: the results of the package are bit-identical across that change.
"""

from __future__ import annotations

import math

import numba as nb

from sheared.kernels import resistance as kr

#: Number of lubrication scalars per pair (X_A, Y_A, Y_B_ii, Y_B_ji, Y_C_ii, Y_C_ij, Y_C_jj).
N_LUB = 7


# --------------------------------------------------------------------------------------------
# One-body Stokes drag
# --------------------------------------------------------------------------------------------


@nb.njit(cache=True, inline="always")
def translational_drag(a):
    """Stokes drag coefficient 6 pi mu a of a sphere of radius ``a`` (F = -6 pi a (u - U))."""
    return 6.0 * math.pi * a


@nb.njit(cache=True, inline="always")
def rotational_drag(a):
    """Rotational drag coefficient 8 pi mu a^3 (T = -8 pi a^3 (w - Omega))."""
    return 8.0 * math.pi * a * a * a


# --------------------------------------------------------------------------------------------
# Lubrication (model.md §3)
# --------------------------------------------------------------------------------------------


@nb.njit(cache=True, inline="always")
def lubrication_taper(gap, h_outer, width):
    """Factor on the lubrication resistances at the outer cutoff: 1 below h_outer - width/2,
    0 beyond h_outer + width/2, a half cosine between; width 0 is the plain truncation, a jump
    at h_outer (the authors' model).

    The jump makes the velocities discontinuous in the positions, so no one-step method is
    time-symmetric across it; the taper makes them continuous (docs/integrators.md). Centred
    on h_outer it integrates to the same as the jump, so it leaves the mean lubrication of a
    smooth pair distribution, and eta', unchanged to first order in the width."""
    if width <= 0.0:
        return 1.0 if gap < h_outer else 0.0
    lower = h_outer - 0.5 * width
    if gap <= lower:
        return 1.0
    if gap >= h_outer + 0.5 * width:
        return 0.0
    return 0.5 + 0.5 * math.cos(math.pi * (gap - lower) / width)


@nb.njit(cache=True, inline="always")
def cutoff_lubrication_scalars(coef, gap, h_inner, h_outer, taper, out):
    """:func:`lubrication_scalars` times :func:`lubrication_taper` (the resistances that both
    integrators use; with ``taper`` = 0 exactly the plain ones inside h_outer)."""
    lubrication_scalars(coef, gap, h_inner, out)
    if taper > 0.0:
        factor = lubrication_taper(gap, h_outer, taper)
        for c in range(N_LUB):
            out[c] *= factor


@nb.njit(cache=True, inline="always")
def lubrication_scalars(coef, gap, h_inner, out):
    """The seven resistances of a pair at surface gap ``gap`` into ``out[0:7]``.

    Order: X_A, Y_A, Y_B_ii, Y_B_ji, Y_C_ii, Y_C_ij, Y_C_jj. ``coef`` is the row of
    :func:`sheared.kernels.resistance.resistance_table` for the pair's species; the gap is
    regularised below ``h_inner``.
    """
    delta = max(gap, h_inner) * coef[kr.T_GAP_SCALE]
    log_term = math.log(1.0 / delta)
    out[0] = coef[kr.T_XA1] / delta + coef[kr.T_XA2] * log_term
    out[1] = coef[kr.T_YA] * log_term
    out[2] = coef[kr.T_YB_II] * log_term
    out[3] = coef[kr.T_YB_JI] * log_term
    out[4] = coef[kr.T_YC_II] * log_term
    out[5] = coef[kr.T_YC_IJ] * log_term
    out[6] = coef[kr.T_YC_JJ] * log_term


@nb.njit(cache=True, inline="always")
def lubrication_action(res, nx, ny, nz, du, wi, wj, out):
    """Lubrication force on i (out[0:3]) and torques on i (out[3:6]) and j (out[6:9]).

    ``res`` holds the scalars of :func:`lubrication_scalars`; ``du = u_i - u_j`` (image
    velocity of j), ``wi``/``wj`` the absolute spins. The map (du, wi, wj) -> forces is linear
    and minus a symmetric positive semi-definite matrix. (The implicit solver applies the same
    matrix, plus the implicit spring stiffness, in :func:`sheared.kernels.solver.pair_response`.)
    """
    x_a = res[0]
    y_a = res[1]
    y_b_ii = res[2]
    y_b_ji = res[3]
    y_c_ii = res[4]
    y_c_ij = res[5]
    y_c_jj = res[6]
    un = du[0] * nx + du[1] * ny + du[2] * nz
    utx = du[0] - un * nx
    uty = du[1] - un * ny
    utz = du[2] - un * nz
    cix, ciy, ciz = cross(wi[0], wi[1], wi[2], nx, ny, nz)
    cjx, cjy, cjz = cross(wj[0], wj[1], wj[2], nx, ny, nz)
    out[0] = -(x_a * un * nx + y_a * utx) + y_b_ii * cix + y_b_ji * cjx
    out[1] = -(x_a * un * ny + y_a * uty) + y_b_ii * ciy + y_b_ji * cjy
    out[2] = -(x_a * un * nz + y_a * utz) + y_b_ii * ciz + y_b_ji * cjz
    dn = cross(du[0], du[1], du[2], nx, ny, nz)
    out[3], out[4], out[5] = lubrication_torque(y_b_ii, dn, y_c_ii, wi, y_c_ij, wj, nx, ny, nz)
    out[6], out[7], out[8] = lubrication_torque(y_b_ji, dn, y_c_jj, wj, y_c_ij, wi, nx, ny, nz)


@nb.njit(cache=True, inline="always")
def lubrication_torque(y_b, dn, y_c_self, w_self, y_c_other, w_other, nx, ny, nz):
    """Lubrication torque on one sphere of a pair: -Y_B (du x n) - (1 - n n)(Y_C w_self +
    Y_C' w_other), ``dn = du x n`` (du = u_i - u_j for both spheres), Y_B = Y_B_ii or Y_B_ji,
    (Y_C, Y_C') = (Y_C_ii, Y_C_ij) for i and (Y_C_jj, Y_C_ij) for j."""
    sx, sy, sz = tangential_part(
        y_c_self * w_self[0] + y_c_other * w_other[0],
        y_c_self * w_self[1] + y_c_other * w_other[1],
        y_c_self * w_self[2] + y_c_other * w_other[2],
        nx,
        ny,
        nz,
    )
    return -y_b * dn[0] - sx, -y_b * dn[1] - sy, -y_b * dn[2] - sz


# --------------------------------------------------------------------------------------------
# Contacts (model.md §4): normal spring, tangential spring with the Coulomb cap
# --------------------------------------------------------------------------------------------


@nb.njit(cache=True, inline="always")
def normal_spring(k_n, overlap):
    """Magnitude k_n delta of the repulsive normal spring force at overlap ``delta = -h``."""
    return k_n * overlap


@nb.njit(cache=True, inline="always")
def contact_slip(dux, duy, duz, wx, wy, wz, nx, ny, nz):
    """Contact-point slip velocity du + w x n, with ``w = a_i w_i + a_j w_j`` (see
    :func:`contact_spin`); not yet projected onto the tangent plane."""
    return dux + wy * nz - wz * ny, duy + wz * nx - wx * nz, duz + wx * ny - wy * nx


@nb.njit(cache=True, inline="always")
def contact_spin(a_i, wix, wiy, wiz, a_j, wjx, wjy, wjz):
    """a_i w_i + a_j w_j: the spin combination of the contact-point slip."""
    return a_i * wix + a_j * wjx, a_i * wiy + a_j * wjy, a_i * wiz + a_j * wjz


@nb.njit(cache=True, inline="always")
def tangential_slip(dux, duy, duz, wx, wy, wz, nx, ny, nz):
    """The tangential slip v_t = (1 - n n) (du + w x n) that stretches a contact's spring."""
    sx, sy, sz = contact_slip(dux, duy, duz, wx, wy, wz, nx, ny, nz)
    return tangential_part(sx, sy, sz, nx, ny, nz)


@nb.njit(cache=True, inline="always")
def coulomb_cap(fx, fy, fz, magnitude, limit):
    """The vector (fx, fy, fz) of length ``magnitude`` scaled to length ``limit`` (Coulomb's
    sliding law |F_t| = mu_c |F_n|; a zero vector stays zero). Also used on stretches."""
    scale = limit / magnitude if magnitude > 0.0 else 0.0
    return fx * scale, fy * scale, fz * scale


@nb.njit(cache=True, inline="always")
def stretch_energy(k_t, xx, xy, xz):
    """Energy k_t |xi|^2 / 2 of a tangential spring of stretch xi."""
    return 0.5 * k_t * (xx**2 + xy**2 + xz**2)


# --------------------------------------------------------------------------------------------
# van der Waals attraction (model.md §5)
# --------------------------------------------------------------------------------------------


@nb.njit(cache=True, inline="always")
def reduced_radius(a_i, a_j):
    """abar = 2 a_i a_j / (a_i + a_j)."""
    return 2.0 * a_i * a_j / (a_i + a_j)


@nb.njit(cache=True, inline="always")
def vdw_force(hamaker, a_i, a_j, gap, eps2):
    """Attractive force magnitude F_A = A abar / (12 (h^2 + eps^2)) along n (on i)."""
    return hamaker * reduced_radius(a_i, a_j) / (12.0 * (gap * gap + eps2))


@nb.njit(cache=True, inline="always")
def vdw_energy(hamaker, a_i, a_j, gap, eps, h_outer):
    """Potential of :func:`vdw_force` (F_A = dU/dh), zero at the cutoff ``h_outer``:
    U(h) = -(A abar / (12 eps)) (atan(h_outer / eps) - atan(h / eps)), h < h_outer."""
    abar = reduced_radius(a_i, a_j)
    return -(hamaker * abar / (12.0 * eps) * (math.atan(h_outer / eps) - math.atan(gap / eps)))


# --------------------------------------------------------------------------------------------
# Vector helpers
# --------------------------------------------------------------------------------------------


@nb.njit(cache=True, inline="always")
def add_pair_force(out, i, j, fx, fy, fz):
    """out[i] += F, out[j] -= F for the force F on i by j (columns 0-2 of ``out``)."""
    out[i, 0] += fx
    out[i, 1] += fy
    out[i, 2] += fz
    out[j, 0] -= fx
    out[j, 1] -= fy
    out[j, 2] -= fz


@nb.njit(cache=True, inline="always")
def cross(ax, ay, az, bx, by, bz):
    """a x b."""
    return ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx


@nb.njit(cache=True, inline="always")
def tangential_part(vx, vy, vz, nx, ny, nz):
    """(1 - n n) v: the part of v in the plane normal to the unit vector n."""
    vn = vx * nx + vy * ny + vz * nz
    return vx - vn * nx, vy - vn * ny, vz - vn * nz
