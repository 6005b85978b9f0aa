"""Leading-order near-contact resistance functions of two unequal spheres (model.md §3).

``lam = a_j / a_i``; values are for mu = 1 and unit a_i, to be scaled by powers of a_i (or a_j)
and by the gap singularity 1/delta or ln(1/delta) as in the force law.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np


@nb.njit(cache=True, inline="always")
def r_xa1(lam):
    """Squeeze coefficient of 1/delta: 6 pi * 2 lam^2 / (1 + lam)^3."""
    return 6.0 * math.pi * 2.0 * lam * lam / (1.0 + lam) ** 3


@nb.njit(cache=True, inline="always")
def r_xa2(lam):
    """Squeeze coefficient of ln(1/delta): 6 pi lam (1 + 7 lam + lam^2) / (5 (1 + lam)^3)."""
    return 6.0 * math.pi * lam * (1.0 + 7.0 * lam + lam * lam) / (5.0 * (1.0 + lam) ** 3)


@nb.njit(cache=True, inline="always")
def r_ya(lam):
    """Shear coefficient: 6 pi * 4 lam (2 + lam + 2 lam^2) / (15 (1 + lam)^3)."""
    return 6.0 * math.pi * 4.0 * lam * (2.0 + lam + 2.0 * lam * lam) / (15.0 * (1.0 + lam) ** 3)


@nb.njit(cache=True, inline="always")
def r_yb(lam):
    """Pump (translation-rotation) coefficient: -4 pi lam (4 + lam) / (5 (1 + lam)^2)."""
    return -4.0 * math.pi * lam * (4.0 + lam) / (5.0 * (1.0 + lam) ** 2)


@nb.njit(cache=True, inline="always")
def r_yc(lam):
    """Self rotation coefficient: 8 pi * 2 lam / (5 (1 + lam))."""
    return 8.0 * math.pi * 2.0 * lam / (5.0 * (1.0 + lam))


@nb.njit(cache=True, inline="always")
def r_ycij(lam):
    """Cross rotation coefficient (scaled by a_i^3): 8 pi lam^2 / (10 (1 + lam))."""
    return 8.0 * math.pi * lam * lam / (10.0 * (1.0 + lam))


@nb.njit(cache=True)
def pair_resistances(a_i, a_j, gap, h_inner):
    """Scalar resistances of pair (i, j) at surface gap ``gap`` (mu = 1).

    Returns (X_A, Y_A, Y_B_ii, Y_B_ji, Y_C_ii, Y_C_ij, Y_C_jj) with the regularised gap
    delta = 2 max(gap, h_inner) / (a_i + a_j).
    """
    lam = a_j / a_i
    delta = 2.0 * max(gap, h_inner) / (a_i + a_j)
    log_term = math.log(1.0 / delta)
    x_a = a_i * (r_xa1(lam) / delta + r_xa2(lam) * log_term)
    y_a = a_i * r_ya(lam) * log_term
    y_b_ii = a_i * a_i * r_yb(lam) * log_term
    y_b_ji = a_j * a_j * r_yb(1.0 / lam) * log_term
    y_c_ii = a_i**3 * r_yc(lam) * log_term
    y_c_ij = a_i**3 * r_ycij(lam) * log_term
    y_c_jj = a_j**3 * r_yc(1.0 / lam) * log_term
    return x_a, y_a, y_b_ii, y_b_ji, y_c_ii, y_c_ij, y_c_jj


# Columns of the per-species-pair resistance table (already scaled by the radii).
T_XA1 = 0  # a_i R_xa1(lam)
T_XA2 = 1  # a_i R_xa2(lam)
T_YA = 2  # a_i R_ya(lam)
T_YB_II = 3  # a_i^2 R_yb(lam)
T_YB_JI = 4  # a_j^2 R_yb(1/lam)
T_YC_II = 5  # a_i^3 R_yc(lam)
T_YC_IJ = 6  # a_i^3 R_ycij(lam)
T_YC_JJ = 7  # a_j^3 R_yc(1/lam)
T_GAP_SCALE = 8  # 2 / (a_i + a_j): delta = gap * T_GAP_SCALE
N_TABLE = 9


@nb.njit(cache=True)
def resistance_table(species_radii):
    """Table[s, t, :] of the gap-independent factors of every resistance for species s, t.

    Evaluating the lambda-dependent rational functions once per species pair instead of once
    per pair and step removes a dozen divisions from the innermost loop.
    """
    n_s = species_radii.shape[0]
    table = np.empty((n_s, n_s, N_TABLE))
    for s in range(n_s):
        a_i = species_radii[s]
        for t in range(n_s):
            a_j = species_radii[t]
            lam = a_j / a_i
            table[s, t, T_XA1] = a_i * r_xa1(lam)
            table[s, t, T_XA2] = a_i * r_xa2(lam)
            table[s, t, T_YA] = a_i * r_ya(lam)
            table[s, t, T_YB_II] = a_i * a_i * r_yb(lam)
            table[s, t, T_YB_JI] = a_j * a_j * r_yb(1.0 / lam)
            table[s, t, T_YC_II] = a_i**3 * r_yc(lam)
            table[s, t, T_YC_IJ] = a_i**3 * r_ycij(lam)
            table[s, t, T_YC_JJ] = a_j**3 * r_yc(1.0 / lam)
            table[s, t, T_GAP_SCALE] = 2.0 / (a_i + a_j)
    return table


def species_of(radii: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(species index per particle, radius per species) for a list of radii."""
    values, index = np.unique(np.asarray(radii, dtype=np.float64), return_inverse=True)
    return index.astype(np.int64), values
