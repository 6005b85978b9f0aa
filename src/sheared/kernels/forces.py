"""Forces, torques and the stresslet sums of the HLGD model (model.md §2-§6).

Sign conventions: ``force[i]`` is the total force on sphere i; a pair force ``F`` is the force on
i by j, and the pair stresslet is ``F r`` with ``r = x_j - x_i`` (compressive, i.e. negative,
for a repulsive pair). Lubrication stresslets are symmetrised, ``(F r + r F) / 2``; contact and
van der Waals ones are ``S_mn = F_m r_n`` as in the model, stored as the six components
xx, yy, zz, xy, xz, yz (``xy = F_x r_y``: flow component of the force times gradient component
of the separation).

Every switched-off interaction (flag bit clear) is skipped: its function is never called. The
force laws themselves are those of pair_laws.py, shared with the implicit scheme.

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

from sheared.kernels import layout as kl
from sheared.kernels import pair_laws as law
from sheared.kernels.layout import COMPONENTS, CONTRIBUTIONS, STORES
from sheared.kernels.lees_edwards import listed_pair
from sheared.kernels.neighbours import pair_history

__all__ = ["COMPONENTS", "CONTRIBUTIONS", "STORES"]

# Indices of the float parameter vector.
(
    P_BOX,
    P_KN,
    P_KT,
    P_MU_C,
    P_H_INNER,
    P_H_OUTER,
    P_HAMAKER,
    P_EPS2,
    P_LARGE_OVERLAP,
    P_OVERLAP_LIMIT,
    P_LUB_TAPER,  # width (a_1), centred on h_outer, of the lubrication taper (0: a jump)
    # Verlet: the gap below which its dt is unstable for a closing pair (-inf: none; see
    # dimensionless.verlet_unstable_gap)
    P_UNSTABLE_GAP,
) = range(12)
N_PARAMS = 12

# Interaction flag bits.
USE_LUBRICATION = 1
USE_CONTACT = 2
USE_FRICTION = 4
USE_ATTRACTION = 8

# Stress contributions (first axis of the stress accumulator, named in layout.CONTRIBUTIONS).
C_STK, C_LUB, C_CTT, C_VDW = range(len(CONTRIBUTIONS))

# Diagnostics vector.
(
    D_MAX_OVERLAP,
    D_MIN_GAP,
    D_MAX_STRETCH,
    D_N_LARGE_OVERLAP,
    D_N_CONTACTS,
    D_BAD_I,
    D_BAD_J,
    D_BAD_VALUE,
) = range(8)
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

# Stored energies (:func:`stored_energy`, plus the kinetic energy filled in by the driver),
# named in layout.STORES.
S_SPRING_N, S_SPRING_T, S_VDW, S_KINETIC = range(len(STORES))
N_STORES = len(STORES)

STATUS_OK = 0
STATUS_OVERLAP = 1
STATUS_NONFINITE = 2
STATUS_NEIGHBOUR_OVERFLOW = 3
STATUS_UNSTABLE_STEP = 6  # (4 and 5: stage.py)


def new_diagnostics() -> np.ndarray:
    """A fresh diagnostics vector (extrema start at their neutral values)."""
    diag = np.zeros(N_DIAG)
    diag[D_MIN_GAP] = np.inf
    diag[D_BAD_I] = -1
    diag[D_BAD_J] = -1
    return diag


@nb.njit(cache=True, inline="always")
def add_stress(stress, c, fx, fy, fz, rx, ry, rz, symmetric):
    """Add the stresslet F r of contribution ``c`` (symmetrised: (F r + r F) / 2)."""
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
def record_overlap(diag, i, j, overlap, params, of_positions=True):
    """Overlap diagnostics of a touching pair (i, j); the first pair beyond the limit
    ``P_OVERLAP_LIMIT`` of a sample is recorded. Returns True if this one is beyond it.

    ``of_positions`` False: the overlap is a corrector's first-order estimate of the
    end-of-step overlap. It is checked against the limit but does not enter the recorded
    largest overlap or the count of large ones, which describe positions."""
    if of_positions:
        if overlap > diag[D_MAX_OVERLAP]:
            diag[D_MAX_OVERLAP] = overlap
        if overlap > params[P_LARGE_OVERLAP]:
            diag[D_N_LARGE_OVERLAP] += 1
    if overlap > params[P_OVERLAP_LIMIT]:
        if diag[D_BAD_I] < 0:
            diag[D_BAD_I] = i
            diag[D_BAD_J] = j
            diag[D_BAD_VALUE] = overlap
        return True
    return False


@nb.njit(cache=True, inline="always")
def note_closest(closest, i, j, gap):
    """Lower the smallest gap seen by spheres i and j (``closest``, per sphere, a_1) to
    ``gap``: the per-period record that any contact threshold (h < 0, h_inner, eps) is read
    from afterwards."""
    if gap < closest[i]:
        closest[i] = gap
    if gap < closest[j]:
        closest[j] = gap


@nb.njit(cache=True, inline="always")
def _contact(
    pair, overlap, geom, du, spin, radius, params, use_friction, stretch, touched, dt, ctt
):
    """Normal spring plus Coulomb stick/slide tangential spring of touching pair ``pair`` =
    (k, i, j), ``geom`` = (nx, ny, nz, rx, ry, rz), ``touched``: whether it touched at the last
    evaluation. ``ctt``: [0:3] the force on i, [3:6] the tangential force, [6] the power it
    absorbs (-F_t . v_t), [7] the Coulomb dissipation of this step of length ``dt``
    (nonzero only when the contact slides: the tangential work minus the change of the
    stretch energy, which is never negative) and [8] the power the normal spring absorbs
    (-F_n . du = k_n overlap (du . n)). Updates the stretch of pair k in place; returns
    |xi| after the update. (Arrays, not the state tuples, are passed per pair: taking an
    array out of a tuple costs a reference count in the innermost loop.)
    """
    nx, ny, nz, _, _, _ = geom
    fn = law.normal_spring(params[P_KN], overlap)
    ctt[8] = fn * (du[0] * nx + du[1] * ny + du[2] * nz)
    ctt[0] = -fn * nx
    ctt[1] = -fn * ny
    ctt[2] = -fn * nz
    for c in range(3, 8):
        ctt[c] = 0.0
    if not use_friction:
        return 0.0
    k = pair[0]
    if not touched:
        # A new contact starts unstretched.
        stretch[k, 0] = 0.0
        stretch[k, 1] = 0.0
        stretch[k, 2] = 0.0
        return 0.0
    return _tangential_spring(pair, fn, nx, ny, nz, du, spin, radius, params, stretch, dt, ctt)


@nb.njit(cache=True, inline="always")
def _tangential_spring(pair, fn, nx, ny, nz, du, spin, radius, params, stretch, dt, ctt):
    """The tangential spring of :func:`_contact` (friction on, an old contact)."""
    k, i, j = pair
    wx, wy, wz = law.contact_spin(
        radius[i], spin[i, 0], spin[i, 1], spin[i, 2], radius[j], spin[j, 0], spin[j, 1], spin[j, 2]
    )
    vx, vy, vz = law.contact_slip(du[0], du[1], du[2], wx, wy, wz, nx, ny, nz)
    ox = stretch[k, 0]
    oy = stretch[k, 1]
    oz = stretch[k, 2]
    # Projecting onto the current tangent plane keeps the spring frame-invariant as n rotates.
    xx, xy, xz = law.tangential_part(ox + vx * dt, oy + vy * dt, oz + vz * dt, nx, ny, nz)
    k_t = params[P_KT]
    ftx = -k_t * xx
    fty = -k_t * xy
    ftz = -k_t * xz
    ft = math.sqrt(ftx * ftx + fty * fty + ftz * ftz)
    limit = params[P_MU_C] * fn
    slides = ft > limit
    if slides:
        ftx, fty, ftz = law.coulomb_cap(ftx, fty, ftz, ft, limit)
        xx = -ftx / k_t
        xy = -fty / k_t
        xz = -ftz / k_t
    power = -(ftx * vx + fty * vy + ftz * vz)
    ctt[6] = power
    if slides:
        ctt[7] = power * dt - 0.5 * k_t * (
            xx * xx + xy * xy + xz * xz - (ox * ox + oy * oy + oz * oz)
        )
    stretch[k, 0] = xx
    stretch[k, 1] = xy
    stretch[k, 2] = xz
    ctt[0] += ftx
    ctt[1] += fty
    ctt[2] += ftz
    ctt[3] = ftx
    ctt[4] = fty
    ctt[5] = ftz
    return math.sqrt(xx * xx + xy * xy + xz * xz)


@nb.njit(cache=True, inline="always")
def _contact_torques(i, j, geom, radius, torque, ctt):
    """The torques n x F_t of a contact's tangential force ctt[3:6], a_i on i and a_j on j."""
    tx, ty, tz = law.cross(geom[0], geom[1], geom[2], ctt[3], ctt[4], ctt[5])
    torque[i, 0] += radius[i] * tx
    torque[i, 1] += radius[i] * ty
    torque[i, 2] += radius[i] * tz
    torque[j, 0] += radius[j] * tx
    torque[j, 1] += radius[j] * ty
    torque[j, 2] += radius[j] * tz


@nb.njit(cache=True, inline="always")
def interaction_range(params):
    """Largest gap (a_1) at which a pair interacts: h_outer plus half the lubrication taper
    (van der Waals attraction stays truncated at h_outer)."""
    return params[P_H_OUTER] + 0.5 * params[P_LUB_TAPER]


@nb.njit(cache=True, inline="always")
def _lubrication(i, j, gap, geom, du, spin, coef, params, torque, res, lub):
    """Lubrication of pair (i, j) with resistance-table row ``coef``: torques added to
    ``torque``; the force on i is left in lub[0:3]."""
    law.cutoff_lubrication_scalars(
        coef, gap, params[P_H_INNER], params[P_H_OUTER], params[P_LUB_TAPER], res
    )
    law.lubrication_action(res, geom[0], geom[1], geom[2], du, spin[i], spin[j], lub)
    torque[i, 0] += lub[3]
    torque[i, 1] += lub[4]
    torque[i, 2] += lub[5]
    torque[j, 0] += lub[6]
    torque[j, 1] += lub[7]
    torque[j, 2] += lub[8]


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
def stokes_drag(pos, vel, spin, radius, gdot, box, force, torque):
    """Set ``force``/``torque`` to the one-body Stokes drag against U_inf = (gdot (y - L/2),
    0, 0) and Omega_inf = (0, 0, -gdot/2); returns its dissipation."""
    half = 0.5 * box
    d_drag = 0.0
    for i in range(pos.shape[0]):
        drag = law.translational_drag(radius[i])
        ux = vel[i, 0] - gdot * (pos[i, 1] - half)
        force[i, 0] = -drag * ux
        force[i, 1] = -drag * vel[i, 1]
        force[i, 2] = -drag * vel[i, 2]
        rot = law.rotational_drag(radius[i])
        wz = spin[i, 2] + 0.5 * gdot
        torque[i, 0] = -rot * spin[i, 0]
        torque[i, 1] = -rot * spin[i, 1]
        torque[i, 2] = -rot * wz
        d_drag += drag * (ux * ux + vel[i, 1] * vel[i, 1] + vel[i, 2] * vel[i, 2]) + rot * (
            spin[i, 0] * spin[i, 0] + spin[i, 1] * spin[i, 1] + wz * wz
        )
    return d_drag


@nb.njit(cache=True)
def compute_forces(pos, vel, spin, model, plist, flow, dt, want_stress, out, tally, complete):
    """Total force and torque on every sphere at velocities ``vel`` and spins ``spin``.

    ``flow`` = (Lees-Edwards shift, its image velocity, gdot). ``model``, ``plist`` (only its
    first four fields are read), ``out`` = (force, torque, stress) and ``tally`` are the
    tuples of kernels/layout.py. Includes the one-body Stokes drag (:func:`stokes_drag`)
    and the pair terms of every enabled interaction. Updates the tangential stretches (one
    step of length ``dt``), ``touching`` flags, per-particle ``active`` contact flags and the
    diagnostics; adds pair stresslets to ``stress`` (not yet divided by the volume) when
    ``want_stress``. Writes the powers of the energy balance at these velocities into
    ``energy[E_RATE + c]`` for c = E_INPUT ... E_VDW (the inertial power is the integrator's)
    and adds the Coulomb dissipation of the step to ``energy[E_FRICTION]``. With ``complete``
    False the input and lubrication powers are left to the caller, which passes
    sum_pairs F_x r_y (returned second) and its own per-sphere sums to :func:`finish_powers`
    (the Verlet step loop does, where it reads the forces anyway).
    Returns (status code, sum_pairs F_x r_y).
    """
    radius, _, _, params, _ = model  # layout.MODEL_FIELDS
    force, torque, _ = out  # layout.FORCE_OUT_FIELDS
    energy = tally[kl.T_ENERGY]
    gdot = flow[2]
    box = params[P_BOX]
    d_drag = stokes_drag(pos, vel, spin, radius, gdot, box, force, torque)
    status, w_contact, w_vdw, friction, shear_moment = _pair_forces(
        pos, vel, spin, model, plist, flow, dt, want_stress, out, tally
    )
    if not _all_finite(force, torque):
        return STATUS_NONFINITE, shear_moment
    energy[E_RATE + E_DRAG] = d_drag
    energy[E_RATE + E_CONTACT] = w_contact
    energy[E_RATE + E_VDW] = w_vdw
    energy[E_FRICTION] += friction
    if complete:
        net_power, pair_torque_z = _net_power(pos, vel, spin, radius, gdot, box, force, torque)
        finish_powers(energy, gdot, shear_moment, net_power, pair_torque_z)
    return status, shear_moment


@nb.njit(cache=True)
def _pair_forces(pos, vel, spin, model, plist, flow, dt, want_stress, out, tally):
    """The pair terms of :func:`compute_forces`, added to its force and torque. Returns
    (status, power absorbed by the contacts and by the attraction, Coulomb dissipation of the
    step, sum_pairs F_x r_y)."""
    radius, species, lub_table, params, flags = model  # layout.MODEL_FIELDS
    pairs, n_pairs, stretch, touching = pair_history(plist)
    force, torque, stress = out  # layout.FORCE_OUT_FIELDS
    diag, closest, _, _ = tally  # layout.TALLY_FIELDS
    shift, u_shift, _ = flow
    box = params[P_BOX]
    h_outer = params[P_H_OUTER]
    reach = interaction_range(params)
    use_friction = (flags & USE_FRICTION) != 0
    status = STATUS_OK
    du = np.empty(3)
    res = np.empty(law.N_LUB)
    lub = np.empty(9)
    ctt = np.empty(9)
    n_contacts = 0
    w_contact = w_vdw = friction = shear_moment = 0.0
    for k in range(n_pairs):
        i, j, dx, dy, dz, image, dist = listed_pair(pos, pairs, k, box, shift)
        gap = dist - radius[i] - radius[j]
        if gap >= reach:
            # (a contact cannot open beyond h_outer in one step: no stretch energy to release)
            touching[k] = 0
            continue
        if gap < diag[D_MIN_GAP]:
            diag[D_MIN_GAP] = gap
        note_closest(closest, i, j, gap)
        if gap < params[P_UNSTABLE_GAP] and diag[D_BAD_I] < 0:
            diag[D_BAD_I] = i
            diag[D_BAD_J] = j
            diag[D_BAD_VALUE] = gap
            status = STATUS_UNSTABLE_STEP
        nx, ny, nz = dx / dist, dy / dist, dz / dist
        geom = (nx, ny, nz, dx, dy, dz)
        du[0] = vel[i, 0] - (vel[j, 0] + image * u_shift)
        du[1] = vel[i, 1] - vel[j, 1]
        du[2] = vel[i, 2] - vel[j, 2]
        fx = fy = fz = 0.0
        if (flags & USE_LUBRICATION) != 0:
            coef = lub_table[species[i], species[j]]
            _lubrication(i, j, gap, geom, du, spin, coef, params, torque, res, lub)
            if want_stress:
                add_stress(stress, C_LUB, lub[0], lub[1], lub[2], dx, dy, dz, True)
            fx += lub[0]
            fy += lub[1]
            fz += lub[2]
        if gap < 0.0:
            overlap = -gap
            n_contacts += 1
            if record_overlap(diag, i, j, overlap, params):
                status = STATUS_OVERLAP
            if (flags & USE_CONTACT) != 0:
                xi = _contact(
                    (k, i, j), overlap, geom, du, spin, radius, params, use_friction, stretch,
                    touching[k] != 0, dt, ctt,
                )  # fmt: skip
                if xi > diag[D_MAX_STRETCH]:
                    diag[D_MAX_STRETCH] = xi
                _contact_torques(i, j, geom, radius, torque, ctt)
                if want_stress:
                    add_stress(stress, C_CTT, ctt[0], ctt[1], ctt[2], dx, dy, dz, False)
                # -F_C . du - T_i . w_i - T_j . w_j = k_n overlap (du . n) - F_t . v_t
                w_contact += ctt[8]
                w_contact += ctt[6]
                friction += ctt[7]
                fx += ctt[0]
                fy += ctt[1]
                fz += ctt[2]
        elif touching[k] != 0 and use_friction:
            # the contact opened: its stretch energy is released (and never used again)
            friction += law.stretch_energy(
                params[P_KT], stretch[k, 0], stretch[k, 1], stretch[k, 2]
            )
        touching[k] = 1 if gap < 0.0 else 0
        if (flags & USE_ATTRACTION) != 0 and gap < h_outer:
            fa = law.vdw_force(params[P_HAMAKER], radius[i], radius[j], gap, params[P_EPS2])
            if want_stress:
                add_stress(stress, C_VDW, fa * nx, fa * ny, fa * nz, dx, dy, dz, False)
            w_vdw -= fa * (du[0] * nx + du[1] * ny + du[2] * nz)
            fx += fa * nx
            fy += fa * ny
            fz += fa * nz
        law.add_pair_force(force, i, j, fx, fy, fz)
        shear_moment += fx * dy
    diag[D_N_CONTACTS] = n_contacts
    return status, w_contact, w_vdw, friction, shear_moment


@nb.njit(cache=True, inline="always")
def _all_finite(force, torque):
    total = 0.0
    for i in range(force.shape[0]):
        total += abs(force[i, 0]) + abs(force[i, 1]) + abs(force[i, 2])
        total += abs(torque[i, 0]) + abs(torque[i, 1]) + abs(torque[i, 2])
    return math.isfinite(total)


@nb.njit(cache=True)
def _net_power(pos, vel, spin, radius, gdot, box, force, torque):
    """(sum_i F_i . u'_i + T_i . w'_i, sum_i T^P_z) for :func:`finish_powers`."""
    half = 0.5 * box
    net_power = 0.0
    pair_torque_z = 0.0
    for i in range(pos.shape[0]):
        ux = vel[i, 0] - gdot * (pos[i, 1] - half)
        wz = spin[i, 2] + 0.5 * gdot
        net_power += force[i, 0] * ux + force[i, 1] * vel[i, 1] + force[i, 2] * vel[i, 2]
        net_power += torque[i, 0] * spin[i, 0] + torque[i, 1] * spin[i, 1] + torque[i, 2] * wz
        # (8 pi a^3 written as a power here, as before the drag law was factored out: the
        # recorded powers stay bit-identical)
        pair_torque_z += torque[i, 2] + 8.0 * math.pi * radius[i] ** 3 * wz
    return net_power, pair_torque_z


@nb.njit(cache=True)
def stored_energy(pos, model, plist, shift):
    """Energy held by the pair potentials: (normal springs, tangential springs, attraction).

    Normal: k_n overlap^2 / 2 over overlapping pairs; tangential: k_t |xi|^2 / 2 over touching
    pairs (``touching`` as left by the last force evaluation); attraction: the potential of
    :func:`sheared.kernels.pair_laws.vdw_force`, zero at the outer cutoff (``vdw_energy``).
    """
    radius, _, _, params, flags = model  # layout.MODEL_FIELDS
    pairs, n_pairs, stretch, touching = pair_history(plist)
    box = params[P_BOX]
    h_outer = params[P_H_OUTER]
    k_n = params[P_KN]
    eps = math.sqrt(params[P_EPS2])
    use_contact = (flags & USE_CONTACT) != 0
    use_friction = (flags & USE_FRICTION) != 0
    use_vdw = (flags & USE_ATTRACTION) != 0
    e_n = e_t = e_a = 0.0  # normal springs, tangential springs, attraction
    for k in range(n_pairs):
        i, j, _, _, _, _, dist = listed_pair(pos, pairs, k, box, shift)
        gap = dist - radius[i] - radius[j]
        if gap >= h_outer:
            continue
        if gap < 0.0 and use_contact:
            e_n += 0.5 * k_n * gap * gap
            if use_friction and touching[k] != 0:
                e_t += law.stretch_energy(params[P_KT], stretch[k, 0], stretch[k, 1], stretch[k, 2])
        if use_vdw:
            e_a += law.vdw_energy(params[P_HAMAKER], radius[i], radius[j], gap, eps, h_outer)
    return e_n, e_t, e_a


@nb.njit(cache=True)
def list_contacts(pos, radius, pairs, n_pairs, box, shift):
    """Pairs (i, j), i < j, of the list ``pairs`` with surface gap h < 0, as an (M, 2) array."""
    out = np.empty((n_pairs, 2), dtype=np.int64)
    m = 0
    for k in range(n_pairs):
        i, j, _, _, _, _, dist = listed_pair(pos, pairs, k, box, shift)
        if dist < radius[i] + radius[j]:
            out[m, 0] = i
            out[m, 1] = j
            m += 1
    return out[:m].copy()
