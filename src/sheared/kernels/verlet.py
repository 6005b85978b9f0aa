"""The reference integrator: small-inertia modified velocity-Verlet (model.md §1.1).

    x(n+1)     = x(n) + dt v(n) + dt^2/2 a(n)
    v(n+1/2)   = v(n) + dt/2 a(n)                 (predicted; all forces use it)
    a(n+1)     = F(x(n+1), v(n+1/2)) / m
    v(n+1)     = v(n) + dt/2 (a(n) + a(n+1))

and likewise for spins with torque / moment of inertia. The clock advances first, so the imposed
flow and the Lees-Edwards shift are taken at t(n+1). The whole step loop runs compiled; the
Python driver calls :func:`advance` once per stress sample.

Every step also integrates the powers of the energy balance by the trapezoid rule
(docs/energy_balance.md): the forces' powers come from :func:`compute_forces`, finished by
:func:`finish_powers` with per-sphere sums taken in the velocity update, which also sums the
inertial power sum_i m_i u'_i . dU_inf(x_i, t)/dt + I_i w'_i . dOmega_inf/dt (u' = u - U_inf,
w' = w - Omega_inf, at the predicted velocities the forces use; :func:`inertial_power` is the
same sum for the initial state).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from sheared.kernels.forces import (
    E_INERTIAL,
    E_RATE,
    N_POWERS,
    STATUS_NEIGHBOUR_OVERFLOW,
    STATUS_NONFINITE,
    STATUS_OK,
    compute_forces,
    finish_powers,
)
from sheared.kernels.lees_edwards import wrap_into_box
from sheared.kernels.neighbours import build_pair_list, carry_pair_state

# Shear protocols.
STEADY = 0
OSCILLATORY = 1

# Indices of the shear/list parameter vector.
S_PROTOCOL = 0
S_GAMMA0 = 1
S_OMEGA = 2
S_RATE = 3
S_R_LIST = 4
S_SKIN = 5

#: The arrays of the pair-list state, in the order of the ``plist`` tuple the kernels take.
PAIR_LIST_FIELDS = (
    "pairs",
    "n_pairs",
    "stretch",
    "touching",
    "disp",
    "list_state",
    "scratch_i",
    "scratch_j",
    "scratch_stretch",
    "scratch_touching",
)

# Indices of the neighbour-list bookkeeping vector (float64).
L_STRAIN_SINCE_BUILD = 0
L_N_BUILDS = 1


@nb.njit(cache=True, inline="always")
def box_strain(t, shear):
    """Imposed strain gamma(t): rate * t (steady) or gamma0 sin(omega t) (oscillatory)."""
    if shear[S_PROTOCOL] == OSCILLATORY:
        return shear[S_GAMMA0] * math.sin(shear[S_OMEGA] * t)
    return shear[S_RATE] * t


@nb.njit(cache=True, inline="always")
def shear_rate(t, shear):
    """Imposed rate gdot(t): rate (steady) or gamma0 omega cos(omega t) (oscillatory)."""
    if shear[S_PROTOCOL] == OSCILLATORY:
        return shear[S_GAMMA0] * shear[S_OMEGA] * math.cos(shear[S_OMEGA] * t)
    return shear[S_RATE]


@nb.njit(cache=True, inline="always")
def shear_acceleration(t, shear):
    """d gdot / dt: 0 (steady) or -gamma0 omega^2 sin(omega t) (oscillatory)."""
    if shear[S_PROTOCOL] == OSCILLATORY:
        w = shear[S_OMEGA]
        return -shear[S_GAMMA0] * w * w * math.sin(w * t)
    return 0.0


@nb.njit(cache=True)
def inertial_power(pos, vel, spin, mass, inertia, box, gdot, gdot_rate):
    """sum_i m_i u'_i . dU_inf(x_i)/dt + I_i w'_i . dOmega_inf/dt at rate ``gdot`` and its time
    derivative ``gdot_rate``: dU_inf/dt = (gdot_rate (y - L/2) + gdot u_y) e_x,
    dOmega_inf/dt = -gdot_rate/2 e_z. With it d/dt of the kinetic energy of the motion relative
    to the imposed flow is the net force and torque power (relative velocities) minus this."""
    half = 0.5 * box
    out = 0.0
    for i in range(pos.shape[0]):
        yc = pos[i, 1] - half
        ux = vel[i, 0] - gdot * yc
        wz = spin[i, 2] + 0.5 * gdot
        out += mass[i] * ux * (gdot_rate * yc + gdot * vel[i, 1])
        out -= 0.5 * gdot_rate * inertia[i] * wz
    return out


@nb.njit(cache=True, inline="always")
def lees_edwards_shift(t, box, shear):
    """Shift x_sh(t) = gamma(t) L mod L in [0, L) and image velocity u_sh(t) = gdot(t) L."""
    s = box_strain(t, shear) * box
    s -= box * math.floor(s / box)
    return s, shear_rate(t, shear) * box


@nb.njit(cache=True)
def rebuild_pairs(
    pos,
    box,
    shift,
    r_list,
    pairs,
    n_pairs,
    stretch,
    touching,
    scratch_i,
    scratch_j,
    scratch_stretch,
    scratch_touching,
):
    """Rebuild the pair list in place, carrying tangential history. Returns the new count or -1."""
    m = build_pair_list(pos, box, shift, r_list, scratch_i, scratch_j)
    if m < 0:
        return -1
    carry_pair_state(
        pairs[0],
        pairs[1],
        n_pairs,
        stretch,
        touching,
        scratch_i,
        scratch_j,
        m,
        scratch_stretch,
        scratch_touching,
    )
    for k in range(m):
        pairs[0, k] = scratch_i[k]
        pairs[1, k] = scratch_j[k]
        stretch[k, 0] = scratch_stretch[k, 0]
        stretch[k, 1] = scratch_stretch[k, 1]
        stretch[k, 2] = scratch_stretch[k, 2]
        touching[k] = scratch_touching[k]
    return m


@nb.njit(cache=True)
def refresh_pair_list(
    pos,
    box,
    shift,
    shear,
    max_disp2,
    strain_step,
    plist,
):
    """Rebuild the pair list when the skin may have been used up; returns False on overflow.

    ``plist`` is the pair-list state: (pairs, n_pairs_box, stretch, touching, disp, list_state,
    scratch_i, scratch_j, scratch_stretch, scratch_touching), see :data:`PAIR_LIST_FIELDS`.

    ``disp`` holds each particle's non-affine displacement since the last build, its largest
    square ``max_disp2``; ``strain_step`` is the strain of the step just taken. A pair outside
    the list can come within range only after 2 max|disp| + (strain since build) r_list
    exceeds the skin (0.9: margin for the O(dt^2) error of the affine estimate).
    """
    (
        pairs,
        n_pairs_box,
        stretch,
        touching,
        disp,
        list_state,
        scratch_i,
        scratch_j,
        scratch_stretch,
        scratch_touching,
    ) = plist
    list_state[L_STRAIN_SINCE_BUILD] += strain_step
    r_list = shear[S_R_LIST]
    if (
        2.0 * math.sqrt(max_disp2) + list_state[L_STRAIN_SINCE_BUILD] * r_list
        <= 0.9 * shear[S_SKIN]
    ):
        return True
    m = rebuild_pairs(
        pos,
        box,
        shift,
        r_list,
        pairs,
        n_pairs_box[0],
        stretch,
        touching,
        scratch_i,
        scratch_j,
        scratch_stretch,
        scratch_touching,
    )
    if m < 0:
        return False
    n_pairs_box[0] = m
    list_state[L_STRAIN_SINCE_BUILD] = 0.0
    list_state[L_N_BUILDS] += 1
    disp[:] = 0.0
    return True


@nb.njit(cache=True)
def advance(
    n_steps,
    t_start,
    dt,
    pos,
    vel,
    spin,
    acc,
    ang_acc,
    radius,
    species,
    lub_table,
    inv_mass,
    inv_inertia,
    mass,
    inertia,
    params,
    flags,
    shear,
    plist,
    vel_pred,
    spin_pred,
    force,
    torque,
    stress,
    diag,
    active,
    energy,
    fail_step,
):
    """Advance ``n_steps`` steps of length ``dt`` from time ``t_start``.

    ``plist`` is the pair-list state (:data:`PAIR_LIST_FIELDS`). The stresslet sums of the
    last step are accumulated into ``stress``. ``energy`` (forces.N_ENERGY) accumulates the
    trapezoid integrals of the powers; on entry its rates are those of the last force
    evaluation (the previous step, or the initial one). ``disp`` holds each
    particle's non-affine displacement since the last list build; the list is rebuilt when
    2 max|disp| + (strain since build) * r_list could exceed the skin. Returns a status code;
    on failure ``fail_step[0]`` is the step (0-based within this call).
    """
    n = pos.shape[0]
    box = params[0]
    half = 0.5 * box
    pairs, n_pairs_box, stretch, touching, disp = plist[0], plist[1], plist[2], plist[3], plist[4]
    previous = np.empty(N_POWERS)
    for step in range(n_steps):
        t_old = t_start + step * dt
        t = t_start + (step + 1) * dt
        gdot_mid = shear_rate(0.5 * (t_old + t), shear)
        max_disp2 = 0.0
        for i in range(n):
            for c in range(3):
                delta = dt * vel[i, c] + 0.5 * dt * dt * acc[i, c]
                vel_pred[i, c] = vel[i, c] + 0.5 * dt * acc[i, c]
                spin_pred[i, c] = spin[i, c] + 0.5 * dt * ang_acc[i, c]
                if c == 0:
                    disp[i, 0] += delta - dt * gdot_mid * (pos[i, 1] - half)
                else:
                    disp[i, c] += delta
                pos[i, c] += delta
            d2 = disp[i, 0] ** 2 + disp[i, 1] ** 2 + disp[i, 2] ** 2
            if d2 > max_disp2:
                max_disp2 = d2
        shift, u_shift = lees_edwards_shift(t, box, shear)
        wrap_into_box(pos, vel, vel_pred, box, shift, u_shift)
        if not refresh_pair_list(
            pos,
            box,
            shift,
            shear,
            max_disp2,
            abs(gdot_mid) * dt,
            plist,
        ):
            fail_step[0] = step
            return STATUS_NEIGHBOUR_OVERFLOW
        gdot = shear_rate(t, shear)
        for c in range(N_POWERS):
            previous[c] = energy[E_RATE + c]
        status, shear_moment = compute_forces(
            pos,
            vel_pred,
            spin_pred,
            radius,
            species,
            lub_table,
            pairs[0],
            pairs[1],
            n_pairs_box[0],
            stretch,
            touching,
            shift,
            u_shift,
            gdot,
            params,
            flags,
            dt,
            step == n_steps - 1,
            force,
            torque,
            stress,
            diag,
            active,
            energy,
            False,
        )
        if status != STATUS_OK:
            fail_step[0] = step
            return status
        # per-sphere sums of the powers at the predicted velocities (relative ones: ux, wz):
        # the inertial power (see inertial_power) and those that finish_powers needs
        gdot_rate = shear_acceleration(t, shear)
        p_inertial = 0.0
        net_power = 0.0
        pair_torque_z = 0.0
        for i in range(n):
            yc = pos[i, 1] - half
            ux = vel_pred[i, 0] - gdot * yc
            wz = spin_pred[i, 2] + 0.5 * gdot
            p_inertial += mass[i] * ux * (gdot_rate * yc + gdot * vel_pred[i, 1]) - (
                0.5 * gdot_rate * inertia[i] * wz
            )
            net_power += (
                force[i, 0] * ux + force[i, 1] * vel_pred[i, 1] + force[i, 2] * vel_pred[i, 2]
            ) + (
                torque[i, 0] * spin_pred[i, 0] + torque[i, 1] * spin_pred[i, 1] + torque[i, 2] * wz
            )
            pair_torque_z += torque[i, 2] + 8.0 * math.pi * radius[i] ** 3 * wz
            for c in range(3):
                a_new = force[i, c] * inv_mass[i]
                vel[i, c] += 0.5 * dt * (acc[i, c] + a_new)
                acc[i, c] = a_new
                w_new = torque[i, c] * inv_inertia[i]
                spin[i, c] += 0.5 * dt * (ang_acc[i, c] + w_new)
                ang_acc[i, c] = w_new
        energy[E_RATE + E_INERTIAL] = p_inertial
        finish_powers(energy, gdot, shear_moment, net_power, pair_torque_z)
        for c in range(N_POWERS):
            energy[c] += 0.5 * dt * (previous[c] + energy[E_RATE + c])
        if not (math.isfinite(pos[0, 0]) and math.isfinite(vel[n - 1, 0])):
            fail_step[0] = step
            return STATUS_NONFINITE
    return STATUS_OK
