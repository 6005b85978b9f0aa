"""Test helper: evaluate the force kernel on a small explicit configuration."""

from __future__ import annotations

import numpy as np

from sheared.kernels import forces as kf
from sheared.kernels import resistance as kr
from sheared.kernels.neighbours import build_pair_list

ALL = kf.USE_LUBRICATION | kf.USE_CONTACT | kf.USE_FRICTION | kf.USE_ATTRACTION


class ForceField:
    """Holds a configuration and the per-pair history between kernel calls."""

    def __init__(
        self,
        pos,
        radius,
        box,
        *,
        k_n=1e3,
        k_t=300.0,
        mu_c=0.5,
        h_inner=1e-3,
        h_outer=0.2,
        hamaker=0.0,
        eps2=1e-5,
        flags=ALL,
        shift=0.0,
        u_shift=0.0,
    ):
        self.pos = np.asarray(pos, dtype=float).copy()
        self.radius = np.asarray(radius, dtype=float)
        self.species, species_radii = kr.species_of(self.radius)
        self.table = kr.resistance_table(species_radii)
        self.box = float(box)
        self.params = np.zeros(kf.N_PARAMS)
        self.params[kf.P_BOX] = box
        self.params[kf.P_KN] = k_n
        self.params[kf.P_KT] = k_t
        self.params[kf.P_MU_C] = mu_c
        self.params[kf.P_H_INNER] = h_inner
        self.params[kf.P_H_OUTER] = h_outer
        self.params[kf.P_HAMAKER] = hamaker
        self.params[kf.P_EPS2] = eps2
        self.params[kf.P_LARGE_OVERLAP] = 0.05
        self.params[kf.P_OVERLAP_LIMIT] = 1.0
        self.params[kf.P_UNSTABLE_GAP] = -np.inf  # no Verlet step limit on the pairs
        self.flags = flags
        self.shift = shift
        self.u_shift = u_shift
        n = self.pos.shape[0]
        cap = max(16, n * n)
        self.pairs = np.zeros((2, cap), dtype=np.int64)
        self.pair_i = self.pairs[0]
        self.pair_j = self.pairs[1]
        r_list = 2 * self.radius.max() + h_outer + 0.5
        self.n_pairs = build_pair_list(self.pos, self.box, shift, r_list, self.pair_i, self.pair_j)
        self.stretch = np.zeros((cap, 3))
        self.touching = np.zeros(cap, dtype=np.int8)
        self.closest = np.full(n, np.inf)
        self.energy = np.zeros(kf.N_ENERGY)

    def evaluate(self, vel=None, spin=None, gdot=0.0, dt=1e-3, want_stress=True):
        n = self.pos.shape[0]
        vel = np.zeros((n, 3)) if vel is None else np.asarray(vel, dtype=float)
        spin = np.zeros((n, 3)) if spin is None else np.asarray(spin, dtype=float)
        force = np.zeros((n, 3))
        torque = np.zeros((n, 3))
        stress = np.zeros((4, 6))
        diag = kf.new_diagnostics()
        model = (self.radius, self.species, self.table, self.params, self.flags)
        pair_state = (self.pairs, np.array([self.n_pairs]), self.stretch, self.touching)
        tally = (diag, self.closest, self.energy, np.zeros(0))
        status, _ = kf.compute_forces(
            self.pos,
            vel,
            spin,
            model,
            pair_state,
            (self.shift, self.u_shift, gdot),
            dt,
            want_stress,
            (force, torque, stress),
            tally,
            True,
        )
        assert status == kf.STATUS_OK, status
        return force, torque, stress, diag

    def drag(self, vel, spin, gdot=0.0):
        """The one-body Stokes drag alone (to subtract from the total)."""
        vel = np.asarray(vel, dtype=float)
        spin = np.asarray(spin, dtype=float)
        a = self.radius[:, None]
        u_inf = np.zeros_like(vel)
        u_inf[:, 0] = gdot * (self.pos[:, 1] - 0.5 * self.box)
        w_inf = np.zeros_like(spin)
        w_inf[:, 2] = -0.5 * gdot
        return -6 * np.pi * a * (vel - u_inf), -8 * np.pi * a**3 * (spin - w_inf)
