"""The active set of the implicit scheme: the table of close pairs and their contact states.

:func:`collect_pairs` writes one row per pair within reach (gap < h_outer, plus half the
lubrication taper when there is one): its geometry, lubrication
scalars and explicit forces (columns ``A_*``). The implicit spring terms of a step are then set
(:func:`set_spring_terms`), and after each solve :func:`contact_check` opens contacts that
would be gone by the end of the step and lets sticking contacts that exceed the Coulomb limit
slide. A contact's state is the ``A_KT_DT`` column: k_t dt > 0 while it sticks, 0 when it has
no tangential spring, and the markers :data:`CONTACT_SLIDING` / :data:`CONTACT_OPENED`.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from sheared.kernels import forces as kf
from sheared.kernels import layout as kl
from sheared.kernels import pair_laws as law
from sheared.kernels.lees_edwards import listed_pair
from sheared.kernels.neighbours import pair_history

# Columns of the active-pair float table.
A_NX = 0
A_NY = 1
A_NZ = 2
A_GAP = 3
A_OFF = 4  # Lees-Edwards x-velocity offset of j's image
A_KN_DT = 5  # implicit normal stiffness times dt (0 if not touching)
A_KT_DT = 6  # implicit tangential stiffness times dt, or a contact-state marker (below)
A_RES = 7  # 7 lubrication scalars (X_A ... Y_C_jj), zero when lubrication is off
A_FN = 14  # explicit normal spring + van der Waals force on i (3)
A_FT = 17  # explicit tangential force on i (3): -k_t xi (stick) or the sliding force
A_KN = 20  # k_n when touching (for the sliding test)
N_ACOL = 21

#: A_KT_DT marker: the contact slides, its tangential force is the Coulomb force in A_FT.
CONTACT_SLIDING = -1.0
#: A_KT_DT marker: the contact opens within the step; no spring, no friction this step.
CONTACT_OPENED = -2.0


@nb.njit(cache=True)
def collect_pairs(pos, model, plist, shift, u_shift, solver, gap_override, tally):
    """Geometry, resistances and explicit forces of every pair with gap < h_outer.

    ``gap_override[k]``, where finite, replaces the geometric gap of pair k (the corrector
    stage passes first-order predicted gaps, see :func:`sheared.kernels.implicit.heun_step`);
    such a gap drives the pair's row but does not enter the smallest-gap diagnostic or the
    closest-gap tally, which record gaps of actual positions.
    Tangential stretches are projected onto the current tangent plane (and reset for new
    contacts). The stretch of a contact found open is cleared, its energy added to
    ``energy[E_FRICTION]``. For the energy balance (:func:`sheared.kernels.stage.stage_power`)
    the solver's ``attraction`` (N, 3) receives the net van der Waals force on each sphere and
    ``special`` the active rows that are contacts or cross the sheared faces (``special[0]`` =
    their number, the rows in ``special[1:]``).
    Returns the number of active pairs written to the solver's ``act_k`` / ``act``.
    """
    radius, species, lub_table, params, flags = model  # layout.MODEL_FIELDS
    pairs, n_pairs, stretch, touching = pair_history(plist)
    act_k, act, _, _, _, attraction, special, _, _, _ = solver  # layout.SOLVER_FIELDS
    diag, closest, _, _ = tally  # layout.TALLY_FIELDS
    h_inner = params[kf.P_H_INNER]
    use_lub = (flags & kf.USE_LUBRICATION) != 0
    box = params[kf.P_BOX]
    h_outer = params[kf.P_H_OUTER]
    taper = params[kf.P_LUB_TAPER]
    reach = kf.interaction_range(params)
    k_t = params[kf.P_KT]
    use_friction = (flags & kf.USE_FRICTION) != 0
    use_vdw = (flags & kf.USE_ATTRACTION) != 0
    res = np.zeros(law.N_LUB)
    released = 0.0
    attraction[:] = 0.0
    n_special = 0
    m = 0
    n_contacts = 0
    for k in range(n_pairs):
        i, j, dx, dy, dz, image, dist = listed_pair(pos, pairs, k, box, shift)
        predicted = math.isfinite(gap_override[k])
        gap = gap_override[k] if predicted else dist - radius[i] - radius[j]
        if gap >= reach:
            if use_friction and touching[k] != 0:
                released += clear_stretch(stretch, k, k_t)
            touching[k] = 0
            continue
        nx = dx / dist
        ny = dy / dist
        nz = dz / dist
        row = act[m]
        _reset_row(row, nx, ny, nz, gap, image * u_shift)
        if use_lub:
            law.cutoff_lubrication_scalars(
                lub_table[species[i], species[j]], gap, h_inner, h_outer, taper, res
            )
            for c in range(law.N_LUB):
                row[A_RES + c] = res[c]
        fnx = 0.0
        fny = 0.0
        fnz = 0.0
        # the record holds gaps of positions, not a corrector's first-order estimate of the
        # end-of-step gap: that can dip below zero where the step's end stays open
        if not predicted:
            if gap < diag[kf.D_MIN_GAP]:
                diag[kf.D_MIN_GAP] = gap
            kf.note_closest(closest, i, j, gap)
        if gap < 0.0:
            n_contacts += 1
            fnx, fny, fnz = _contact_row(
                row, k, i, j, -gap, params, flags, stretch, touching, diag, not predicted
            )
            touching[k] = 1
        else:
            if use_friction and touching[k] != 0:
                # A contact that opened without the active set noticing (the end-of-step gap
                # differs from its first-order estimate): clear its stretch, or a later contact
                # of the pair first seen in a corrector stage would start from it.
                released += clear_stretch(stretch, k, k_t)
            touching[k] = 0
        if use_vdw and gap < h_outer:
            fa = law.vdw_force(params[kf.P_HAMAKER], radius[i], radius[j], gap, params[kf.P_EPS2])
            fnx += fa * nx
            fny += fa * ny
            fnz += fa * nz
            law.add_pair_force(attraction, i, j, fa * nx, fa * ny, fa * nz)
        if image != 0 or row[A_KN] != 0.0:
            n_special += 1
            special[n_special] = m
        row[A_FN] = fnx
        row[A_FN + 1] = fny
        row[A_FN + 2] = fnz
        act_k[m] = k
        m += 1
    diag[kf.D_N_CONTACTS] = n_contacts
    tally[kl.T_ENERGY][kf.E_FRICTION] += released
    special[0] = n_special
    return m


@nb.njit(cache=True, inline="always")
def _reset_row(row, nx, ny, nz, gap, offset):
    """Geometry of a fresh active row; lubrication scalars, forces and springs zeroed."""
    row[A_NX] = nx
    row[A_NY] = ny
    row[A_NZ] = nz
    row[A_GAP] = gap
    row[A_OFF] = offset
    for c in range(law.N_LUB):
        row[A_RES + c] = 0.0
    row[A_FT] = 0.0
    row[A_FT + 1] = 0.0
    row[A_FT + 2] = 0.0
    row[A_KN_DT] = 0.0
    row[A_KT_DT] = 0.0
    row[A_KN] = 0.0


@nb.njit(cache=True, inline="always")
def _contact_row(row, k, i, j, overlap, params, flags, stretch, touching, diag, of_positions):
    """Diagnostics and explicit spring forces of a touching pair's row; returns the normal
    spring force on i (the tangential one goes to A_FT). New contacts start unstretched; the
    stretch of an old one is projected onto the current tangent plane. (Arrays, not the state
    tuples, per pair: taking an array out of a tuple costs a reference count.)
    ``of_positions``: the overlap is of positions, not a corrector's estimate
    (:func:`sheared.kernels.forces.record_overlap`)."""
    kf.record_overlap(diag, i, j, overlap, params, of_positions)
    fnx = 0.0
    fny = 0.0
    fnz = 0.0
    if (flags & kf.USE_CONTACT) == 0:
        return fnx, fny, fnz
    k_n = params[kf.P_KN]
    k_t = params[kf.P_KT]
    nx = row[A_NX]
    ny = row[A_NY]
    nz = row[A_NZ]
    row[A_KN] = k_n
    fnx -= law.normal_spring(k_n, overlap) * nx
    fny -= law.normal_spring(k_n, overlap) * ny
    fnz -= law.normal_spring(k_n, overlap) * nz
    if (flags & kf.USE_FRICTION) != 0:
        if touching[k] == 0:
            stretch[k, 0] = 0.0
            stretch[k, 1] = 0.0
            stretch[k, 2] = 0.0
        stretch[k, 0], stretch[k, 1], stretch[k, 2] = law.tangential_part(
            stretch[k, 0], stretch[k, 1], stretch[k, 2], nx, ny, nz
        )
        row[A_FT] = -k_t * stretch[k, 0]
        row[A_FT + 1] = -k_t * stretch[k, 1]
        row[A_FT + 2] = -k_t * stretch[k, 2]
    return fnx, fny, fnz


@nb.njit(cache=True, inline="always")
def clear_stretch(stretch, k, k_t):
    """Zero the stretch of pair k; returns the spring energy k_t |xi|^2 / 2 it held."""
    e = law.stretch_energy(k_t, stretch[k, 0], stretch[k, 1], stretch[k, 2])
    stretch[k, 0] = 0.0
    stretch[k, 1] = 0.0
    stretch[k, 2] = 0.0
    return e


@nb.njit(cache=True, inline="always")
def is_contact(row):
    """Whether an active row carries contact springs in this step (touching, not opened)."""
    return row[A_KN] != 0.0 and row[A_KT_DT] != CONTACT_OPENED


@nb.njit(cache=True, inline="always")
def closing_speed(row, vel, i, j):
    """Relative normal velocity du . n of a row's pair (true image velocity of j)."""
    return (
        (vel[i, 0] - vel[j, 0] - row[A_OFF]) * row[A_NX]
        + (vel[i, 1] - vel[j, 1]) * row[A_NY]
        + (vel[i, 2] - vel[j, 2]) * row[A_NZ]
    )


@nb.njit(cache=True, inline="always")
def _stick(row, k, k_t, dt, stretch):
    """A sticking contact's friction terms: the implicit spring k_t dt on the slip of the
    step and the explicit force -k_t xi of its stretch."""
    row[A_KT_DT] = k_t * dt
    row[A_FT] = -k_t * stretch[k, 0]
    row[A_FT + 1] = -k_t * stretch[k, 1]
    row[A_FT + 2] = -k_t * stretch[k, 2]


@nb.njit(cache=True)
def set_spring_terms(act, act_k, m, dt, k_t, use_friction, stretch):
    """Implicit spring stiffnesses for step dt: every contact closed, every one sticking."""
    for p in range(m):
        row = act[p]
        if row[A_KT_DT] == CONTACT_OPENED:
            # re-close a contact opened by a previous attempt with another dt
            overlap = -row[A_GAP]
            row[A_FN] -= law.normal_spring(row[A_KN], overlap) * row[A_NX]
            row[A_FN + 1] -= law.normal_spring(row[A_KN], overlap) * row[A_NY]
            row[A_FN + 2] -= law.normal_spring(row[A_KN], overlap) * row[A_NZ]
        row[A_KN_DT] = row[A_KN] * dt
        if use_friction and row[A_KN] != 0.0:
            k = act_k[p]
            _stick(row, k, k_t, dt, stretch)
        else:
            row[A_KT_DT] = 0.0


@nb.njit(cache=True)
def row_slip(row, a_i, a_j, vel, i, j):
    """Relative normal velocity du.n and tangential contact slip of a row's pair (true image
    velocities), from the (N, 6) velocities ``vel``."""
    nx = row[A_NX]
    ny = row[A_NY]
    nz = row[A_NZ]
    dux = vel[i, 0] - vel[j, 0] - row[A_OFF]
    duy = vel[i, 1] - vel[j, 1]
    duz = vel[i, 2] - vel[j, 2]
    un = dux * nx + duy * ny + duz * nz
    wx, wy, wz = law.contact_spin(
        a_i, vel[i, 3], vel[i, 4], vel[i, 5], a_j, vel[j, 3], vel[j, 4], vel[j, 5]
    )
    sx, sy, sz = law.tangential_slip(dux, duy, duz, wx, wy, wz, nx, ny, nz)
    return un, sx, sy, sz


@nb.njit(cache=True, inline="always")
def _trial_friction(row, k, i, j, radius, vel, stretch, dt, k_t, mu_c):
    """The end-of-step overlap and the trial (sticking) tangential force of a contact row at
    velocities ``vel``, with its Coulomb limit mu_c F_n.
    Returns (overlap_end, ftx, fty, ftz, |F_t|, limit)."""
    un, sx, sy, sz = row_slip(row, radius[i], radius[j], vel, i, j)
    overlap_end = -row[A_GAP] + dt * un
    fn = law.normal_spring(row[A_KN], overlap_end)
    ftx = -k_t * (stretch[k, 0] + dt * sx)
    fty = -k_t * (stretch[k, 1] + dt * sy)
    ftz = -k_t * (stretch[k, 2] + dt * sz)
    ft = math.sqrt(ftx * ftx + fty * fty + ftz * ftz)
    return overlap_end, ftx, fty, ftz, ft, mu_c * fn


@nb.njit(cache=True, inline="always")
def _start_sliding(row, ftx, fty, ftz, ft, limit):
    row[A_FT], row[A_FT + 1], row[A_FT + 2] = law.coulomb_cap(ftx, fty, ftz, ft, limit)
    row[A_KT_DT] = CONTACT_SLIDING


@nb.njit(cache=True)
def predict_slides(act, act_k, m, pairs, radius, vel, stretch, dt, params):
    """Start as sliding every sticking contact whose trial force at the warm-start velocities
    ``vel`` (the last solution) exceeds its Coulomb limit, with the Coulomb force along that
    trial. A contact that slides goes on sliding from one stage to the next, so this saves
    the solve that would otherwise find it sliding again (20 of 24 contacts in every stage of
    a pre-sheared N = 500 state at Sr = 10). :func:`contact_check` with ``may_stick`` then
    returns a predicted slide to sticking where the solved velocities do not bear it out.
    Returns the number of contacts started sliding."""
    k_t = params[kf.P_KT]
    mu_c = params[kf.P_MU_C]
    started = 0
    for p in range(m):
        row = act[p]
        if not is_contact(row) or row[A_KT_DT] <= 0.0:
            continue
        k = act_k[p]
        overlap_end, ftx, fty, ftz, ft, limit = _trial_friction(
            row, k, pairs[0, k], pairs[1, k], radius, vel, stretch, dt, k_t, mu_c
        )
        if overlap_end >= 0.0 and ft > limit * (1.0 + 1e-12):
            _start_sliding(row, ftx, fty, ftz, ft, limit)
            started += 1
    return started


@nb.njit(cache=True)
def contact_check(act, act_k, m, pairs, radius, vel, stretch, dt, params, use_friction, may_stick):
    """Active-set update of the contacts after a solve. Returns the number of changes.

    * A contact whose overlap would be gone by the end of the step (overlap + dt du.n < 0) is
      opened: a linearised spring would otherwise pull the spheres together, but a contact
      spring cannot carry tension. Its spring and friction are removed for this step
      (A_KN_DT = 0, no explicit normal spring, state CONTACT_OPENED).
    * A sticking contact whose trial tangential force exceeds mu_c |F_n| slides: its
      tangential spring is replaced by the Coulomb force along the trial direction
      (state CONTACT_SLIDING).
    * With ``may_stick`` (the first check after :func:`predict_slides`), a sliding contact
      whose trial force at the solved velocities is within its limit sticks again. Only the
      first check may do so: from then on the changes only open or slide contacts, so the
      iteration ends.
    """
    k_t = params[kf.P_KT]
    mu_c = params[kf.P_MU_C]
    changes = 0
    for p in range(m):
        row = act[p]
        if not is_contact(row):
            continue
        k = act_k[p]
        i = pairs[0, k]
        j = pairs[1, k]
        overlap_end, ftx, fty, ftz, ft, limit = _trial_friction(
            row, k, i, j, radius, vel, stretch, dt, k_t, mu_c
        )
        if overlap_end < 0.0:
            overlap = -row[A_GAP]
            kn = row[A_KN]
            row[A_FN] += law.normal_spring(kn, overlap) * row[A_NX]
            row[A_FN + 1] += law.normal_spring(kn, overlap) * row[A_NY]
            row[A_FN + 2] += law.normal_spring(kn, overlap) * row[A_NZ]
            row[A_KN_DT] = 0.0
            row[A_KT_DT] = CONTACT_OPENED
            row[A_FT] = 0.0
            row[A_FT + 1] = 0.0
            row[A_FT + 2] = 0.0
            changes += 1
            continue
        if not use_friction or mu_c <= 0.0:
            continue
        if row[A_KT_DT] == CONTACT_SLIDING:
            if may_stick and ft <= limit:
                _stick(row, k, k_t, dt, stretch)
                changes += 1
            continue
        if row[A_KT_DT] <= 0.0:
            continue
        if ft > limit * (1.0 + 1e-12):
            _start_sliding(row, ftx, fty, ftz, ft, limit)
            changes += 1
    return changes


@nb.njit(cache=True)
def update_stretch(act, act_k, m, pairs, radius, vel, stretch, dt, k_t, tally):
    """xi <- xi + dt v_t for sticking contacts, or the Coulomb-limited value for sliding ones.

    A contact opened by the active set loses its stretch; the energy it held goes to
    ``energy[E_FRICTION]``. Call only with friction on."""
    diag, _, energy, _ = tally  # layout.TALLY_FIELDS
    for p in range(m):
        row = act[p]
        if row[A_KN] == 0.0:
            continue
        k = act_k[p]
        if row[A_KT_DT] == CONTACT_OPENED:
            energy[kf.E_FRICTION] += clear_stretch(stretch, k, k_t)
        elif row[A_KT_DT] == CONTACT_SLIDING:
            stretch[k, 0] = -row[A_FT] / k_t
            stretch[k, 1] = -row[A_FT + 1] / k_t
            stretch[k, 2] = -row[A_FT + 2] / k_t
        else:
            i = pairs[0, k]
            j = pairs[1, k]
            _, sx, sy, sz = row_slip(row, radius[i], radius[j], vel, i, j)
            stretch[k, 0] += dt * sx
            stretch[k, 1] += dt * sy
            stretch[k, 2] += dt * sz
        xi = math.sqrt(stretch[k, 0] ** 2 + stretch[k, 1] ** 2 + stretch[k, 2] ** 2)
        if xi > diag[kf.D_MAX_STRETCH]:
            diag[kf.D_MAX_STRETCH] = xi


@nb.njit(cache=True)
def store_slip(act, act_k, m, pairs, radius, vel, slip, phase):
    """slip[k] (phase 0: overwrite, 1: add) of every touching pair; untouched pairs get 0."""
    for p in range(m):
        row = act[p]
        k = act_k[p]
        if phase == 0:
            slip[k, 0] = 0.0
            slip[k, 1] = 0.0
            slip[k, 2] = 0.0
        if not is_contact(row):
            continue
        i = pairs[0, k]
        j = pairs[1, k]
        _, sx, sy, sz = row_slip(row, radius[i], radius[j], vel, i, j)
        slip[k, 0] += sx
        slip[k, 1] += sy
        slip[k, 2] += sz
