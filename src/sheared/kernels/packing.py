"""Overlap removal for random packings: iterated pairwise separation of overlapping spheres."""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from sheared.kernels.lees_edwards import pair_vector
from sheared.kernels.neighbours import build_pair_list


@nb.njit(cache=True)
def remove_overlaps(pos, radius, box, target_gap, accept_gap, max_sweeps):
    """Push spheres apart until every surface gap is >= ``accept_gap`` (periodic box, no shear).

    Each sweep moves both members of every pair closer than ``target_gap`` apart by half the
    deficit (a Jacobi step on the harmonic overlap energy). Returns (sweeps used, smallest gap).
    """
    n = pos.shape[0]
    a_max = radius.max()
    skin = 0.5
    r_list = 2.0 * a_max + target_gap + skin
    capacity = 64 * n
    pair_i = np.empty(capacity, dtype=np.int64)
    pair_j = np.empty(capacity, dtype=np.int64)
    move = np.zeros((n, 3))
    moved = np.zeros((n, 3))
    m = build_pair_list(pos, box, 0.0, r_list, pair_i, pair_j)
    min_gap = np.inf
    for sweep in range(max_sweeps):
        move[:] = 0.0
        min_gap = np.inf
        for k in range(m):
            i = pair_i[k]
            j = pair_j[k]
            dx, dy, dz, _ = pair_vector(pos, i, j, box, 0.0)
            d = math.sqrt(dx * dx + dy * dy + dz * dz)
            gap = d - radius[i] - radius[j]
            if gap < min_gap:
                min_gap = gap
            if gap < target_gap:
                s = 0.5 * (target_gap - gap) / max(d, 1e-12)
                move[i, 0] -= s * dx
                move[i, 1] -= s * dy
                move[i, 2] -= s * dz
                move[j, 0] += s * dx
                move[j, 1] += s * dy
                move[j, 2] += s * dz
        if min_gap >= accept_gap:
            return sweep, min_gap
        biggest = 0.0
        for i in range(n):
            for c in range(3):
                # Under-relaxed: a sphere pushed by many neighbours must not overshoot.
                step = 0.5 * move[i, c]
                pos[i, c] = (pos[i, c] + step) % box
                moved[i, c] += step
            d2 = moved[i, 0] ** 2 + moved[i, 1] ** 2 + moved[i, 2] ** 2
            if d2 > biggest:
                biggest = d2
        if 2.0 * math.sqrt(biggest) > 0.9 * skin:
            m = build_pair_list(pos, box, 0.0, r_list, pair_i, pair_j)
            moved[:] = 0.0
    return max_sweeps, min_gap
