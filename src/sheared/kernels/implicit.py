"""Overdamped (St -> 0) integrator with implicit contact springs and adaptive steps.

Each step solves the force balance of every sphere for the velocities V = (u_i, w_i):

    (R_S + R_L + dt K_C) V = R_S V_inf - sum_p R_p V_off,p + F_C(x_n) + F_A(x_n)

R_S: one-body Stokes drag; R_L: the pair lubrication resistance (model.md §3); K_C: the
stiffness of the contact springs (normal k_n n n on the relative translation, tangential k_t on
the contact-point slip of sticking contacts), so that the contact forces are evaluated at the
end of the step, F_C(x_n) + dt K_C V (backward Euler in the springs): the step is not limited by
k_n or k_t. V_off,p carries the Lees-Edwards velocity offset of pairs across the sheared faces.
Coulomb sliding is enforced by an active-set iteration (active_set.py); the solve is
preconditioned conjugate gradients (solver.py); one stage, collect + solve, is
:func:`sheared.kernels.stage.solve_stage`.

This module is the stepper: Heun's predictor-corrector over those stages. Its pieces are
:func:`fit_step` (the equal-step schedule under the displacement budget, solving the first
stage), :func:`predict`, :func:`average_stretches` and :func:`advance_positions` (the
trapezoid position update, wrapping and pair-list refresh); another stepper can reuse them.
The step is adapted so that no sphere moves (non-affinely) by more than ``tol * a_1`` and no
gap closes by more than ``tol * max(h, h_inner)`` per step, and always lands exactly on the end
of the interval.

Energy balance (docs/energy_balance.md): after each stage's solve
:func:`sheared.kernels.stage.stage_power` evaluates the power input and the dissipation at the
stage's velocities; the step adds their trapezoid average times dt to the accumulator, plus the
Coulomb dissipation of sliding contacts.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from sheared.kernels import active_set as ka
from sheared.kernels import forces as kf
from sheared.kernels import inertia as kin
from sheared.kernels import layout as kl
from sheared.kernels import pair_laws as law
from sheared.kernels.lees_edwards import wrap_into_box
from sheared.kernels.neighbours import pair_history, refresh_pair_list
from sheared.kernels.protocol import (
    box_strain,
    equal_steps,
    lees_edwards_shift,
    shear_acceleration,
    shear_rate,
)
from sheared.kernels.stage import (
    C_DT_MAX,
    C_DT_MIN,
    C_FP_CONTACT,
    C_FP_DEPTH,
    C_FP_MAXITER,
    C_FP_STALL,
    C_FP_TOL,
    C_TOL,
    I_DT_MAX,
    I_DT_MIN,
    I_FP_ITERS,
    I_FP_LEFT,
    I_LAST_DT,
    I_RESOLVES,
    I_STEPS,
    STATUS_STEP_TOO_SMALL,
    solve_stage,
    stage_power,
)
from sheared.steps import RECALL_STEPS_PER_SAMPLE

#: Most re-solves of a first stage with a shorter step before the step is taken anyway.
MAX_ATTEMPTS = 30
#: A first stage is accepted at up to this multiple of its displacement budget.
BUDGET_SLACK = 1.5

#: Workspace of the Heun step (``heun`` tuple, :func:`heun_workspace`).
HEUN_FIELDS = (
    "pos_pred",  # (N, 3) predicted positions x* = x_n + dt u1 (unwrapped)
    "vel_pred",  # (N, 6) corrector velocities V2
    "stretch_old",  # (capacity, 3) stretches at the start of the step
    "slip",  # (capacity, 3) sum of both stages' tangential slips
    "no_override",  # (capacity,) inf: the geometric gaps
    "gap_pred",  # (capacity,) first-order gaps at the end of the step (inf: none)
    "gap_now",  # (capacity,) gaps at the start of the step
    "no_velocity",  # (N, 3) zeros: wrap_into_box's second velocity array
    "tpow",  # (capacity, 3) tangential power of each stage, and whether stage 1 slid
    "rates1",  # (forces.N_POWERS,) powers of stage 1
    "rates2",  # (forces.N_POWERS,) powers of stage 2
    "fp_g",  # (N, 3) the trapezoidal map's value G(x) (trapezoidal_iteration)
    "fp_f",  # (N, 3) its residual G(x) - x
    "fp_history_g",  # (Anderson depth, N, 3) earlier map values
    "fp_history_f",  # (Anderson depth, N, 3) earlier residuals
)
(
    H_POS_PRED,
    H_VEL_PRED,
    H_STRETCH_OLD,
    H_SLIP,
    H_NO_OVERRIDE,
    H_GAP_PRED,
    H_GAP_NOW,
    H_NO_VELOCITY,
    H_TPOW,
    H_RATES1,
    H_RATES2,
    H_FP_G,
    H_FP_F,
    H_FP_HISTORY_G,
    H_FP_HISTORY_F,
) = range(len(HEUN_FIELDS))


#: The period recall (``recall`` tuple) of the trapezoidal stepper in an oscillation: per slot
#: (one step of a period: its sampling interval times RECALL_STEPS_PER_SAMPLE plus the step's
#: index within the interval) the step dt, the step's non-affine end-point increment (N, 3;
#: flow direction less the exact affine advection, so that a sphere re-imaged across a sheared
#: face since gets the same guess) and the end velocities less the affine flow (N, 6).
RECALL_FIELDS = ("dt", "step", "velocity")
R_DT, R_STEP, R_VELOCITY = range(len(RECALL_FIELDS))
#: A slot is the same step of the last period when its dt agrees to this relative precision.
RECALL_DT_MATCH = 1e-9


@nb.njit(cache=True)
def heun_workspace(n, capacity, depth):
    """Work arrays of :func:`advance_implicit` (:data:`HEUN_FIELDS`) for ``n`` spheres,
    ``capacity`` pairs and an Anderson ``depth``, made once per run: allocating them at every
    sample made the allocator map and fault in fresh pages each time once they passed its
    threshold, which cost 35-40% of an idle period at N = 4000 (benchmarks/scaling.py).
    :func:`reset_heun_workspace` gives them the values a fresh workspace has."""
    return (
        np.empty((n, 3)),
        np.empty((n, 6)),
        np.empty((capacity, 3)),
        np.zeros((capacity, 3)),
        np.full(capacity, np.inf),
        np.full(capacity, np.inf),
        np.zeros(capacity),
        np.zeros((n, 3)),
        np.empty((capacity, 3)),  # written for every pair before it is read
        np.zeros(kf.N_POWERS),
        np.zeros(kf.N_POWERS),
        np.empty((n, 3)),
        np.empty((n, 3)),
        np.empty((depth, n, 3)),
        np.empty((depth, n, 3)),
    )


@nb.njit(cache=True)
def reset_heun_workspace(heun):
    """The values a fresh :func:`heun_workspace` starts with, in the arrays that are read
    before they are written, so that every sampling interval starts from the same workspace
    (a run resumed from a checkpoint stays identical to one that was not stopped). The other
    arrays are written before they are read; ``no_override`` is never written."""
    heun[H_SLIP][:] = 0.0
    heun[H_GAP_PRED][:] = np.inf
    heun[H_GAP_NOW][:] = 0.0
    heun[H_RATES1][:] = 0.0
    heun[H_RATES2][:] = 0.0


@nb.njit(cache=True)
def advance_implicit(
    t_start, t_end, dt_proposal, pos, vel, model, shear, control, plist, solver, tally,
    recall, slot_base, heun,
):  # fmt: skip
    """Integrate the overdamped dynamics from ``t_start`` to exactly ``t_end``.

    Heun predictor-corrector: velocities V1 at (x_n, t_n), a predicted x* = x_n + dt u1 (kept
    unwrapped so that both stages see the same images), V2 at (x*, t_{n+1}), then
    x_{n+1} = x_n + dt (u1 + u2) / 2 and likewise for the tangential stretches. Second order:
    the O(dt^2)-per-step gap drift of a forward-Euler update of rotating close pairs, which
    would open contacts spuriously, becomes O(dt^3).

    ``model``, ``plist``, ``solver`` and ``tally`` are the tuples of kernels/layout.py;
    ``control`` the vector of stage.C_* entries. ``vel`` (N, 6) holds (u, w): on entry the
    warm start, on exit the corrector velocities. Returns (status, next proposed dt). The
    tally's ``stats`` accumulates steps, CG iterations, re-solves, active-set changes and the
    range of steps used; its ``energy`` (forces.N_ENERGY) the energy integrals: dt times the
    mean of the two stages' powers, and for each contact that slid in the step (or was opened,
    or capped by the Coulomb limit at the end of the step) its tangential work minus the
    change of its stretch energy.

    ``recall`` (:data:`RECALL_FIELDS`) and ``slot_base``: the period recall of the trapezoidal
    stepper and the slot of this interval's first step (-1: none; see :func:`recall_guess`).
    ``heun``: the run's :func:`heun_workspace`, reset here.
    """
    reset_heun_workspace(heun)
    dt_max = control[C_DT_MAX]
    dt_min = control[C_DT_MIN]
    t = t_start
    # Equal steps across the interval, their number set by the budget at its start. In an
    # oscillation the schedule then repeats every period and mirrors itself between the
    # half-cycles, so the O(dt^2) errors of the forward and backward strokes cancel at the
    # stroboscopic instants; a freely growing step breaks that symmetry and raises the
    # numerical irreversibility floor ~100-fold (benchmarks/irreversibility_floor.py).
    dt_target = max(min(dt_proposal, dt_max), dt_min)
    allowed = dt_max
    inertial = kin.is_inertial(solver)
    # an inertial interval that starts below dt_max (the run's start-up, or after a budget-
    # limited interval) grows its step by inertia.STEP_GROWTH per step, up to dt_max or until
    # the displacement budget cuts a step; from there on the step is chosen as in the
    # overdamped scheme
    ramp = inertial and dt_target < dt_max
    vel_old = solver[kl.SV_VEL_OLD]
    step_in_interval = 0
    while t < t_end:
        if inertial:
            vel_old[:] = vel
        resolves = tally[kl.T_STATS][I_RESOLVES]
        status, dt, last, allowed, m = fit_step(
            t, t_end, dt_target, pos, vel, model, shear, control, plist, solver, tally, heun
        )
        if status != kf.STATUS_OK:
            return status, dt
        if inertial:
            # the first stage's solve set the step; the trapezoid starts from the state's V_n
            vel[:] = vel_old
        t_new = t_end if last else t + dt
        slot = -1
        if slot_base >= 0 and step_in_interval < RECALL_STEPS_PER_SAMPLE and not inertial:
            slot = slot_base + step_in_interval
        status = heun_step(
            (t, t_new, dt), m, pos, vel, model, shear, control, plist, solver, tally, heun,
            recall, slot,
        )  # fmt: skip
        step_in_interval += 1
        if status != kf.STATUS_OK:
            return status, dt
        _count_step(tally[kl.T_STATS], dt)
        t = t_new
        if not ramp:
            dt_target = dt
        elif tally[kl.T_STATS][I_RESOLVES] > resolves:
            ramp = False  # the displacement budget binds: from here on it sets the step
            dt_target = dt
        else:
            # the target grows, not the step: the equal cut of what is left of the interval
            # would otherwise round a 1.25-fold longer step back down to the same one
            dt_target = min(kin.STEP_GROWTH * dt_target, dt_max)
            ramp = dt_target < dt_max
    # the next interval starts from the budget of the last first stage
    proposal = max(min(allowed, dt_max), dt_min)
    if ramp:
        proposal = max(min(proposal, dt_target), dt_min)  # the ramp goes on from there
    return kf.STATUS_OK, proposal


@nb.njit(cache=True)
def fit_step(t, t_end, dt_target, pos, vel, model, shear, control, plist, solver, tally, heun):
    """Choose the step from ``t`` and solve its first stage at (x_n, t).

    What is left of the interval is cut into the fewest equal steps of at most ``dt_target``;
    when the solved velocities need a shorter step for the displacement budget, the rest is
    re-cut under that budget and the stage solved again (its implicit spring terms depend on
    dt). Returns (status, dt, whether this is the last step, the budget, active pairs).
    """
    remaining = t_end - t
    n_left = equal_steps(remaining, dt_target)
    dt = remaining / n_left
    last = n_left == 1
    gdot = shear_rate(t, shear)
    params = model[kl.M_PARAMS]
    dt_min = control[C_DT_MIN]
    allowed = control[C_DT_MAX]
    m = 0
    for _attempt in range(MAX_ATTEMPTS):
        status, m = solve_stage(
            pos, vel, t, dt, model, shear, control, plist, solver, tally,
            heun[H_NO_OVERRIDE], True,
        )  # fmt: skip
        if status != kf.STATUS_OK:
            return status, dt, last, allowed, m
        allowed = allowed_step(
            solver, m, plist[kl.PL_PAIRS], vel, pos, params[kf.P_BOX], gdot,
            control[C_TOL], params[kf.P_H_INNER],
        )  # fmt: skip
        if dt <= BUDGET_SLACK * allowed:
            break
        if dt <= dt_min * (1.0 + 1e-12):
            return STATUS_STEP_TOO_SMALL, dt, last, allowed, m
        tally[kl.T_STATS][I_RESOLVES] += 1
        n_left = equal_steps(remaining, max(allowed, dt_min))
        dt = remaining / n_left
        last = n_left == 1
    return kf.STATUS_OK, dt, last, allowed, m


@nb.njit(cache=True)
def allowed_step(solver, m, pairs, vel, pos, box, gdot, tol, h_inner):
    """Largest dt keeping non-affine displacements <= tol a_1 and gap changes <= tol gap."""
    act_k = solver[kl.SV_ACT_K]
    act = solver[kl.SV_ACT]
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
        # opening pairs count too: the budget is then the same on the way back, which keeps
        # the step schedule of an oscillation mirror-symmetric (see advance_implicit)
        closing = abs(ka.closing_speed(row, vel, pairs[0, k], pairs[1, k]))
        if closing > 0.0:
            limit = tol * max(row[ka.A_GAP], h_inner) / closing
            if limit < dt:
                dt = limit
    return dt


@nb.njit(cache=True)
def heun_step(times, m, pos, vel, model, shear, control, plist, solver, tally, heun, recall, slot):
    """The rest of a Heun step whose first stage :func:`fit_step` solved: predictor,
    corrector stage at (x*, t_new), the energy trapezoid, the averaged stretches and the
    position update. ``times`` = (t, t_new, dt); ``m`` the first stage's active pairs;
    ``recall``, ``slot``: the trapezoidal stepper's period recall and this step's slot in it
    (-1: none). Returns a status."""
    t, t_new, dt = times
    pairs = plist[kl.PL_PAIRS]
    energy = tally[kl.T_ENERGY]
    gdot = shear_rate(t, shear)
    gdot_new = shear_rate(t_new, shear)
    rates1 = heun[H_RATES1]
    rates2 = heun[H_RATES2]
    stage_power(pos, vel, model, gdot, pairs, solver, rates1, heun[H_TPOW], 0)
    predict(dt, m, pos, vel, model, plist, solver, tally, heun)
    # corrector: the same step from the predicted state
    pos_pred = heun[H_POS_PRED]
    vel_pred = heun[H_VEL_PRED]
    symmetric = control[C_FP_TOL] > 0.0
    half = 0.5 * model[kl.M_PARAMS][kf.P_BOX]
    gaps = heun[H_GAP_PRED]
    touching = tally[kl.T_DIAG][kf.D_N_CONTACTS] > 0
    if (
        symmetric
        and slot >= 0
        and not touching
        and recall_guess(times, pos, recall, slot, shear, half, pos_pred, vel_pred)
    ):
        gaps = heun[H_NO_OVERRIDE]  # the guess is a position, not a first-order estimate
    status, m2 = solve_stage(
        pos_pred, vel_pred, t_new, dt, model, shear, control, plist, solver, tally, gaps, False
    )
    if status != kf.STATUS_OK:
        return status
    # a step that starts in contact is irreversible anyway (friction, the springs' on/off
    # switch): there the iteration buys no symmetry, and it stalls. A contact only at the
    # predicted end does not count: Euler's predictor overshoots into contacts that the
    # converged end point does not make, and Heun's corrector would then push the pair apart
    if symmetric and not (touching and control[C_FP_CONTACT] != 0.0):
        status, m2 = trapezoidal_iteration(
            times, m2, pos, vel, model, shear, control, plist, solver, tally, heun
        )
        if status != kf.STATUS_OK:
            return status
        if slot >= 0:
            remember_step(times, pos, pos_pred, vel_pred, recall, slot, shear, half)
    inertial = kin.is_inertial(solver)
    if inertial:
        kin.add_inertial_force(
            solver[kl.SV_WORK][0], vel_pred, solver[kl.SV_VEL_OLD], solver[kl.SV_MASS_DT]
        )
    stage_power(pos_pred, vel_pred, model, gdot_new, pairs, solver, rates2, heun[H_TPOW], 1)
    if inertial:
        rates2[kf.E_INERTIAL] = kin.inertial_power_6(
            pos_pred, vel_pred, solver[kl.SV_MASSES], model[kl.M_PARAMS][kf.P_BOX], gdot_new,
            shear_acceleration(t_new, shear),
        )  # fmt: skip
        # the start of the step is the end of the last one (whose solve had its own residual)
        if not kin.carried_rates(energy, rates1):
            rates1[:] = rates2
        kin.carry_rates(rates2, energy)
    for c in range(kf.N_POWERS):
        energy[c] += 0.5 * dt * (rates1[c] + rates2[c])
    ka.store_slip(
        solver[kl.SV_ACT], solver[kl.SV_ACT_K], m2, pairs, model[kl.M_RADIUS], vel_pred,
        heun[H_SLIP], 1,
    )  # fmt: skip
    if (model[kl.M_FLAGS] & kf.USE_FRICTION) != 0:
        average_stretches(dt, m2, model, plist, solver, tally, heun)
    # the overrides belong to this step only (and to this numbering of the pair list)
    heun[H_GAP_PRED][: plist[kl.PL_N_PAIRS][0]] = np.inf
    if not advance_positions(
        dt, gdot, gdot_new, pos, vel, pos_pred, vel_pred, model, shear, t_new, plist,
        heun[H_NO_VELOCITY],
    ):  # fmt: skip
        return kf.STATUS_NEIGHBOUR_OVERFLOW
    return kf.STATUS_OK


@nb.njit(cache=True)
def predict(dt, m, pos, vel, model, plist, solver, tally, heun):
    """Heun's predictor from the first stage's velocities: x* = x_n + dt u1, the stretches
    advanced by dt v_t1, and the first-order end-of-step gaps the corrector sees.

    The corrector sees each close pair at the gap of first-order kinematics,
    h_n - dt (du1 . n): the Euler predictor x* would also open every rotating pair by
    dt^2 |du_t|^2 / 2d, which at large steps exceeds the contact overlaps themselves and
    would bias the corrector's springs.
    """
    pairs, n_pairs, stretch, _ = pair_history(plist)
    radius = model[kl.M_RADIUS]
    act_k = solver[kl.SV_ACT_K]
    act = solver[kl.SV_ACT]
    gap_pred = heun[H_GAP_PRED]
    gap_now = heun[H_GAP_NOW]
    for p in range(m):
        row = act[p]
        k = act_k[p]
        gap_pred[k] = row[ka.A_GAP] - dt * ka.closing_speed(row, vel, pairs[0, k], pairs[1, k])
        gap_now[k] = row[ka.A_GAP]
    heun[H_STRETCH_OLD][:n_pairs] = stretch[:n_pairs]
    ka.store_slip(act, act_k, m, pairs, radius, vel, heun[H_SLIP], 0)
    if (model[kl.M_FLAGS] & kf.USE_FRICTION) != 0:
        ka.update_stretch(
            act, act_k, m, pairs, radius, vel, stretch, dt, model[kl.M_PARAMS][kf.P_KT], tally
        )
    pos_pred = heun[H_POS_PRED]
    for i in range(pos.shape[0]):
        for c in range(3):
            pos_pred[i, c] = pos[i, c] + dt * vel[i, c]
    heun[H_VEL_PRED][:] = vel


@nb.njit(cache=True)
def average_stretches(dt, m2, model, plist, solver, tally, heun):
    """The stretches at the end of the step: the average of both stages' slips; a contact
    that slid in the corrector keeps its Coulomb force, and the stretches of contacts opened
    by the end of the step are cleared. Adds each sliding contact's Coulomb dissipation.
    (The arrays are taken out of the state tuples once, outside the loop over contacts.)"""
    params = model[kl.M_PARAMS]
    k_t = params[kf.P_KT]
    mu_c = params[kf.P_MU_C]
    pairs, _, stretch, _ = pair_history(plist)
    act_k = solver[kl.SV_ACT_K]
    act = solver[kl.SV_ACT]
    diag, _, energy, _ = tally  # layout.TALLY_FIELDS
    old = heun[H_STRETCH_OLD]
    tpow = heun[H_TPOW]
    slip = heun[H_SLIP]
    gap_pred = heun[H_GAP_PRED]
    gap_now = heun[H_GAP_NOW]
    vel_pred = heun[H_VEL_PRED]
    for p in range(m2):
        row = act[p]
        if row[ka.A_KN] == 0.0:
            continue
        k = act_k[p]
        # energy bookkeeping: the tangential work of both stages and the stretch energy at
        # the start of the step (a contact new in the corrector had neither in stage 1)
        in_stage1 = math.isfinite(gap_pred[k]) and gap_now[k] < 0.0  # a stage-1 contact
        work_t = 0.5 * dt * ((tpow[k, 0] if in_stage1 else 0.0) + tpow[k, 1])
        e_old = law.stretch_energy(k_t, old[k, 0], old[k, 1], old[k, 2])
        if row[ka.A_KT_DT] == ka.CONTACT_OPENED:
            stretch[k, 0] = 0.0
            stretch[k, 1] = 0.0
            stretch[k, 2] = 0.0
            energy[kf.E_FRICTION] += work_t + e_old
            continue
        slid = in_stage1 and tpow[k, 2] != 0.0
        xx = old[k, 0] + 0.5 * dt * slip[k, 0]
        xy = old[k, 1] + 0.5 * dt * slip[k, 1]
        xz = old[k, 2] + 0.5 * dt * slip[k, 2]
        xi = math.sqrt(xx * xx + xy * xy + xz * xz)
        # the normal force at the end of the step: gap h_n - dt (closing_1 + closing_2) / 2
        closing2 = ka.closing_speed(row, vel_pred, pairs[0, k], pairs[1, k])
        if math.isfinite(gap_pred[k]):
            gap_end = gap_now[k] - 0.5 * (gap_now[k] - row[ka.A_GAP] + dt * closing2)
        else:
            gap_end = row[ka.A_GAP]  # a contact new in the corrector: its gap at x*
        cap = mu_c * law.normal_spring(row[ka.A_KN], max(-gap_end, 0.0)) / k_t
        if row[ka.A_KT_DT] == ka.CONTACT_SLIDING or xi > cap:
            xx, xy, xz = law.coulomb_cap(xx, xy, xz, xi, cap)
            xi = cap
            slid = True
        if slid:
            # Coulomb dissipation: tangential work less the change of the stretch energy
            energy[kf.E_FRICTION] += work_t - (0.5 * k_t * xi * xi - e_old)
        stretch[k, 0] = xx
        stretch[k, 1] = xy
        stretch[k, 2] = xz
        if xi > diag[kf.D_MAX_STRETCH]:
            diag[kf.D_MAX_STRETCH] = xi


@nb.njit(cache=True)
def advance_positions(
    dt, gdot, gdot_new, pos, vel, pos_pred, vel_pred, model, shear, t_new, plist, no_velocity
):
    """x_{n+1} = x_n + dt (u1 + u2) / 2 with the flow-direction advection by the imposed shear
    taken exactly (:func:`affine_advection`), the non-affine displacements since the last
    list build, ``vel`` <- ``vel_pred`` (the next warm start), wrapping into the box at t_new
    and the pair-list refresh. Returns False on neighbour overflow."""
    box = model[kl.M_PARAMS][kf.P_BOX]
    half = 0.5 * box
    disp = plist[kl.PL_DISP]
    t = t_new - dt
    dgamma = box_strain(t_new, shear) - box_strain(t, shear)
    max_disp2 = 0.0
    for i in range(pos.shape[0]):
        y_new = pos[i, 1] + 0.5 * dt * (vel[i, 1] + vel_pred[i, 1])
        affine, non_affine = flow_increment(
            i, dt, dgamma, gdot, gdot_new, pos, vel, pos_pred, vel_pred, y_new, half
        )
        disp[i, 0] += non_affine
        pos[i, 0] += affine + non_affine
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
    return refresh_pair_list(
        pos, box, shift_new, shear, max_disp2, 0.5 * (abs(gdot) + abs(gdot_new)) * dt, plist
    )


@nb.njit(cache=True, inline="always")
def _count_step(stats, dt):
    stats[I_STEPS] += 1
    if dt < stats[I_DT_MIN]:
        stats[I_DT_MIN] = dt
    if dt > stats[I_DT_MAX]:
        stats[I_DT_MAX] = dt
    stats[I_LAST_DT] = dt


@nb.njit(cache=True, inline="always")
def non_affine_x(u_x, gdot, y, half):
    """Flow-direction velocity of a sphere at height ``y`` relative to the imposed shear."""
    return u_x - gdot * (y - half)


@nb.njit(cache=True, inline="always")
def affine_advection(dgamma, y_start, y_end, half):
    """Flow-direction advection of a step by the imposed shear: the exact strain increment
    times the mean height above the box centre.

    The trapezoidal quadrature of gdot(t) (y - L/2) would carry an O(dt^3) error in the
    strain, while the Lees-Edwards images sit at the exact gamma(t) L: a sphere crossing a
    sheared face is re-imaged with the exact shift, and forward and backward strokes then
    leave different errors of order dt^3 omega^2 L / 12 (1.4e-4 a_1 at 50 steps per period in
    the authors' phi = 0.40 box)."""
    return dgamma * (0.5 * (y_start + y_end) - half)


@nb.njit(cache=True, inline="always")
def flow_increment(i, dt, dgamma, gdot, gdot_new, pos, vel, pos_stage, vel_stage, y_end, half):
    """(affine, non-affine) flow-direction displacement of sphere i over a trapezoidal step
    from ``pos`` to height ``y_end``: the exact strain increment ``dgamma`` times the mean
    height (:func:`affine_advection`), and the trapezoidal average of the non-affine
    velocities at the start and at the stage point ``pos_stage``."""
    affine = affine_advection(dgamma, pos[i, 1], y_end, half)
    non_affine = (
        0.5
        * dt
        * (
            non_affine_x(vel[i, 0], gdot, pos[i, 1], half)
            + non_affine_x(vel_stage[i, 0], gdot_new, pos_stage[i, 1], half)
        )
    )
    return affine, non_affine


@nb.njit(cache=True)
def recall_guess(times, pos, recall, slot, shear, half, pos_pred, vel_pred):
    """The corrector's start from the same step of the last period: in a near-periodic
    state the trapezoidal end point and velocities repeat to within the period's drift, so
    the iteration starts there, not at Euler's x_n + dt u1 (an O(dt^2) guess), and its
    solves start from near-converged velocities. Writes the guess into ``pos_pred`` and
    ``vel_pred`` and returns True if ``slot`` holds this step (the same dt); else leaves
    them and returns False. ``times`` = (t, t_new, dt); ``half`` = L / 2."""
    t, t_new, dt = times
    stored = recall[R_DT][slot]
    if abs(stored - dt) > RECALL_DT_MATCH * dt:
        return False
    step = recall[R_STEP][slot]
    velocity = recall[R_VELOCITY][slot]
    dgamma = box_strain(t_new, shear) - box_strain(t, shear)
    gdot_new = shear_rate(t_new, shear)
    for i in range(pos.shape[0]):
        y_end = pos[i, 1] + step[i, 1]
        pos_pred[i, 0] = pos[i, 0] + affine_advection(dgamma, pos[i, 1], y_end, half) + step[i, 0]
        pos_pred[i, 1] = y_end
        pos_pred[i, 2] = pos[i, 2] + step[i, 2]
        for c in range(6):
            vel_pred[i, c] = velocity[i, c]
        vel_pred[i, 0] += gdot_new * (y_end - half)
    return True


@nb.njit(cache=True)
def remember_step(times, pos, pos_end, vel_end, recall, slot, shear, half):
    """Store a converged trapezoidal step in ``slot`` of the period recall (the inverse of
    :func:`recall_guess`): its dt, the non-affine increment from ``pos`` to ``pos_end`` and
    the velocities ``vel_end`` less the affine flow at the end point."""
    t, t_new, dt = times
    step = recall[R_STEP][slot]
    velocity = recall[R_VELOCITY][slot]
    dgamma = box_strain(t_new, shear) - box_strain(t, shear)
    gdot_new = shear_rate(t_new, shear)
    for i in range(pos.shape[0]):
        affine = affine_advection(dgamma, pos[i, 1], pos_end[i, 1], half)
        step[i, 0] = pos_end[i, 0] - pos[i, 0] - affine
        step[i, 1] = pos_end[i, 1] - pos[i, 1]
        step[i, 2] = pos_end[i, 2] - pos[i, 2]
        for c in range(6):
            velocity[i, c] = vel_end[i, c]
        velocity[i, 0] -= gdot_new * (pos_end[i, 1] - half)
    recall[R_DT][slot] = dt


@nb.njit(cache=True)
def trapezoidal_map(times, pos, vel, pos_stage, vel_stage, half, shear, out):
    """The trapezoidal update of a step from x_n = ``pos`` with the velocities ``vel`` there
    and ``vel_stage`` at x* = ``pos_stage`` (the advection by the imposed shear exact, as in
    :func:`advance_positions`), into ``out``: the map G(x*) whose fixed point is the
    trapezoidal step. ``times`` = (t, t_new, dt). Returns max |G(x*) - x*| (a_1)."""
    t, t_new, dt = times
    gdot = shear_rate(t, shear)
    gdot_new = shear_rate(t_new, shear)
    dgamma = box_strain(t_new, shear) - box_strain(t, shear)
    change = 0.0
    for i in range(pos.shape[0]):
        for c in range(1, 3):
            out[i, c] = pos[i, c] + 0.5 * dt * (vel[i, c] + vel_stage[i, c])
        affine, non_affine = flow_increment(
            i, dt, dgamma, gdot, gdot_new, pos, vel, pos_stage, vel_stage, out[i, 1], half
        )
        out[i, 0] = pos[i, 0] + (affine + non_affine)
        for c in range(3):
            change = max(change, abs(out[i, c] - pos_stage[i, c]))
    return change


@nb.njit(cache=True)
def anderson_update(history_g, history_f, count, g, f, out):
    """Anderson-accelerated iterate of a fixed-point iteration x = G(x) (Walker & Ni, SIAM J.
    Numer. Anal. 49, 2011): from the newest map value ``g`` = G(x_k), its residual
    ``f`` = g - x_k and ``count`` earlier pairs in the histories (oldest first),
    out = g - dG gamma with gamma the least-squares fit of f by the residual differences dF.
    Pushes (g, f) into the histories (their first axis is the depth). Returns the new count."""
    depth = history_g.shape[0]
    if count == 0:
        out[:] = g
    else:
        size = g.size
        diff_f = np.empty((size, count))
        diff_g = np.empty((size, count))
        for c in range(count):
            newer_f = f if c == count - 1 else history_f[c + 1]
            newer_g = g if c == count - 1 else history_g[c + 1]
            diff_f[:, c] = (newer_f - history_f[c]).ravel()
            diff_g[:, c] = (newer_g - history_g[c]).ravel()
        gamma = np.linalg.lstsq(diff_f, f.ravel())[0]
        out.ravel()[:] = g.ravel() - diff_g @ gamma
    if count == depth:
        for c in range(depth - 1):
            history_g[c] = history_g[c + 1]
            history_f[c] = history_f[c + 1]
        count -= 1
    history_g[count] = g
    history_f[count] = f
    return count + 1


@nb.njit(cache=True)
def trapezoidal_iteration(times, m2, pos, vel, model, shear, control, plist, solver, tally, heun):
    """Iterate the corrector of a Heun step to the fixed point of the trapezoidal rule,
    x_{n+1} = x_n + dt (u(x_n, t_n) + u(x_{n+1}, t_{n+1})) / 2 (:func:`trapezoidal_map`),
    Anderson-accelerated (depth ``C_FP_DEPTH``; 0 = plain iteration), until the end point
    moves by less than ``C_FP_TOL``.

    The converged step is symmetric, Phi(-dt) = Phi(dt)^-1: on the mirror-symmetric step ladder
    of an oscillation the strokes cancel where the dynamics is reversible (no contact, no
    attraction, a continuous lubrication cutoff), instead of leaving Heun's O(dt^2) creep per
    period. On entry ``vel`` holds the first stage's velocities and the Heun workspace
    ``heun`` the first corrector's (``vel_pred``) at the predictor ``pos_pred`` (``m2`` its
    active pairs); on exit ``pos_pred`` is the converged end point and ``vel_pred`` the
    velocities there (to within the tolerance). Contacts keep Heun's treatment of their
    springs and stretches. With frictional contacts the map need not contract (measured:
    position changes that stagnate at 1e-4 a_1 over 30 iterations), so the iteration also
    stops after ``C_FP_STALL`` solves that did not halve the smallest change so far; such a
    step, like one that reaches ``C_FP_MAXITER``, is an unconverged one (I_FP_LEFT).
    Returns (status, active pairs of the last corrector solve)."""
    _, t_new, dt = times
    pos_pred = heun[H_POS_PRED]
    vel_pred = heun[H_VEL_PRED]
    half = 0.5 * model[kl.M_PARAMS][kf.P_BOX]
    stats = tally[kl.T_STATS]
    n = pos.shape[0]
    depth = int(control[C_FP_DEPTH])
    g = heun[H_FP_G]
    f = heun[H_FP_F]
    history_g = heun[H_FP_HISTORY_G][:depth]
    history_f = heun[H_FP_HISTORY_F][:depth]
    count = 0
    stall_limit = int(control[C_FP_STALL])
    reference = np.inf
    stalled = 0
    for _iteration in range(int(control[C_FP_MAXITER])):
        change = trapezoidal_map(times, pos, vel, pos_pred, vel_pred, half, shear, g)
        if change <= control[C_FP_TOL]:
            pos_pred[:] = g
            return kf.STATUS_OK, m2
        # progress = halving the smallest change so far; a contraction of the
        # trapezoidal map gains far more per iteration (Anderson: ~10x)
        if change < 0.5 * reference:
            reference = change
            stalled = 0
        else:
            stalled += 1
            if stall_limit > 0 and stalled >= stall_limit:
                break
        if depth > 0:
            for i in range(n):
                for c in range(3):
                    f[i, c] = g[i, c] - pos_pred[i, c]
            count = anderson_update(history_g, history_f, count, g, f, pos_pred)
        else:
            pos_pred[:] = g
        stats[I_FP_ITERS] += 1
        status, m2 = solve_stage(
            pos_pred, vel_pred, t_new, dt, model, shear, control, plist, solver, tally,
            heun[H_NO_OVERRIDE], False,
        )  # fmt: skip
        if status != kf.STATUS_OK:
            return status, m2
    change = trapezoidal_map(times, pos, vel, pos_pred, vel_pred, half, shear, g)
    pos_pred[:] = g
    stats[I_FP_LEFT] = max(stats[I_FP_LEFT], change)
    return kf.STATUS_OK, m2
