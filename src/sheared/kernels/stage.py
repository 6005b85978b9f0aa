"""One stage of the implicit scheme: the velocities at a state (x, t) for a step dt, and the
powers of the energy balance at those velocities.

:func:`solve_stage` is the piece every implicit stepper and the stress sampling share: it
collects the close pairs at ``x`` (active_set.py), sets the implicit spring terms of a step
``dt`` and solves the force balance (solver.py)

    (R_S + R_L + dt K_C) V = R_S V_inf - sum_p R_p V_off,p + F_C(x) + F_A(x)

with the contact active set iterated to consistency. :func:`stage_power` then evaluates the
power input and the dissipation at the solved velocities (docs/energy_balance.md).
"""

from __future__ import annotations

import math

import numba as nb

from sheared.kernels import active_set as ka
from sheared.kernels import forces as kf
from sheared.kernels import layout as kl
from sheared.kernels import pair_laws as law
from sheared.kernels.protocol import lees_edwards_shift, shear_rate
from sheared.kernels.solver import build_rhs, solve_velocities

# Indices of the integrator control vector. C_FP_*: the trapezoidal stepper's corrector
# iteration (implicit.trapezoidal_iteration): C_FP_TOL its stopping position change in a_1
# (0 = Heun, no iteration), C_FP_MAXITER its most extra solves, C_FP_DEPTH its Anderson depth,
# C_FP_STALL the extra solves without progress after which it gives up (0 = never),
# C_FP_CONTACT 1 to leave steps that start with a contact at Heun's single corrector, 0 to
# iterate them too.
# C_PC_REFRESH: 1 to refactor the preconditioner at every solve of a stage with contacts,
# 0 once per step only. C_PC_LAZY: 1 to build an asked-for factorisation only once a solve
# needs a CG iteration (solver.solve_velocities' ``lazy``), 0 at once.
# C_PRECONDITIONER: solver.PC_INCOMPLETE_CHOLESKY or solver.PC_BLOCK_JACOBI. C_PREDICT_SLIDES:
# 1 to start each stage's active set with the contacts that slide at the warm start.
(
    C_TOL,
    C_DT_MAX,
    C_DT_MIN,
    C_CG_TOL,
    C_CG_MAXITER,
    C_FP_TOL,
    C_FP_MAXITER,
    C_FP_DEPTH,
    C_PRECONDITIONER,
    C_PREDICT_SLIDES,
    C_FP_STALL,
    C_PC_REFRESH,
    C_FP_CONTACT,
    C_PC_LAZY,
) = range(14)
N_CONTROL = 14

# Integrator statistics vector (``stats`` of the tally, accumulated over a sample). I_FP_ITERS:
# extra corrector solves; I_FP_LEFT: the largest position change an iteration stopped at
# without reaching C_FP_TOL (a_1; 0 when every step converged).
(
    I_STEPS,
    I_CG_ITERS,
    I_RESOLVES,
    I_SLIDES,
    I_DT_MIN,
    I_DT_MAX,
    I_LAST_DT,
    I_MAX_RESIDUAL,
    I_FP_ITERS,
    I_FP_LEFT,
) = range(10)
N_ISTAT = 10

STATUS_CG_FAILED = 4
STATUS_STEP_TOO_SMALL = 5

#: Most solves of one stage while the contact active set changes.
MAX_SWEEPS = 10


@nb.njit(cache=True)
def solve_stage(
    pos, vel, t, dt, model, shear, control, plist, solver, tally, gap_override, refactor
):
    """Collect the pairs at ``pos`` (time ``t``), then solve the force balance for a step
    ``dt`` with the contact active set iterated to consistency (``refactor``: build a fresh
    preconditioner). ``vel`` (N, 6): the warm start on entry, the solution on exit. With
    dt = 0 the springs are explicit (the instantaneous force balance of a sampling instant).
    ``gap_override`` see :func:`sheared.kernels.active_set.collect_pairs`.
    Returns (status, number of active pairs)."""
    radius, _, _, params, flags = model  # layout.MODEL_FIELDS
    pairs = plist[kl.PL_PAIRS]
    stretch = plist[kl.PL_STRETCH]
    act_k, act, precond, work, rhs, _, _, masses, mass_dt, vel_old = solver  # layout.SOLVER_FIELDS
    stats = tally[kl.T_STATS]
    inertial = set_mass_terms(masses, dt, mass_dt)
    box = params[kf.P_BOX]
    use_friction = (flags & kf.USE_FRICTION) != 0
    shift, u_shift = lees_edwards_shift(t, box, shear)
    gdot = shear_rate(t, shear)
    m = ka.collect_pairs(pos, model, plist, shift, u_shift, solver, gap_override, tally)
    if tally[kl.T_DIAG][kf.D_BAD_I] >= 0:
        return kf.STATUS_OVERLAP, m
    ka.set_spring_terms(act, act_k, m, dt, params[kf.P_KT], use_friction, stretch)
    predicted = use_friction and dt > 0.0 and control[C_PREDICT_SLIDES] != 0.0
    # A contact's springs (dt k_n, dt k_t) are the stiffest terms of the matrix, and the
    # active-set sweeps switch them on and off: a factor from another stage or sweep then
    # costs more CG iterations than a fresh one (docs/integrators.md, "Contact-rich steps").
    # Contact-free solves keep the first stage's factor.
    touching = control[C_PC_REFRESH] != 0.0 and tally[kl.T_DIAG][kf.D_N_CONTACTS] > 0
    if predicted:
        ka.predict_slides(act, act_k, m, pairs, radius, vel, stretch, dt, params)
    for sweep in range(MAX_SWEEPS):
        build_rhs(pos, radius, box, gdot, act_k, act, m, pairs, rhs)
        if inertial:
            add_momentum(mass_dt, vel_old, rhs)
        iters, residual = solve_velocities(
            radius,
            mass_dt,
            act_k,
            act,
            m,
            pairs,
            rhs,
            vel,
            precond,
            control[C_CG_TOL],
            int(control[C_CG_MAXITER]),
            work,
            int(control[C_PRECONDITIONER]) + 1 if refactor or touching else 0,
            control[C_PC_LAZY] != 0.0,
        )
        if iters < 0:
            return STATUS_CG_FAILED, m
        stats[I_CG_ITERS] += iters
        if residual > stats[I_MAX_RESIDUAL]:
            stats[I_MAX_RESIDUAL] = residual
        changes = ka.contact_check(
            act, act_k, m, pairs, radius, vel, stretch, dt, params, use_friction,
            predicted and sweep == 0,
        )  # fmt: skip
        stats[I_SLIDES] += changes
        if changes == 0:
            break
    if not math.isfinite(vel[0, 0]) or not math.isfinite(vel[vel.shape[0] - 1, 5]):
        return kf.STATUS_NONFINITE, m
    return kf.STATUS_OK, m


@nb.njit(cache=True)
def set_mass_terms(masses, dt, mass_dt):
    """The solver's inertial diagonal for a step ``dt``: ``mass_dt`` = ``masses`` / dt (m_i/dt,
    I_i/dt), or zero when the scheme is overdamped (zero masses) or dt = 0 (an instantaneous
    force balance). Returns whether the step is inertial."""
    if dt <= 0.0 or masses.shape[0] == 0 or masses[0, 0] == 0.0:
        mass_dt[:] = 0.0
        return False
    inv_dt = 1.0 / dt
    for i in range(masses.shape[0]):
        mass_dt[i, 0] = masses[i, 0] * inv_dt
        mass_dt[i, 1] = masses[i, 1] * inv_dt
    return True


@nb.njit(cache=True)
def add_momentum(mass_dt, vel_old, rhs):
    """rhs += (M/dt) V_n: the backward-Euler momentum term of the inertial scheme."""
    for i in range(rhs.shape[0]):
        for c in range(3):
            rhs[i, c] += mass_dt[i, 0] * vel_old[i, c]
            rhs[i, c + 3] += mass_dt[i, 1] * vel_old[i, c + 3]


@nb.njit(cache=True, inline="always")
def _pair_force_x(row, a_i, a_j, dux, duy, duz, un, vel, i, j):
    """The x component of the velocity-dependent pair force of
    :func:`sheared.kernels.solver.pair_response` (its terms added one by one)."""
    nx = row[ka.A_NX]
    ny = row[ka.A_NY]
    nz = row[ka.A_NZ]
    fx = -((row[ka.A_RES] + row[ka.A_KN_DT]) * un * nx + row[ka.A_RES + 1] * (dux - un * nx))
    fx += row[ka.A_RES + 2] * (vel[i, 4] * nz - vel[i, 5] * ny)
    fx += row[ka.A_RES + 3] * (vel[j, 4] * nz - vel[j, 5] * ny)
    kt_dt = row[ka.A_KT_DT]
    if kt_dt > 0.0:
        wx, wy, wz = law.contact_spin(
            a_i, vel[i, 3], vel[i, 4], vel[i, 5], a_j, vel[j, 3], vel[j, 4], vel[j, 5]
        )
        px, _, _ = law.tangential_slip(dux, duy, duz, wx, wy, wz, nx, ny, nz)
        fx -= kt_dt * px
    return fx


@nb.njit(cache=True)
def stage_power(pos, vel, model, gdot, pairs, solver, rates, tpow, phase):
    """Powers of the energy balance at the velocities ``vel`` (N, 6) of a solved stage.

    Overwrites rates[E_INPUT ... E_INERTIAL] (forces.py indices; E_INERTIAL is zero here):
    * P_in = gdot sum_pairs [F_x r_y + (T_i + T_j)_z / 2], the pair forces and torques being
      those of the stage's force balance: lubrication, the contact springs at the end of the
      step (F_C(x) + dt K_C V, or the Coulomb force of a sliding contact) and the attraction;
    * the drag dissipation sum_i 6 pi a_i |u_i - U_inf|^2 + 8 pi a_i^3 |w_i - Omega_inf|^2;
    * the lubrication dissipation -sum_pairs (F^L . du + T^L_i . w_i + T^L_j . w_j) >= 0;
    * the power absorbed by the contacts, F_n (du . n) - F_t . v_t, and by the attraction,
      -sum_pairs F_A (du . n).
    The pair force and torque on each sphere are F^P = r - F^S, with r the solve's residual
    b - A V (~0, the solver's work[0]) and F^S the drag. With u' = u - U_inf,
    w' = w - Omega_inf and du = u_i - u_j - image u_sh e_x (image = +-1 for the pairs across
    the sheared faces):
        sum_pairs F_x r_y = -sum_i F^P_x (y_i - L/2) + L sum_pairs image F_x,
        P_in + sum_pairs (F . du + T_i . w_i + T_j . w_j) = sum_i (F^P . u' + T^P . w')
                                                          = D_drag + sum_i r . V',
        sum_pairs F_A . du = sum_i F^A_i . u_i - u_sh sum_pairs image F_A,x,
    so the lubrication dissipation follows from the contact and attraction parts and only
    the contacts and the pairs across the faces (the solver's ``special`` rows, from
    :func:`sheared.kernels.active_set.collect_pairs`, with the net attraction on each sphere
    in ``attraction``) are visited: the memory traffic of a pass over all pairs would cost as
    much as a conjugate-gradient iteration. The balance P_in = D_drag + D_lub + W_contact +
    W_vdw then holds up to the residual's power sum r . V'.
    ``tpow[k, phase]`` receives the tangential power -F_t . v_t of contact k; with phase 0
    also ``tpow[k, 2]`` = 1 if the contact slides in this stage, else 0 (other pairs: unset).
    """
    radius, _, _, params, flags = model  # layout.MODEL_FIELDS
    box = params[kf.P_BOX]
    act_k, act, _, _, _, _, special, _, _, _ = solver  # layout.SOLVER_FIELDS
    u_shift = gdot * box
    # (arrays, not the state tuples, go to the per-row function: a reference count each)
    coefficients = (params[kf.P_KN], (flags & kf.USE_FRICTION) != 0, u_shift, phase)
    sums = (0.0, 0.0, 0.0)
    for q in range(special[0]):
        p = special[1 + q]
        sums = _special_row_power(act[p], act_k[p], vel, radius, pairs, coefficients, tpow, sums)
    w_contact, image_fx, image_fa = sums
    d_drag, residual_power, moment, attraction_power = _sphere_power_sums(
        pos, vel, radius, box, gdot, solver[kl.SV_WORK][0], solver[kl.SV_ATTRACTION]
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
def _special_row_power(row, k, vel, radius, pairs, coefficients, tpow, sums):
    """Add one contact or cross-face row's terms to ``sums`` = (W_contact, sum image F_x,
    sum image F_A,x) of :func:`stage_power`; ``coefficients`` = (k_n, friction on, u_sh,
    phase). Returns the new sums."""
    k_n, use_friction, u_shift, phase = coefficients
    w_contact, image_fx, image_fa = sums
    i = pairs[0, k]
    j = pairs[1, k]
    a_i = radius[i]
    a_j = radius[j]
    nx = row[ka.A_NX]
    ny = row[ka.A_NY]
    nz = row[ka.A_NZ]
    dux = vel[i, 0] - vel[j, 0] - row[ka.A_OFF]
    duy = vel[i, 1] - vel[j, 1]
    duz = vel[i, 2] - vel[j, 2]
    un = dux * nx + duy * ny + duz * nz
    power_t = 0.0
    slides = 0.0
    spring = 0.0  # explicit normal spring force magnitude held in A_FN
    if ka.is_contact(row):
        spring = law.normal_spring(k_n, -row[ka.A_GAP])
        w_contact += (spring + row[ka.A_KN_DT] * un) * un
        if use_friction:
            wx, wy, wz = law.contact_spin(
                a_i, vel[i, 3], vel[i, 4], vel[i, 5], a_j, vel[j, 3], vel[j, 4], vel[j, 5]
            )
            sx, sy, sz = law.tangential_slip(dux, duy, duz, wx, wy, wz, nx, ny, nz)
            power_t = -(row[ka.A_FT] * sx + row[ka.A_FT + 1] * sy + row[ka.A_FT + 2] * sz)
            kt_dt = row[ka.A_KT_DT]
            if kt_dt > 0.0:
                power_t += kt_dt * (sx * sx + sy * sy + sz * sz)
            elif kt_dt == ka.CONTACT_SLIDING:
                slides = 1.0
            w_contact += power_t
    if phase == 0:
        tpow[k, 0] = power_t
        tpow[k, 2] = slides
    else:
        tpow[k, 1] = power_t
    if row[ka.A_OFF] != 0.0:
        # across the sheared faces (image = A_OFF / u_shift): the pair's total x force
        image = round(row[ka.A_OFF] / u_shift)
        fx = _pair_force_x(row, a_i, a_j, dux, duy, duz, un, vel, i, j)
        image_fx += image * (fx + row[ka.A_FN] + row[ka.A_FT])
        image_fa += image * (row[ka.A_FN] + spring * nx)  # A_FN = (F_A - spring) n
    return w_contact, image_fx, image_fa


@nb.njit(cache=True, inline="always")
def _sphere_power_sums(pos, vel, radius, box, gdot, residual, attraction):
    """Per-sphere sums of :func:`stage_power`: drag dissipation, the residual's power, the
    pair shear moment -sum_i F^P_x (y_i - L/2) + sum_i T^P_z / 2, and sum_i F^A_i . u_i."""
    half = 0.5 * box
    d_drag = 0.0
    residual_power = 0.0
    moment = 0.0
    attraction_power = 0.0
    for i in range(pos.shape[0]):
        ct = law.translational_drag(radius[i])
        cr = law.rotational_drag(radius[i])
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
    return d_drag, residual_power, moment, attraction_power
