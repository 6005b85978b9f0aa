"""The cluster snapshot of Fig. 4d as a product: one run at one stroboscopic frame.

:func:`cluster_snapshot_product` adds to :func:`sheared.analysis.clusters.cluster_snapshot`
(positions, radii, cluster labels, contact activity) what the figure shows: each particle's
``category`` (:data:`CATEGORIES`), the number of clusters and the run's phi and Sr, so that the
figure only plots. Written by ``sheared cluster-snapshot`` (workflow rule ``cluster_snapshot``).
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from sheared.analysis._common import RunLike, finish, open_run, run_attr, run_float, variable
from sheared.analysis.clusters import cluster_snapshot

#: Particle categories of the snapshot, by code.
CATEGORIES = {0: "inactive", 1: "active, in no cluster", 2: "in a contact cluster"}
INACTIVE, LOOSE, CLUSTERED = 0, 1, 2


def cluster_snapshot_product(run: RunLike, frame: int = -1) -> xr.Dataset:
    """The snapshot of ``run`` at ``frame`` (-1: the last) with the particle categories.

    Returns
    -------
    xarray.Dataset
        ``cluster_snapshot``'s variables, plus ``category`` (particle; codes
        :data:`CATEGORIES`), ``n_clusters`` (clusters of two or more particles), ``phi`` and
        ``Sr`` of the run (``Sr`` is ``inf`` for a run without attraction).
    """
    ds = open_run(run)
    snap = cluster_snapshot(ds, frame=frame)
    label = snap["label"].values
    active = snap["active"].values.astype(bool)
    category = np.where(label >= 0, CLUSTERED, np.where(active, LOOSE, INACTIVE)).astype(np.int8)
    n_clusters = int(label.max()) + 1 if (label >= 0).any() else 0
    codes = "; ".join(f"{k} = {v}" for k, v in CATEGORIES.items())
    out = snap.assign(
        category=variable(category, "particle", units="1", long_name=f"category: {codes}"),
        n_clusters=variable(
            n_clusters, (), units="1", long_name="contact clusters of two or more particles"
        ),
        phi=variable(run_float(ds, "phi", "a cluster snapshot"), (), units="1", long_name="phi"),
        # Sr may be inf (no attraction), which run_float refuses
        Sr=variable(float(run_attr(ds, "Sr", "a cluster snapshot")), (), units="1", long_name="Sr"),
    )
    out.attrs = dict(snap.attrs)
    return finish(out, snap, title="cluster snapshot (Fig. 4d)")
