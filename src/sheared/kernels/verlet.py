"""The reference integrator: small-inertia modified velocity-Verlet (model.md §1.1).

    x(n+1)     = x(n) + dt v(n) + dt^2/2 a(n)
    v(n+1/2)   = v(n) + dt/2 a(n)                 (predicted; all forces use it)
    a(n+1)     = F(x(n+1), v(n+1/2)) / m
    v(n+1)     = v(n) + dt/2 (a(n) + a(n+1))

and likewise for spins with torque / moment of inertia. The clock advances first, so the imposed
flow and the Lees-Edwards shift (protocol.py) are taken at t(n+1). The whole step loop runs
compiled; the Python driver calls :func:`advance` once per stress sample.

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

from sheared.kernels import layout as kl
from sheared.kernels.forces import (
    E_INERTIAL,
    E_RATE,
    N_POWERS,
    P_BOX,
    STATUS_NEIGHBOUR_OVERFLOW,
    STATUS_NONFINITE,
    STATUS_OK,
    compute_forces,
    finish_powers,
)
from sheared.kernels.lees_edwards import wrap_into_box
from sheared.kernels.neighbours import refresh_pair_list
from sheared.kernels.protocol import lees_edwards_shift, shear_acceleration, shear_rate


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


@nb.njit(cache=True)
def advance(n_steps, t_start, dt, motion, model, inertia, shear, plist, out, tally, fail_step):
    """Advance ``n_steps`` steps of length ``dt`` from time ``t_start``.

    ``motion``, ``model``, ``inertia``, ``plist``, ``out`` and ``tally`` are the tuples of
    kernels/layout.py. The stresslet sums of the last step are accumulated into the stress of
    ``out``. The tally's ``energy`` (forces.N_ENERGY) accumulates the trapezoid integrals of
    the powers; on entry its rates are those of the last force evaluation (the previous step,
    or the initial one). The pair list is refreshed after every drift
    (:func:`sheared.kernels.neighbours.refresh_pair_list`). Returns a status code; on failure
    ``fail_step[0]`` is the step (0-based within this call).
    """
    pos = motion[kl.V_POS]
    box = model[kl.M_PARAMS][P_BOX]
    energy = tally[kl.T_ENERGY]
    previous = np.empty(N_POWERS)
    for step in range(n_steps):
        t_old = t_start + step * dt
        t = t_start + (step + 1) * dt
        gdot_mid = shear_rate(0.5 * (t_old + t), shear)
        max_disp2 = _drift(dt, gdot_mid, motion, plist[kl.PL_DISP], box)
        shift, u_shift = lees_edwards_shift(t, box, shear)
        wrap_into_box(pos, motion[kl.V_VEL], motion[kl.V_VEL_PRED], box, shift, u_shift)
        if not refresh_pair_list(pos, box, shift, shear, max_disp2, abs(gdot_mid) * dt, plist):
            fail_step[0] = step
            return STATUS_NEIGHBOUR_OVERFLOW
        gdot = shear_rate(t, shear)
        for c in range(N_POWERS):
            previous[c] = energy[E_RATE + c]
        status, shear_moment = compute_forces(
            pos,
            motion[kl.V_VEL_PRED],
            motion[kl.V_SPIN_PRED],
            model,
            plist,
            (shift, u_shift, gdot),
            dt,
            step == n_steps - 1,
            out,
            tally,
            False,
        )
        if status != STATUS_OK:
            fail_step[0] = step
            return status
        p_inertial, net_power, pair_torque_z = _kick(
            dt, gdot, shear_acceleration(t, shear), motion, model, inertia, out, box
        )
        energy[E_RATE + E_INERTIAL] = p_inertial
        finish_powers(energy, gdot, shear_moment, net_power, pair_torque_z)
        for c in range(N_POWERS):
            energy[c] += 0.5 * dt * (previous[c] + energy[E_RATE + c])
        vel = motion[kl.V_VEL]
        if not (math.isfinite(pos[0, 0]) and math.isfinite(vel[pos.shape[0] - 1, 0])):
            fail_step[0] = step
            return STATUS_NONFINITE
    return STATUS_OK


@nb.njit(cache=True, inline="always")
def _drift(dt, gdot_mid, motion, disp, box):
    """Positions to x(n+1), predicted velocities and spins v(n+1/2); the non-affine
    displacements since the last list build. Returns the largest |disp|^2."""
    pos, vel, spin, acc, ang_acc, vel_pred, spin_pred = motion  # layout.MOTION_FIELDS
    half = 0.5 * box
    max_disp2 = 0.0
    for i in range(pos.shape[0]):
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
    return max_disp2


@nb.njit(cache=True, inline="always")
def _kick(dt, gdot, gdot_rate, motion, model, inertia, out, box):
    """Velocities and spins to v(n+1) from the new forces; returns the per-sphere power sums
    at the predicted velocities (relative ones: ux, wz): the inertial power (see
    :func:`inertial_power`) and those that :func:`finish_powers` needs."""
    pos, vel, spin, acc, ang_acc, vel_pred, spin_pred = motion  # layout.MOTION_FIELDS
    mass, moment, inv_mass, inv_moment = inertia  # layout.INERTIA_FIELDS
    force = out[kl.F_FORCE]
    torque = out[kl.F_TORQUE]
    radius = model[kl.M_RADIUS]
    half = 0.5 * box
    p_inertial = 0.0
    net_power = 0.0
    pair_torque_z = 0.0
    for i in range(pos.shape[0]):
        yc = pos[i, 1] - half
        ux = vel_pred[i, 0] - gdot * yc
        wz = spin_pred[i, 2] + 0.5 * gdot
        p_inertial += mass[i] * ux * (gdot_rate * yc + gdot * vel_pred[i, 1]) - (
            0.5 * gdot_rate * moment[i] * wz
        )
        net_power += (
            force[i, 0] * ux + force[i, 1] * vel_pred[i, 1] + force[i, 2] * vel_pred[i, 2]
        ) + (torque[i, 0] * spin_pred[i, 0] + torque[i, 1] * spin_pred[i, 1] + torque[i, 2] * wz)
        pair_torque_z += torque[i, 2] + 8.0 * math.pi * radius[i] ** 3 * wz
        for c in range(3):
            a_new = force[i, c] * inv_mass[i]
            vel[i, c] += 0.5 * dt * (acc[i, c] + a_new)
            acc[i, c] = a_new
            w_new = torque[i, c] * inv_moment[i]
            spin[i, c] += 0.5 * dt * (ang_acc[i, c] + w_new)
            ang_acc[i, c] = w_new
    return p_inertial, net_power, pair_torque_z
