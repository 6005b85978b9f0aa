"""Forces, torques and the stresslet sums of the HLGD model (model.md §2-§6).

Sign conventions: ``force[i]`` is the total force on sphere i; a pair force ``F`` is the force on
i by j, and the pair stresslet is ``F r`` with ``r = x_j - x_i`` (compressive, i.e. negative,
for a repulsive pair). Lubrication stresslets are symmetrised, ``(F r + r F) / 2``; contact and
van der Waals ones are ``S_mn = F_m r_n`` as in the model, stored as the six components
xx, yy, zz, xy, xz, yz (``xy = F_x r_y``: flow component of the force times gradient component
of the separation).

Every switched-off interaction (flag bit clear) is skipped: its function is never called.

:func:`compute_forces` also returns the powers of the energy balance (docs/energy_balance.md):
the input ``P_in = gdot sum_pairs [F_x r_y + (T_i + T_j)_z / 2]``, the drag and lubrication
dissipation, the power absorbed by the contacts and by the attraction, and adds the Coulomb
dissipation of the step; :func:`stored_energy` gives the energy held by the springs and the
van der Waals potential.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from sheared.kernels import resistance as kr
from sheared.kernels.lees_edwards import pair_vector

# Indices of the float parameter vector.
P_BOX = 0
P_KN = 1
P_KT = 2
P_MU_C = 3
P_H_INNER = 4
P_H_OUTER = 5
P_HAMAKER = 6
P_EPS2 = 7
P_LARGE_OVERLAP = 8
P_OVERLAP_LIMIT = 9
N_PARAMS = 10

# Interaction flag bits.
USE_LUBRICATION = 1
USE_CONTACT = 2
USE_FRICTION = 4
USE_ATTRACTION = 8

# Stress contributions (first axis of the stress accumulator).
C_STK = 0
C_LUB = 1
C_CTT = 2
C_VDW = 3
CONTRIBUTIONS = ("stk", "lub", "ctt", "vdw")
COMPONENTS = ("xx", "yy", "zz", "xy", "xz", "yz")

# Diagnostics vector.
D_MAX_OVERLAP = 0
D_MIN_GAP = 1
D_MAX_STRETCH = 2
D_N_LARGE_OVERLAP = 3
D_N_CONTACTS = 4
D_BAD_I = 5
D_BAD_J = 6
D_BAD_VALUE = 7
N_DIAG = 8

# Energy accumulator (``energy``, N_ENERGY floats): time integrals from t = 0 of the powers
# (E_INPUT ... E_INERTIAL), the Coulomb dissipation (E_FRICTION, summed step by step), then
# the powers at the last force evaluation (E_RATE + c, used by the Verlet trapezoid).
E_INPUT = 0  # P_in: work done by the imposed flow on the pair stresslets
E_DRAG = 1  # one-body Stokes drag dissipation
E_LUB = 2  # lubrication dissipation
E_CONTACT = 3  # power absorbed by the contact forces (springs + Coulomb sliding)
E_VDW = 4  # power absorbed by the van der Waals forces (= rate of change of its potential)
E_INERTIAL = 5  # inertial power sum m u'.dU_inf/dt + I w'.dOmega_inf/dt (Verlet only)
N_POWERS = 6
E_FRICTION = 6  # Coulomb sliding dissipation (and stretch energy released when contacts open)
N_WORK = 7
E_RATE = 7
N_ENERGY = E_RATE + N_POWERS
WORK_TERMS = ("input", "drag", "lub", "contact", "vdw", "inertial", "friction")

# Stored energies (:func:`stored_energy`, plus the kinetic energy filled in by the driver).
S_SPRING_N = 0
S_SPRING_T = 1
S_VDW = 2
S_KINETIC = 3
N_STORES = 4
STORES = ("spring_normal", "spring_tangential", "vdw", "kinetic")

STATUS_OK = 0
STATUS_OVERLAP = 1
STATUS_NONFINITE = 2
STATUS_NEIGHBOUR_OVERFLOW = 3


def new_diagnostics() -> np.ndarray:
    """A fresh diagnostics vector (extrema start at their neutral values)."""
    diag = np.zeros(N_DIAG)
    diag[D_MIN_GAP] = np.inf
    diag[D_BAD_I] = -1
    diag[D_BAD_J] = -1
    return diag


@nb.njit(cache=True, inline="always")
def add_stress(stress, c, fx, fy, fz, rx, ry, rz, symmetric):
    stress[c, 0] += fx * rx
    stress[c, 1] += fy * ry
    stress[c, 2] += fz * rz
    if symmetric:
        stress[c, 3] += 0.5 * (fx * ry + fy * rx)
        stress[c, 4] += 0.5 * (fx * rz + fz * rx)
        stress[c, 5] += 0.5 * (fy * rz + fz * ry)
    else:
        stress[c, 3] += fx * ry
        stress[c, 4] += fx * rz
        stress[c, 5] += fy * rz


@nb.njit(cache=True, inline="always")
def lubrication_scalars(coef, gap, h_inner, out):
    """The seven resistances of a pair at surface gap ``gap`` into ``out[0:7]``.

    Order: X_A, Y_A, Y_B_ii, Y_B_ji, Y_C_ii, Y_C_ij, Y_C_jj. ``coef`` is the row of
    :func:`sheared.kernels.resistance.resistance_table` for the pair's species.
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
    and minus a symmetric positive semi-definite matrix.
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
    # w x n for both spins
    cix = wi[1] * nz - wi[2] * ny
    ciy = wi[2] * nx - wi[0] * nz
    ciz = wi[0] * ny - wi[1] * nx
    cjx = wj[1] * nz - wj[2] * ny
    cjy = wj[2] * nx - wj[0] * nz
    cjz = wj[0] * ny - wj[1] * nx
    out[0] = -(x_a * un * nx + y_a * utx) + y_b_ii * cix + y_b_ji * cjx
    out[1] = -(x_a * un * ny + y_a * uty) + y_b_ii * ciy + y_b_ji * cjy
    out[2] = -(x_a * un * nz + y_a * utz) + y_b_ii * ciz + y_b_ji * cjz
    # (u_i - u_j) x n
    dnx = du[1] * nz - du[2] * ny
    dny = du[2] * nx - du[0] * nz
    dnz = du[0] * ny - du[1] * nx
    # tangential projections of the spin combinations
    sx = y_c_ii * wi[0] + y_c_ij * wj[0]
    sy = y_c_ii * wi[1] + y_c_ij * wj[1]
    sz = y_c_ii * wi[2] + y_c_ij * wj[2]
    sn = sx * nx + sy * ny + sz * nz
    out[3] = -y_b_ii * dnx - (sx - sn * nx)
    out[4] = -y_b_ii * dny - (sy - sn * ny)
    out[5] = -y_b_ii * dnz - (sz - sn * nz)
    sx = y_c_ij * wi[0] + y_c_jj * wj[0]
    sy = y_c_ij * wi[1] + y_c_jj * wj[1]
    sz = y_c_ij * wi[2] + y_c_jj * wj[2]
    sn = sx * nx + sy * ny + sz * nz
    out[6] = -y_b_ji * dnx - (sx - sn * nx)
    out[7] = -y_b_ji * dny - (sy - sn * ny)
    out[8] = -y_b_ji * dnz - (sz - sn * nz)


@nb.njit(cache=True, inline="always")
def _contact(
    k, a_i, a_j, overlap, nx, ny, nz, du, i, j, spin, stretch, was_touching, params, flags, dt, out
):
    """Normal spring plus Coulomb stick/slide tangential spring (force on i in out[0:3]).

    out[3:6] is the tangential force, out[6] the power it absorbs (-F_t . v_t) and out[7] the
    Coulomb dissipation of this step of length ``dt`` (nonzero only when the contact slides:
    the tangential work minus the change of the stretch energy, which is never negative).
    Updates the stretch ``stretch[k]`` of pair k in place; returns |xi| after the update.
    """
    k_n = params[P_KN]
    fn = k_n * overlap
    out[0] = -fn * nx
    out[1] = -fn * ny
    out[2] = -fn * nz
    out[3] = 0.0
    out[4] = 0.0
    out[5] = 0.0
    out[6] = 0.0
    out[7] = 0.0
    if not (flags & USE_FRICTION):
        return 0.0
    if not was_touching:
        # A new contact starts unstretched.
        stretch[k, 0] = 0.0
        stretch[k, 1] = 0.0
        stretch[k, 2] = 0.0
        return 0.0
    # contact-point slip velocity: (u_i - u_j) + a_i w_i x n + a_j w_j x n, then projected
    vx = (
        du[0]
        + (a_i * spin[i, 1] + a_j * spin[j, 1]) * nz
        - (a_i * spin[i, 2] + a_j * spin[j, 2]) * ny
    )
    vy = (
        du[1]
        + (a_i * spin[i, 2] + a_j * spin[j, 2]) * nx
        - (a_i * spin[i, 0] + a_j * spin[j, 0]) * nz
    )
    vz = (
        du[2]
        + (a_i * spin[i, 0] + a_j * spin[j, 0]) * ny
        - (a_i * spin[i, 1] + a_j * spin[j, 1]) * nx
    )
    ox = stretch[k, 0]
    oy = stretch[k, 1]
    oz = stretch[k, 2]
    xx = ox + vx * dt
    xy = oy + vy * dt
    xz = oz + vz * dt
    # Projecting onto the current tangent plane keeps the spring frame-invariant as n rotates.
    xn = xx * nx + xy * ny + xz * nz
    xx -= xn * nx
    xy -= xn * ny
    xz -= xn * nz
    k_t = params[P_KT]
    ftx = -k_t * xx
    fty = -k_t * xy
    ftz = -k_t * xz
    ft = math.sqrt(ftx * ftx + fty * fty + ftz * ftz)
    limit = params[P_MU_C] * fn
    slides = ft > limit
    if slides:
        scale = limit / ft
        ftx *= scale
        fty *= scale
        ftz *= scale
        xx = -ftx / k_t
        xy = -fty / k_t
        xz = -ftz / k_t
    power = -(ftx * vx + fty * vy + ftz * vz)
    out[6] = power
    if slides:
        out[7] = power * dt - 0.5 * k_t * (
            xx * xx + xy * xy + xz * xz - (ox * ox + oy * oy + oz * oz)
        )
    stretch[k, 0] = xx
    stretch[k, 1] = xy
    stretch[k, 2] = xz
    out[0] += ftx
    out[1] += fty
    out[2] += ftz
    out[3] = ftx
    out[4] = fty
    out[5] = ftz
    return math.sqrt(xx * xx + xy * xy + xz * xz)


@nb.njit(cache=True, inline="always")
def finish_powers(energy, gdot, shear_moment, net_power, pair_torque_z):
    """Complete the powers of :func:`compute_forces` from its per-sphere sums.

    ``shear_moment`` = sum_pairs F_x r_y, ``net_power`` = sum_i F_i . u'_i + T_i . w'_i (total
    force and torque, relative velocities u' = u - U_inf, w' = w - Omega_inf) and
    ``pair_torque_z`` = sum_i T^P_z (the pair torque, total minus drag). With F^P = F - F^S:
        P_in = gdot (sum_pairs F_x r_y + sum_i T^P_z / 2),
        sum_i (F^P . u' + T^P . w') = net_power + D_drag
                                    = P_in + sum_pairs (F . du + T_i . w_i + T_j . w_j),
    so the lubrication dissipation is P_in - D_drag - net_power - W_contact - W_vdw.
    """
    p_in = gdot * (shear_moment + 0.5 * pair_torque_z)
    energy[E_RATE + E_INPUT] = p_in
    energy[E_RATE + E_LUB] = (
        p_in
        - energy[E_RATE + E_DRAG]
        - net_power
        - energy[E_RATE + E_CONTACT]
        - energy[E_RATE + E_VDW]
    )


@nb.njit(cache=True)
def compute_forces(
    pos,
    vel,
    spin,
    radius,
    species,
    lub_table,
    pair_i,
    pair_j,
    n_pairs,
    stretch,
    touching,
    shift,
    u_shift,
    gdot,
    params,
    flags,
    dt,
    want_stress,
    force,
    torque,
    stress,
    diag,
    active,
    energy,
    complete,
):
    """Total force and torque on every sphere at velocities ``vel`` and spins ``spin``.

    Includes the one-body Stokes drag against U_inf = (gdot (y - L/2), 0, 0) and
    Omega_inf = (0, 0, -gdot/2), and the pair terms of every enabled interaction. Updates the
    tangential stretches (one step of length ``dt``), ``touching`` flags, per-particle
    ``active`` contact flags and the diagnostics; adds pair stresslets to ``stress`` (not yet
    divided by the volume) when ``want_stress``. Writes the powers of the energy balance at
    these velocities into ``energy[E_RATE + c]`` for c = E_INPUT ... E_VDW (the inertial power
    is the integrator's) and adds the Coulomb dissipation of the step to ``energy[E_FRICTION]``.
    With ``complete`` False the input and lubrication powers are left to the caller, which
    passes sum_pairs F_x r_y (returned second) and its own per-sphere sums to
    :func:`finish_powers` (the Verlet step loop does, where it reads the forces anyway).
    Returns (status code, sum_pairs F_x r_y).
    """
    n = pos.shape[0]
    box = params[P_BOX]
    half = 0.5 * box
    h_inner = params[P_H_INNER]
    h_outer = params[P_H_OUTER]
    hamaker = params[P_HAMAKER]
    eps2 = params[P_EPS2]
    large = params[P_LARGE_OVERLAP]
    overlap_limit = params[P_OVERLAP_LIMIT]
    use_lub = (flags & USE_LUBRICATION) != 0
    use_contact = (flags & USE_CONTACT) != 0
    use_vdw = (flags & USE_ATTRACTION) != 0
    use_friction = (flags & USE_FRICTION) != 0
    half_kt = 0.5 * params[P_KT]
    status = STATUS_OK

    d_drag = 0.0
    for i in range(n):
        a = radius[i]
        drag = 6.0 * math.pi * a
        ux = vel[i, 0] - gdot * (pos[i, 1] - half)
        force[i, 0] = -drag * ux
        force[i, 1] = -drag * vel[i, 1]
        force[i, 2] = -drag * vel[i, 2]
        rot = 8.0 * math.pi * a * a * a
        wz = spin[i, 2] + 0.5 * gdot
        torque[i, 0] = -rot * spin[i, 0]
        torque[i, 1] = -rot * spin[i, 1]
        torque[i, 2] = -rot * wz
        d_drag += drag * (ux * ux + vel[i, 1] * vel[i, 1] + vel[i, 2] * vel[i, 2]) + rot * (
            spin[i, 0] * spin[i, 0] + spin[i, 1] * spin[i, 1] + wz * wz
        )

    du = np.empty(3)
    res = np.empty(7)
    lub = np.empty(9)
    ctt = np.empty(8)
    n_contacts = 0
    # power absorbed by contacts and attraction, Coulomb dissipation, sum_pairs F_x r_y
    w_contact = 0.0
    w_vdw = 0.0
    friction = 0.0
    shear_moment = 0.0
    for k in range(n_pairs):
        i = pair_i[k]
        j = pair_j[k]
        dx, dy, dz, image = pair_vector(pos, i, j, box, shift)
        dist = math.sqrt(dx * dx + dy * dy + dz * dz)
        a_i = radius[i]
        a_j = radius[j]
        gap = dist - a_i - a_j
        if gap >= h_outer:
            # (a contact cannot open beyond h_outer in one step: no stretch energy to release)
            touching[k] = 0
            continue
        if gap < diag[D_MIN_GAP]:
            diag[D_MIN_GAP] = gap
        nx = dx / dist
        ny = dy / dist
        nz = dz / dist
        du[0] = vel[i, 0] - (vel[j, 0] + image * u_shift)
        du[1] = vel[i, 1] - vel[j, 1]
        du[2] = vel[i, 2] - vel[j, 2]
        fx = 0.0
        fy = 0.0
        fz = 0.0
        if use_lub:
            lubrication_scalars(lub_table[species[i], species[j]], gap, h_inner, res)
            lubrication_action(res, nx, ny, nz, du, spin[i], spin[j], lub)
            fx += lub[0]
            fy += lub[1]
            fz += lub[2]
            torque[i, 0] += lub[3]
            torque[i, 1] += lub[4]
            torque[i, 2] += lub[5]
            torque[j, 0] += lub[6]
            torque[j, 1] += lub[7]
            torque[j, 2] += lub[8]
            if want_stress:
                add_stress(stress, C_LUB, lub[0], lub[1], lub[2], dx, dy, dz, True)
        if gap < 0.0:
            overlap = -gap
            n_contacts += 1
            active[i] = 1
            active[j] = 1
            if overlap > diag[D_MAX_OVERLAP]:
                diag[D_MAX_OVERLAP] = overlap
            if overlap > large:
                diag[D_N_LARGE_OVERLAP] += 1
            if overlap > overlap_limit and status == STATUS_OK:
                status = STATUS_OVERLAP
                diag[D_BAD_I] = i
                diag[D_BAD_J] = j
                diag[D_BAD_VALUE] = overlap
            if use_contact:
                xi = _contact(
                    k,
                    a_i,
                    a_j,
                    overlap,
                    nx,
                    ny,
                    nz,
                    du,
                    i,
                    j,
                    spin,
                    stretch,
                    touching[k] != 0,
                    params,
                    flags,
                    dt,
                    ctt,
                )
                if xi > diag[D_MAX_STRETCH]:
                    diag[D_MAX_STRETCH] = xi
                # -F_C . du - T_i . w_i - T_j . w_j = k_n overlap (du . n) - F_t . v_t
                w_contact += params[P_KN] * overlap * (du[0] * nx + du[1] * ny + du[2] * nz)
                w_contact += ctt[6]
                friction += ctt[7]
                fx += ctt[0]
                fy += ctt[1]
                fz += ctt[2]
                # n x F_t, same sign on both spheres
                tx = ny * ctt[5] - nz * ctt[4]
                ty = nz * ctt[3] - nx * ctt[5]
                tz = nx * ctt[4] - ny * ctt[3]
                torque[i, 0] += a_i * tx
                torque[i, 1] += a_i * ty
                torque[i, 2] += a_i * tz
                torque[j, 0] += a_j * tx
                torque[j, 1] += a_j * ty
                torque[j, 2] += a_j * tz
                if want_stress:
                    add_stress(stress, C_CTT, ctt[0], ctt[1], ctt[2], dx, dy, dz, False)
            touching[k] = 1
        else:
            if touching[k] != 0 and use_friction:
                # the contact opened: its stretch energy is released (and never used again)
                friction += half_kt * (stretch[k, 0] ** 2 + stretch[k, 1] ** 2 + stretch[k, 2] ** 2)
            touching[k] = 0
        if use_vdw:
            abar = 2.0 * a_i * a_j / (a_i + a_j)
            fa = hamaker * abar / (12.0 * (gap * gap + eps2))
            w_vdw -= fa * (du[0] * nx + du[1] * ny + du[2] * nz)
            fx += fa * nx
            fy += fa * ny
            fz += fa * nz
            if want_stress:
                add_stress(stress, C_VDW, fa * nx, fa * ny, fa * nz, dx, dy, dz, False)
        force[i, 0] += fx
        force[i, 1] += fy
        force[i, 2] += fz
        force[j, 0] -= fx
        force[j, 1] -= fy
        force[j, 2] -= fz
        shear_moment += fx * dy

    diag[D_N_CONTACTS] = n_contacts
    total = 0.0
    for i in range(n):
        total += abs(force[i, 0]) + abs(force[i, 1]) + abs(force[i, 2])
        total += abs(torque[i, 0]) + abs(torque[i, 1]) + abs(torque[i, 2])
    if not math.isfinite(total):
        return STATUS_NONFINITE, shear_moment
    energy[E_RATE + E_DRAG] = d_drag
    energy[E_RATE + E_CONTACT] = w_contact
    energy[E_RATE + E_VDW] = w_vdw
    energy[E_FRICTION] += friction
    if complete:
        net_power = 0.0
        pair_torque_z = 0.0
        for i in range(n):
            ux = vel[i, 0] - gdot * (pos[i, 1] - half)
            wz = spin[i, 2] + 0.5 * gdot
            net_power += force[i, 0] * ux + force[i, 1] * vel[i, 1] + force[i, 2] * vel[i, 2]
            net_power += torque[i, 0] * spin[i, 0] + torque[i, 1] * spin[i, 1] + torque[i, 2] * wz
            pair_torque_z += torque[i, 2] + 8.0 * math.pi * radius[i] ** 3 * wz
        finish_powers(energy, gdot, shear_moment, net_power, pair_torque_z)
    return status, shear_moment


@nb.njit(cache=True)
def stored_energy(pos, radius, pair_i, pair_j, n_pairs, stretch, touching, shift, params, flags):
    """Energy held by the pair potentials: (normal springs, tangential springs, attraction).

    Normal: k_n overlap^2 / 2 over overlapping pairs; tangential: k_t |xi|^2 / 2 over touching
    pairs (``touching`` as left by the last force evaluation); attraction: the potential of
    F_A = A abar / (12 (h^2 + eps^2)) (F_A = dU/dh, zero at the outer cutoff, where the force
    is truncated): U(h) = -(A abar / (12 eps)) (atan(h_outer / eps) - atan(h / eps)), h < h_outer.
    """
    box = params[P_BOX]
    h_outer = params[P_H_OUTER]
    k_n = params[P_KN]
    k_t = params[P_KT]
    eps = math.sqrt(params[P_EPS2])
    use_contact = (flags & USE_CONTACT) != 0
    use_friction = (flags & USE_FRICTION) != 0
    use_vdw = (flags & USE_ATTRACTION) != 0
    u_outer = math.atan(h_outer / eps)
    e_n = 0.0
    e_t = 0.0
    e_a = 0.0
    for k in range(n_pairs):
        i = pair_i[k]
        j = pair_j[k]
        dx, dy, dz, _ = pair_vector(pos, i, j, box, shift)
        gap = math.sqrt(dx * dx + dy * dy + dz * dz) - radius[i] - radius[j]
        if gap >= h_outer:
            continue
        if gap < 0.0 and use_contact:
            e_n += 0.5 * k_n * gap * gap
            if use_friction and touching[k] != 0:
                e_t += 0.5 * k_t * (stretch[k, 0] ** 2 + stretch[k, 1] ** 2 + stretch[k, 2] ** 2)
        if use_vdw:
            abar = 2.0 * radius[i] * radius[j] / (radius[i] + radius[j])
            e_a -= params[P_HAMAKER] * abar / (12.0 * eps) * (u_outer - math.atan(gap / eps))
    return e_n, e_t, e_a


@nb.njit(cache=True)
def list_contacts(pos, radius, pair_i, pair_j, n_pairs, box, shift):
    """Pairs (i, j), i < j, of the list with surface gap h < 0, as an (M, 2) array."""
    out = np.empty((n_pairs, 2), dtype=np.int64)
    m = 0
    for k in range(n_pairs):
        i = pair_i[k]
        j = pair_j[k]
        dx, dy, dz, _ = pair_vector(pos, i, j, box, shift)
        if math.sqrt(dx * dx + dy * dy + dz * dz) < radius[i] + radius[j]:
            out[m, 0] = i
            out[m, 1] = j
            m += 1
    return out[:m].copy()
