"""Clusters: connected components of the contact graph at stroboscopic frames.

* Edges: the contact pairs the engine recorded at each frame (``contact_frame``,
  ``contact_i``, ``contact_j``; ``h < 0``), or, with ``method="positions"``, every pair with
  surface gap ``h < gap_max`` computed from the frame's positions and radii (``gap_max = 0``:
  contacts; a small positive value adds pairs inside an attraction range). Pair vectors use
  the Lees–Edwards nearest image of :mod:`sheared.analysis.geometry` with the frame's shift
  (zero at oscillatory frames), so clusters spanning periodic and sheared faces are one cluster.
* Components by :func:`scipy.sparse.csgraph.connected_components`.
* Labels: clusters of two or more particles are numbered ``0, 1, ...`` by decreasing size (ties
  by their smallest particle index); particles in no contact get ``-1``.
* Frames: frame 0 (the initial state) is never used. By default the frames are those after the
  transient cut by MSER on the per-frame fraction of particles in clusters (``frames=``
  overrides).
* ``P(n)``: the fraction of all clusters of size ``n >= 2`` pooled over the frames used.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import xarray as xr
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from sheared.analysis._common import (
    AnalysisError,
    RunLike,
    coordinate,
    finish,
    open_run,
    protocol,
    require,
    run_float,
    run_source,
    variable,
)
from sheared.analysis.geometry import close_pairs
from sheared.analysis.stats import MIN_BLOCKS, mser_truncation


def cluster_labels(n_particles: int, i: np.ndarray, j: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Labels of the connected components of the graph with edges ``(i, j)``.

    Returns
    -------
    labels:
        ``(n_particles,)``: ``0..C-1`` by decreasing cluster size, ``-1`` for isolated particles.
    sizes:
        ``(C,)`` sizes of clusters ``0..C-1`` (all ``>= 2``).
    """
    i = np.asarray(i, dtype=np.int64)
    j = np.asarray(j, dtype=np.int64)
    if i.size and (min(i.min(), j.min()) < 0 or max(i.max(), j.max()) >= n_particles):
        raise ValueError("contact indices out of range")
    graph = coo_matrix(
        (np.ones(i.size, dtype=np.int8), (i, j)), shape=(n_particles, n_particles)
    ).tocsr()
    _, comp = connected_components(graph, directed=False)
    sizes = np.bincount(comp)
    first = np.full(sizes.size, n_particles, dtype=np.int64)
    np.minimum.at(first, comp, np.arange(n_particles))
    order = np.lexsort((first, -sizes))
    order = order[sizes[order] >= 2]
    relabel = np.full(sizes.size, -1, dtype=np.int64)
    relabel[order] = np.arange(order.size)
    return relabel[comp], sizes[order]


def _frame_shift(ds: xr.Dataset, frame: int, box: float) -> float:
    """Lees–Edwards shift at a frame: zero in oscillation, ``(gamma mod 1) L`` in steady shear."""
    if protocol(ds) == "oscillatory":
        return 0.0
    require(ds, ["frame_strain_total"], "the Lees-Edwards shift of a steady-shear frame")
    gamma = float(ds["frame_strain_total"].values[frame])
    return float((gamma % 1.0) * box)


def frame_edges(
    run: RunLike, frame: int, *, method: str = "contacts", gap_max: float = 0.0
) -> tuple[np.ndarray, np.ndarray]:
    """Edges ``(i, j)`` of the cluster graph at one frame."""
    ds = open_run(run)
    if method == "contacts":
        require(ds, ["contact_frame", "contact_i", "contact_j"], "clusters from contacts")
        sel = np.asarray(ds["contact_frame"].values) == frame
        return (
            np.asarray(ds["contact_i"].values)[sel].astype(np.int64),
            np.asarray(ds["contact_j"].values)[sel].astype(np.int64),
        )
    if method == "positions":
        require(ds, ["positions", "radius"], "clusters from positions")
        box = run_float(ds, "box_length", "clusters from positions")
        pos = np.asarray(ds["positions"].values[frame], dtype=float)
        i, j, _ = close_pairs(
            pos,
            np.asarray(ds["radius"].values, dtype=float),
            box,
            gap_max=gap_max,
            x_shift=_frame_shift(ds, frame, box),
        )
        return i, j
    raise ValueError(f"method must be 'contacts' or 'positions', got {method!r}")


def _n_frames(ds: xr.Dataset, method: str) -> int:
    if method == "contacts":
        require(ds, ["contact_frame", "contact_i", "contact_j"], "clusters from contacts")
    if method == "positions" or "positions" in ds.variables:
        require(ds, ["positions"], "clusters")
        return int(ds["positions"].shape[0])
    require(ds, ["frame_time"], "clusters")
    return int(ds["frame_time"].size)


def clusters(
    run: RunLike,
    *,
    method: str = "contacts",
    gap_max: float = 0.0,
    frames: Sequence[int] | None = None,
) -> xr.Dataset:
    """Cluster labels at stroboscopic frames and the pooled cluster sizes.

    Parameters
    ----------
    method, gap_max:
        Edge definition (module docstring).
    frames:
        Frames to analyse (``>= 1``); default: after the MSER transient (module docstring).

    Returns
    -------
    xarray.Dataset
        ``label`` and ``cluster_size`` (frame, particle), ``n_clusters``, ``largest_cluster``
        and ``clustered_fraction`` (frame), and over dim ``cluster`` (clusters of ``n >= 2``
        pooled over the frames) ``size`` and ``cluster_frame``; scalar ``transient_frames``.
    """
    ds = open_run(run)
    src = run_source(ds)
    require(ds, ["radius"], "clusters")
    n = int(ds["radius"].size)
    n_frames = _n_frames(ds, method)
    all_frames = np.arange(1, n_frames)
    if all_frames.size == 0:
        raise AnalysisError(f"{src}: no stroboscopic frame after the initial state")
    labels = np.empty((all_frames.size, n), dtype=np.int64)
    sizes_per_frame = []
    for row, f in enumerate(all_frames):
        i, j = frame_edges(ds, int(f), method=method, gap_max=gap_max)
        labels[row], sizes = cluster_labels(n, i, j)
        sizes_per_frame.append(sizes)
    clustered = (labels >= 0).mean(axis=1)
    if frames is None:
        # Too few frames for the MSER rule: keep them all.
        cut = mser_truncation(clustered) if all_frames.size >= MIN_BLOCKS else 0
        use = all_frames[cut:]
    else:
        use = np.asarray(sorted(set(int(f) for f in frames)), dtype=np.int64)
        if use.size == 0 or use.min() < 1 or use.max() >= n_frames:
            raise AnalysisError(f"{src}: frames must lie in 1..{n_frames - 1}, got {list(use)}")
        cut = -1
    rows = use - 1
    pooled = [sizes_per_frame[r] for r in rows]
    size = np.concatenate(pooled) if pooled else np.zeros(0, dtype=np.int64)
    cluster_frame = np.concatenate(
        [np.full(len(s), f, dtype=np.int64) for s, f in zip(pooled, use, strict=True)]
    )
    size_of = np.where(
        labels >= 0,
        np.take_along_axis(_padded_sizes(sizes_per_frame), np.maximum(labels, 0), axis=1),
        1,
    )
    out = xr.Dataset(
        {
            "label": variable(
                labels[rows],
                ("frame", "particle"),
                units="1",
                long_name="cluster label (0 = largest; -1 = not in a contact)",
            ),
            "cluster_size": variable(
                size_of[rows],
                ("frame", "particle"),
                units="1",
                long_name="size of the particle's cluster (1 if isolated)",
            ),
            "n_clusters": variable(
                np.array([sizes_per_frame[r].size for r in rows]),
                "frame",
                units="1",
                long_name="clusters of two or more particles",
            ),
            "largest_cluster": variable(
                np.array([s.max() if s.size else 1 for s in pooled]),
                "frame",
                units="1",
                long_name="size of the largest cluster",
            ),
            "clustered_fraction": variable(
                clustered[rows], "frame", units="1", long_name="fraction of particles in clusters"
            ),
            "size": variable(size, "cluster", units="1", long_name="cluster size n (n >= 2)"),
            "cluster_frame": variable(
                cluster_frame, "cluster", units="1", long_name="frame of the cluster"
            ),
            "transient_frames": variable(
                int(cut), (), units="1", long_name="frames after frame 0 dropped (-1: chosen)"
            ),
        },
        coords={"frame": coordinate(use, "frame", units="1", long_name="stroboscopic frame")},
    )
    return finish(
        out,
        ds,
        title="contact clusters",
        method=method,
        gap_max=float(gap_max),
        label_rule="0.. by decreasing size, ties by smallest particle index; -1 isolated",
        transient_rule="MSER on the per-frame clustered fraction; frame 0 never used",
    )


def _padded_sizes(sizes_per_frame: list[np.ndarray]) -> np.ndarray:
    width = max(1, max((s.size for s in sizes_per_frame), default=1))
    out = np.ones((len(sizes_per_frame), width), dtype=np.int64)
    for row, s in enumerate(sizes_per_frame):
        out[row, : s.size] = s
    return out


def size_distribution(cl: xr.Dataset, *, n_min: int = 2) -> xr.Dataset:
    """``P(n)``: fraction of the pooled clusters of size ``n``, for ``n >= n_min``.

    Parameters
    ----------
    cl:
        A product of :func:`clusters`.
    """
    sizes = np.asarray(cl["size"].values, dtype=np.int64)
    sizes = sizes[sizes >= n_min]
    if sizes.size == 0:
        raise AnalysisError(
            f"{cl.attrs.get('source_runs', 'clusters')}: no cluster of size >= {n_min}"
        )
    n_values = np.arange(n_min, sizes.max() + 1)
    counts = np.bincount(sizes - n_min, minlength=n_values.size)
    out = xr.Dataset(
        {
            "count": variable(counts, "n", units="1", long_name="clusters of size n"),
            "P": variable(
                counts / sizes.size, "n", units="1", long_name="cluster size distribution P(n)"
            ),
            "n_clusters_total": variable(
                sizes.size, (), units="1", long_name="clusters pooled over the frames"
            ),
        },
        coords={"n": coordinate(n_values, "n", units="1", long_name="cluster size")},
    )
    return finish(out, cl, title="cluster size distribution", n_min=int(n_min))


def cluster_snapshot(
    run: RunLike, frame: int = -1, *, method: str = "contacts", gap_max: float = 0.0
) -> xr.Dataset:
    """Positions, radii, cluster labels and activity at one frame (Fig. 4d).

    ``frame = -1`` is the last frame. ``active`` is the contact activity flag of the period
    ending at the frame (inactive particles are drawn grey in the figure).
    """
    ds = open_run(run)
    require(ds, ["positions", "radius", "active"], "a cluster snapshot")
    n_frames = int(ds["positions"].shape[0])
    f = frame % n_frames if frame < 0 else frame
    if not 1 <= f < n_frames:
        raise AnalysisError(f"{run_source(ds)}: snapshot frame {frame} not in 1..{n_frames - 1}")
    n = int(ds["radius"].size)
    labels, sizes = cluster_labels(n, *frame_edges(ds, f, method=method, gap_max=gap_max))
    out = xr.Dataset(
        {
            "position": variable(
                np.asarray(ds["positions"].values[f]),
                ("particle", "xyz"),
                units="a_1",
                long_name="position at the frame, wrapped into [0, L)",
            ),
            "radius": variable(
                np.asarray(ds["radius"].values), "particle", units="a_1", long_name="radius a_i"
            ),
            "label": variable(
                labels,
                "particle",
                units="1",
                long_name="cluster label (0 = largest; -1 = not in a contact)",
            ),
            "cluster_size": variable(
                np.where(labels >= 0, sizes[np.maximum(labels, 0)] if sizes.size else 1, 1),
                "particle",
                units="1",
                long_name="size of the particle's cluster",
            ),
            "active": variable(
                np.asarray(ds["active"].values[f - 1], dtype=np.int8),
                "particle",
                units="1",
                long_name="contact activity during the period ending at the frame",
            ),
            "frame": variable(f, (), units="1", long_name="stroboscopic frame"),
            "box_length": variable(
                run_float(ds, "box_length", "a cluster snapshot"),
                (),
                units="a_1",
                long_name="box edge",
            ),
        },
        coords={"xyz": ("xyz", ["x", "y", "z"])},
    )
    return finish(out, ds, title="cluster snapshot", method=method, gap_max=float(gap_max))
