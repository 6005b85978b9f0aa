"""Particle inertia in the implicit scheme (St > 0): the pieces the stepper adds to the overdamped
one (implicit.py) when the solver carries masses (layout.SV_MASSES nonzero).

Equations of motion (model.md §1.1, code units: lengths a_1, time 1/gdot_ref, forces
mu gdot_ref a_1^2; mass m_i = St (4/3) pi a_i^3, moment I_i = 0.4 m_i a_i^2):

    M dV/dt = F_S(V, x, t) + F_L(V, x) + F_C(x) + F_A(x)

Time discretisation: the velocities by backward Euler, the positions by the trapezoidal rule,

    (M/dt + R_S + R_L + dt K_C) V_{n+1} = (M/dt) V_n + R_S V_inf - sum_p R_p V_off,p + F_C + F_A,
    x_{n+1} = x_n + dt (V_n + V_{n+1}) / 2,

the forces taken at (x_{n+1}, t_{n+1}) and the trapezoid's end point found by the overdamped
stepper's corrector iteration (implicit.trapezoidal_iteration; Heun's single corrector with
``stepper: heun``). The solve is the overdamped one with the diagonal shifted by M/dt (better
conditioned). As M -> 0 the step is the overdamped trapezoidal one. Backward Euler is L-stable:
a step far longer than the inertial relaxation time tau = m / (6 pi a) = 2 St a^2 / 9 is stable,
and for forcing that varies linearly in time it reproduces the exact lag -tau dV0/dt of the
slow manifold V = V0 - tau dV0/dt + O(tau^2); the lag's error is then O(tau dt) per unit of
d^2V0/dt^2, first order in dt relative to the lag (docs/integrators.md has the measured numbers).

Energy balance (docs/energy_balance.md, "Inertial"): the stage powers of
:func:`sheared.kernels.stage.stage_power` infer the lubrication dissipation from the net force
on each sphere, which is here M (V_{n+1} - V_n)/dt rather than zero; :func:`add_inertial_force`
adds it to the solve's residual before the powers are taken, and :func:`inertial_power_6` is
the inertial power P_inertial. The powers at the end of a step are those at the start of the
next (carried in the energy accumulator's E_RATE entries), so each step's trapezoid costs no
extra solve.
"""

from __future__ import annotations

import numba as nb

from sheared.kernels import forces as kf
from sheared.kernels import layout as kl

#: Largest growth of the step from one step to the next in an inertial run. A run starts at
#: the affine velocities, off the slow manifold: the velocities of close pairs relax within the
#: squeeze time m_red / X_A(h_inner) (2.2e-6 / gdot_ref at St = 0.005), far below a step. Backward
#: Euler damps that transient stably, but the trapezoid x_{n+1} = x_n + dt (V_n + V_{n+1}) / 2
#: would move every pair by dt / 2 times the transient's velocity jump (~4e-4 a_1 at 400 steps
#: per period, as large as the close gaps). The run therefore starts at the squeeze time
#: (Setup.startup_dt) and the step grows by at most this factor per step
#: (implicit.advance_implicit): when the step reaches a mode's relaxation time, the mode has
#: decayed over about four of them.
STEP_GROWTH = 1.25


@nb.njit(cache=True)
def is_inertial(solver) -> bool:
    """Whether the solver carries masses (the implicit-inertia scheme)."""
    masses = solver[kl.SV_MASSES]
    return masses.shape[0] > 0 and masses[0, 0] > 0.0


@nb.njit(cache=True)
def add_inertial_force(residual, vel, vel_old, mass_dt):
    """residual += (M/dt) (V - V_n): with it the residual of the shifted solve becomes the net
    drag + pair force on each sphere, M dV/dt, as :func:`sheared.kernels.stage.stage_power`
    expects."""
    for i in range(vel.shape[0]):
        for c in range(3):
            residual[i, c] += mass_dt[i, 0] * (vel[i, c] - vel_old[i, c])
            residual[i, c + 3] += mass_dt[i, 1] * (vel[i, c + 3] - vel_old[i, c + 3])


@nb.njit(cache=True)
def inertial_power_6(pos, vel, masses, box, gdot, gdot_rate):
    """P_inertial = sum_i m_i u'_i . dU_inf(x_i)/dt + I_i w'_i . dOmega_inf/dt for velocities
    ``vel`` (N, 6) = (u, w) and ``masses`` (N, 2) = (m, I); dU_inf/dt = (gdot_rate (y - L/2)
    + gdot u_y) e_x, dOmega_inf/dt = -gdot_rate/2 e_z (docs/energy_balance.md)."""
    half = 0.5 * box
    out = 0.0
    for i in range(pos.shape[0]):
        yc = pos[i, 1] - half
        ux = vel[i, 0] - gdot * yc
        wz = vel[i, 5] + 0.5 * gdot
        out += masses[i, 0] * ux * (gdot_rate * yc + gdot * vel[i, 1])
        out -= 0.5 * gdot_rate * masses[i, 1] * wz
    return out


@nb.njit(cache=True)
def kinetic_energy_6(pos, vel, masses, box, gdot):
    """Kinetic energy of the motion relative to the imposed flow, sum m |u'|^2/2 + I |w'|^2/2."""
    half = 0.5 * box
    out = 0.0
    for i in range(pos.shape[0]):
        ux = vel[i, 0] - gdot * (pos[i, 1] - half)
        wz = vel[i, 5] + 0.5 * gdot
        out += 0.5 * masses[i, 0] * (ux * ux + vel[i, 1] ** 2 + vel[i, 2] ** 2)
        out += 0.5 * masses[i, 1] * (vel[i, 3] ** 2 + vel[i, 4] ** 2 + wz * wz)
    return out


@nb.njit(cache=True)
def carried_rates(energy, rates):
    """The powers at the start of the step: those the previous step ended with (E_RATE
    entries). Returns False when there are none yet (NaN: set by the driver before the
    initial state's powers are known)."""
    for c in range(kf.N_POWERS):
        rates[c] = energy[kf.E_RATE + c]
    return rates[kf.E_INPUT] == rates[kf.E_INPUT]


@nb.njit(cache=True)
def carry_rates(rates, energy):
    """Keep the powers at the end of the step for the next step's trapezoid."""
    for c in range(kf.N_POWERS):
        energy[kf.E_RATE + c] = rates[c]
