"""Lees-Edwards geometry: nearest-image pair vectors and wrapping across the sheared faces.

The periodic images above the box (y + L) are displaced along x by the shift ``x_sh`` and move
with the extra velocity ``u_sh`` along x; those below by ``-x_sh`` and ``-u_sh``. For a pair
(i, j) the image of j nearest to i is returned with ``image = -1`` (below), ``0`` or ``+1``
(above); the velocity of that image is ``u_j + image * u_sh * e_x``.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np


@nb.njit(cache=True, inline="always")
def pair_vector(pos, i, j, box, shift):
    """Nearest-image vector r_ij = x_j - x_i under Lees-Edwards shift ``shift`` (units of a_1).

    Returns (dx, dy, dz, image) with image in {-1, 0, +1}: which y-image of j was used.
    """
    dx = pos[j, 0] - pos[i, 0]
    dy = pos[j, 1] - pos[i, 1]
    dz = pos[j, 2] - pos[i, 2]
    image = 0
    half = 0.5 * box
    if dy > half:
        dy -= box
        dx -= shift
        image = -1
    elif dy < -half:
        dy += box
        dx += shift
        image = 1
    # Positions live in [0, L), so |dx| < 2L and |dz| < L: two conditional shifts suffice and
    # are much cheaper than floor().
    if dx > half:
        dx -= box
        if dx > half:
            dx -= box
    elif dx < -half:
        dx += box
        if dx < -half:
            dx += box
    if dz > half:
        dz -= box
    elif dz < -half:
        dz += box
    return dx, dy, dz, image


@nb.njit(cache=True, inline="always")
def listed_pair(pos, pairs, k, box, shift):
    """Pair k of a pair list ``pairs`` (2, capacity): (i, j, dx, dy, dz, image, distance),
    with the nearest-image vector of :func:`pair_vector`."""
    i = pairs[0, k]
    j = pairs[1, k]
    dx, dy, dz, image = pair_vector(pos, i, j, box, shift)
    return i, j, dx, dy, dz, image, math.sqrt(dx * dx + dy * dy + dz * dz)


@nb.njit(cache=True)
def wrap_into_box(pos, vel, vel_pred, box, shift, u_shift):
    """Map every particle back into [0, L)^3, applying the Lees-Edwards jump across y faces.

    A particle leaving through the top face (y >= L) re-enters at the bottom displaced by
    ``-shift`` along x and with its x velocity reduced by ``u_shift`` (and vice versa), so its
    velocity relative to the local imposed flow is continuous. ``vel_pred`` gets the same
    velocity jump. Returns the number of face crossings through y.
    """
    crossings = 0
    for i in range(pos.shape[0]):
        y = pos[i, 1]
        if y >= box or y < 0.0:
            k = math.floor(y / box)
            pos[i, 1] = y - k * box
            pos[i, 0] -= k * shift
            vel[i, 0] -= k * u_shift
            vel_pred[i, 0] -= k * u_shift
            crossings += 1
            # Rounding can leave y == box exactly; keep the half-open interval.
            if pos[i, 1] >= box:
                pos[i, 1] -= box
        x = pos[i, 0]
        if x >= box or x < 0.0:
            pos[i, 0] = x - box * math.floor(x / box)
            if pos[i, 0] >= box:
                pos[i, 0] -= box
        z = pos[i, 2]
        if z >= box or z < 0.0:
            pos[i, 2] = z - box * math.floor(z / box)
            if pos[i, 2] >= box:
                pos[i, 2] -= box
    return crossings


@nb.njit(cache=True)
def all_pair_vectors(pos, box, shift):
    """Brute-force nearest-image vectors for every pair i < j (for tests and small systems)."""
    n = pos.shape[0]
    m = n * (n - 1) // 2
    out = np.empty((m, 3))
    images = np.empty(m, dtype=np.int8)
    k = 0
    for i in range(n):
        for j in range(i + 1, n):
            dx, dy, dz, image = pair_vector(pos, i, j, box, shift)
            out[k, 0] = dx
            out[k, 1] = dy
            out[k, 2] = dz
            images[k] = image
            k += 1
    return out, images
