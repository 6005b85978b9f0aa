"""Pair geometry in the periodic, Lees–Edwards sheared box ``[0, L)^3`` (model.md §7).

Convention: ``x_shift`` is the displacement along x (flow) of the periodic image *above* the
box (``y + L``) relative to the box itself, ``x_shift = gamma L mod L`` for box strain
``gamma``; the image below is displaced by ``-x_shift``. For a pair vector
``r = x_j - x_i``, when ``dy`` is wrapped by ``-L`` (j's image below is nearer) ``dx`` is
shifted by ``-x_shift``, when ``dy`` is wrapped by ``+L`` by ``+x_shift``; then x and z take the
plain minimum image. The result is the nearest image whenever some image lies within
``L/2`` (so always for contacts and the short-range pairs used here). At stroboscopic frames
of an oscillatory run the box strain is zero, so ``x_shift = 0`` and this is the ordinary
periodic minimum image. This is the rule of the engine's
``sheared.kernels.lees_edwards.pair_vector``.
"""

from __future__ import annotations

import numpy as np


def minimum_image(
    delta: np.ndarray, box_length: float, x_shift: float | np.ndarray = 0.0
) -> np.ndarray:
    """Nearest-image version of raw separation vectors ``delta = x_j - x_i`` (last axis xyz).

    ``x_shift`` may be an array broadcasting against ``delta[..., 0]`` (one shift per frame).
    """
    d = np.array(delta, dtype=float, copy=True)
    half = 0.5 * box_length
    shift = np.broadcast_to(np.asarray(x_shift, dtype=float), d.shape[:-1])
    above = d[..., 1] > half
    below = d[..., 1] < -half
    d[..., 1] -= box_length * above
    d[..., 0] -= shift * above
    d[..., 1] += box_length * below
    d[..., 0] += shift * below
    for axis in (0, 2):
        d[..., axis] -= box_length * np.floor(d[..., axis] / box_length + 0.5)
    return d


def pair_vectors(
    positions: np.ndarray,
    i: np.ndarray,
    j: np.ndarray,
    box_length: float,
    x_shift: float = 0.0,
) -> np.ndarray:
    """Nearest-image vectors ``r_ij = x_j - x_i`` for index arrays ``i``, ``j`` (a_1)."""
    pos = np.asarray(positions, dtype=float)
    return minimum_image(pos[np.asarray(j)] - pos[np.asarray(i)], box_length, x_shift)


def close_pairs(
    positions: np.ndarray,
    radii: np.ndarray,
    box_length: float,
    *,
    gap_max: float = 0.0,
    x_shift: float = 0.0,
    chunk: int = 256,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """All pairs ``i < j`` with surface gap ``h = |r_ij| - a_i - a_j < gap_max``.

    Brute force over all pairs, in chunks of rows to bound memory: adequate for the few
    hundred to few thousand spheres of these runs. Returns ``(i, j, h)``.
    """
    pos = np.asarray(positions, dtype=float)
    a = np.asarray(radii, dtype=float)
    n = pos.shape[0]
    out_i, out_j, out_h = [], [], []
    for start in range(0, n, chunk):
        rows = np.arange(start, min(start + chunk, n))
        delta = pos[None, :, :] - pos[rows, None, :]
        r = minimum_image(delta, box_length, x_shift)
        h = np.linalg.norm(r, axis=-1) - a[rows, None] - a[None, :]
        ii, jj = np.nonzero((h < gap_max) & (np.arange(n)[None, :] > rows[:, None]))
        out_i.append(rows[ii])
        out_j.append(jj)
        out_h.append(h[ii, jj])
    return (
        np.concatenate(out_i).astype(np.int64),
        np.concatenate(out_j).astype(np.int64),
        np.concatenate(out_h),
    )


def unwrap(positions: np.ndarray, box_length: float) -> tuple[np.ndarray, np.ndarray]:
    """Unwrap stroboscopic positions ``(frame, particle, xyz)`` taken at zero box strain.

    Each frame-to-frame step is the plain periodic minimum image (valid when every true step
    is shorter than ``L/2``). Returns the unwrapped trajectory (starting at frame 0's
    positions) and the steps ``(frame - 1, particle, xyz)``.
    """
    pos = np.asarray(positions, dtype=float)
    missing = np.isnan(pos).any(axis=(1, 2))
    if missing.any():
        return _unwrap_known(pos, missing, box_length)
    steps = minimum_image(np.diff(pos, axis=0), box_length)
    path = np.concatenate([pos[:1], pos[:1] + np.cumsum(steps, axis=0)])
    return path, steps


def _unwrap_known(pos: np.ndarray, missing: np.ndarray, box_length: float):
    """:func:`unwrap` of a trajectory with missing (NaN) frames, those of periods that period
    skipping extrapolated: each known frame is joined to the previous known one by the minimum
    image; missing frames, and the steps into or out of them, are NaN."""
    if missing[0]:
        raise ValueError("the first stroboscopic frame is missing")
    known = np.flatnonzero(~missing)
    joins = minimum_image(np.diff(pos[known], axis=0), box_length)
    path = np.full_like(pos, np.nan)
    path[known] = pos[known[0]] + np.concatenate([np.zeros_like(pos[:1]), np.cumsum(joins, 0)])
    return path, np.diff(path, axis=0)
