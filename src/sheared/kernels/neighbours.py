"""O(N) neighbour search with a cell list that stays correct across the sheared faces.

Cells have edge >= r_list. A particle's candidate neighbours lie in the 3 x 3 x 3 block of cells
around it, except in the rows across the y faces, whose images are displaced by the Lees-Edwards
shift: there the x range of cells is recomputed around ``x -+ shift``. Every pair is tested with
the exact nearest-image distance, so the result equals a brute-force search.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from sheared.kernels import layout as kl
from sheared.kernels.lees_edwards import pair_vector
from sheared.kernels.protocol import S_R_LIST, S_SKIN


@nb.njit(cache=True)
def build_pair_list(pos, box, shift, r_list, pair_i, pair_j):
    """Fill ``pair_i``/``pair_j`` with all pairs i < j closer than ``r_list`` (centre distance).

    Pairs come out sorted by (i, j). Returns the number of pairs, or -1 if the arrays are too
    small (neighbour overflow).
    """
    n = pos.shape[0]
    capacity = pair_i.shape[0]
    r2 = r_list * r_list
    nc = int(box // r_list)
    count = 0
    if nc < 3:
        for i in range(n):
            for j in range(i + 1, n):
                dx, dy, dz, _ = pair_vector(pos, i, j, box, shift)
                if dx * dx + dy * dy + dz * dz < r2:
                    if count >= capacity:
                        return -1
                    pair_i[count] = i
                    pair_j[count] = j
                    count += 1
        return count

    cell_size = box / nc
    head = np.full(nc * nc * nc, -1, dtype=np.int64)
    nxt = np.empty(n, dtype=np.int64)
    cell_of = np.empty((n, 3), dtype=np.int64)
    for p in range(n):
        cx = min(int(pos[p, 0] / cell_size), nc - 1)
        cy = min(int(pos[p, 1] / cell_size), nc - 1)
        cz = min(int(pos[p, 2] / cell_size), nc - 1)
        cell_of[p, 0] = cx
        cell_of[p, 1] = cy
        cell_of[p, 2] = cz
        c = (cx * nc + cy) * nc + cz
        nxt[p] = head[c]
        head[c] = p

    found = np.empty(n, dtype=np.int64)
    for i in range(n):
        cx = cell_of[i, 0]
        cy = cell_of[i, 1]
        cz = cell_of[i, 2]
        nfound = 0
        for dyc in range(-1, 2):
            ry = cy + dyc
            x_query = pos[i, 0]
            wrapped = False
            if ry < 0:
                ry += nc
                x_query += shift  # images of the top row sit at x - shift below the box
                wrapped = True
            elif ry >= nc:
                ry -= nc
                x_query -= shift
                wrapped = True
            if wrapped:
                lo = int(math.floor((x_query - r_list) / cell_size))  # noqa: RUF046 (numba typing)
                hi = int(math.floor((x_query + r_list) / cell_size))  # noqa: RUF046
            else:
                lo = cx - 1
                hi = cx + 1
            for rx_raw in range(lo, hi + 1):
                rx = rx_raw % nc
                for dzc in range(-1, 2):
                    rz = (cz + dzc) % nc
                    j = head[(rx * nc + ry) * nc + rz]
                    while j >= 0:
                        if j > i:
                            dx, dy, dz, _ = pair_vector(pos, i, j, box, shift)
                            if dx * dx + dy * dy + dz * dz < r2:
                                found[nfound] = j
                                nfound += 1
                        j = nxt[j]
        if count + nfound > capacity:
            return -1
        found_sorted = np.sort(found[:nfound])
        for k in range(nfound):
            pair_i[count] = i
            pair_j[count] = found_sorted[k]
            count += 1
    return count


@nb.njit(cache=True)
def carry_pair_state(
    old_i, old_j, old_n, old_stretch, old_flag, new_i, new_j, new_n, stretch, flag
):
    """Copy per-pair tangential history from the old sorted list to the new sorted list.

    Both lists are sorted by (i, j); pairs absent from the old list start with zero stretch.
    """
    a = 0
    for b in range(new_n):
        while a < old_n and (old_i[a] < new_i[b] or (old_i[a] == new_i[b] and old_j[a] < new_j[b])):
            a += 1
        if a < old_n and old_i[a] == new_i[b] and old_j[a] == new_j[b]:
            stretch[b, 0] = old_stretch[a, 0]
            stretch[b, 1] = old_stretch[a, 1]
            stretch[b, 2] = old_stretch[a, 2]
            flag[b] = old_flag[a]
        else:
            stretch[b, 0] = 0.0
            stretch[b, 1] = 0.0
            stretch[b, 2] = 0.0
            flag[b] = 0


@nb.njit(cache=True, inline="always")
def pair_history(plist):
    """(pairs, number of listed pairs, stretch, touching) of a pair-list state: the fields the
    force kernels read (any tuple whose first four fields are layout.PAIR_LIST_FIELDS')."""
    return plist[kl.PL_PAIRS], plist[kl.PL_N_PAIRS][0], plist[kl.PL_STRETCH], plist[kl.PL_TOUCHING]


@nb.njit(cache=True)
def rebuild_pairs(pos, box, shift, r_list, plist):
    """Rebuild the pair list of ``plist`` in place, carrying tangential history.

    Returns the new count, or -1 on overflow (the list is then left as it was)."""
    pairs = plist[kl.PL_PAIRS]
    stretch = plist[kl.PL_STRETCH]
    touching = plist[kl.PL_TOUCHING]
    scratch_i = plist[kl.PL_SCRATCH_I]
    scratch_j = plist[kl.PL_SCRATCH_J]
    scratch_stretch = plist[kl.PL_SCRATCH_STRETCH]
    scratch_touching = plist[kl.PL_SCRATCH_TOUCHING]
    m = build_pair_list(pos, box, shift, r_list, scratch_i, scratch_j)
    if m < 0:
        return -1
    carry_pair_state(
        pairs[0],
        pairs[1],
        plist[kl.PL_N_PAIRS][0],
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
def refresh_pair_list(pos, box, shift, shear, max_disp2, strain_step, plist):
    """Rebuild the pair list when the skin may have been used up; returns False on overflow.

    ``plist`` is the pair-list state (:data:`sheared.kernels.layout.PAIR_LIST_FIELDS`);
    ``shear`` the protocol vector, whose S_R_LIST / S_SKIN entries give the list radius and
    skin. ``disp`` holds each particle's non-affine displacement since the last build, its
    largest square ``max_disp2``; ``strain_step`` is the strain of the step just taken. A pair
    outside the list can come within range only after 2 max|disp| + (strain since build)
    r_list exceeds the skin (0.9: margin for the O(dt^2) error of the affine estimate).
    """
    list_state = plist[kl.PL_LIST_STATE]
    list_state[kl.L_STRAIN_SINCE_BUILD] += strain_step
    r_list = shear[S_R_LIST]
    if (
        2.0 * math.sqrt(max_disp2) + list_state[kl.L_STRAIN_SINCE_BUILD] * r_list
        <= 0.9 * shear[S_SKIN]
    ):
        return True
    m = rebuild_pairs(pos, box, shift, r_list, plist)
    if m < 0:
        return False
    plist[kl.PL_N_PAIRS][0] = m
    list_state[kl.L_STRAIN_SINCE_BUILD] = 0.0
    list_state[kl.L_N_BUILDS] += 1
    plist[kl.PL_DISP][:] = 0.0
    return True
