"""Stress sampling of the implicit scheme: the pair stresslets at a sampling instant.

(With inertia, :func:`sample_inertial_state`: the stresslets at the state's velocities.)

At a sampling instant the instantaneous force balance is solved with explicit springs
(:func:`sheared.kernels.stage.solve_stage` with dt = 0, the same collect-and-solve sequence as
every step's stage), and each active pair's lubrication, contact and van der Waals stresslets
are summed (sign and component conventions: forces.py).
"""

from __future__ import annotations

import numba as nb
import numpy as np

from sheared.kernels import active_set as ka
from sheared.kernels import forces as kf
from sheared.kernels import layout as kl
from sheared.kernels import pair_laws as law
from sheared.kernels.protocol import lees_edwards_shift
from sheared.kernels.stage import solve_stage


@nb.njit(cache=True)
def sample_state(t, pos, vel, model, shear, control, plist, solver, tally, stress, no_override):
    """Solve the instantaneous force balance at time ``t`` (springs explicit, dt = 0) and add
    the pair stresslets (not divided by the volume) to ``stress``. Returns a status
    (forces.STATUS_* or stage.STATUS_CG_FAILED); the CG iterations go to the tally's stats.
    ``energy`` receives the stretch energy of contacts found open. ``no_override``: inf per
    pair of the list's capacity (the geometric gaps; the run's Heun workspace holds one)."""
    status, m = solve_stage(
        pos, vel, t, 0.0, model, shear, control, plist, solver, tally, no_override, True
    )
    if status == kf.STATUS_OK:
        add_pair_stresslets(vel, model, plist[kl.PL_PAIRS], solver, m, stress)
    return status


@nb.njit(cache=True)
def sample_inertial_state(t, pos, vel, model, shear, plist, solver, tally, stress, no_override):
    """The implicit-inertia scheme's sample: its velocities ``vel`` (N, 6) are part of the state,
    not the solution of a force balance, so the pairs at time ``t`` are collected (springs
    explicit) and their stresslets at those velocities added to ``stress``, with no solve.
    Returns a status (forces.STATUS_*). ``no_override`` as in :func:`sample_state`."""
    params = model[kl.M_PARAMS]
    shift, u_shift = lees_edwards_shift(t, params[kf.P_BOX], shear)
    m = ka.collect_pairs(pos, model, plist, shift, u_shift, solver, no_override, tally)
    if tally[kl.T_DIAG][kf.D_BAD_I] >= 0:
        return kf.STATUS_OVERLAP
    ka.set_spring_terms(
        solver[kl.SV_ACT], solver[kl.SV_ACT_K], m, 0.0, params[kf.P_KT],
        (model[kl.M_FLAGS] & kf.USE_FRICTION) != 0, plist[kl.PL_STRETCH],
    )  # fmt: skip
    add_pair_stresslets(vel, model, plist[kl.PL_PAIRS], solver, m, stress)
    return kf.STATUS_OK


@nb.njit(cache=True)
def add_pair_stresslets(vel, model, pairs, solver, m, stress):
    """Add the stresslets of the ``m`` active rows at velocities ``vel`` (N, 6) to ``stress``:
    lubrication (symmetrised), contact springs (explicit, with the row's tangential force)
    and van der Waals."""
    radius = model[kl.M_RADIUS]
    params = model[kl.M_PARAMS]
    act_k = solver[kl.SV_ACT_K]
    act = solver[kl.SV_ACT]
    k_n = params[kf.P_KN]
    use_vdw = (model[kl.M_FLAGS] & kf.USE_ATTRACTION) != 0
    du = np.empty(3)
    lub = np.empty(9)
    for p in range(m):
        row = act[p]
        k = act_k[p]
        i = pairs[0, k]
        j = pairs[1, k]
        nx = row[ka.A_NX]
        ny = row[ka.A_NY]
        nz = row[ka.A_NZ]
        gap = row[ka.A_GAP]
        dist = gap + radius[i] + radius[j]
        rx = dist * nx
        ry = dist * ny
        rz = dist * nz
        du[0] = vel[i, 0] - vel[j, 0] - row[ka.A_OFF]
        du[1] = vel[i, 1] - vel[j, 1]
        du[2] = vel[i, 2] - vel[j, 2]
        law.lubrication_action(
            row[ka.A_RES : ka.A_RES + law.N_LUB], nx, ny, nz, du, vel[i, 3:6], vel[j, 3:6], lub
        )
        kf.add_stress(stress, kf.C_LUB, lub[0], lub[1], lub[2], rx, ry, rz, True)
        if row[ka.A_KN] != 0.0:
            fn = -law.normal_spring(k_n, -gap)
            kf.add_stress(
                stress, kf.C_CTT,
                fn * nx + row[ka.A_FT], fn * ny + row[ka.A_FT + 1], fn * nz + row[ka.A_FT + 2],
                rx, ry, rz, False,
            )  # fmt: skip
        if use_vdw and gap < params[kf.P_H_OUTER]:
            fa = law.vdw_force(params[kf.P_HAMAKER], radius[i], radius[j], gap, params[kf.P_EPS2])
            kf.add_stress(stress, kf.C_VDW, fa * nx, fa * ny, fa * nz, rx, ry, rz, False)
