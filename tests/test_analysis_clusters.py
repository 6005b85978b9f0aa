"""Contact clusters: known graphs, periodic and sheared faces, run files, P(n), snapshot."""

from __future__ import annotations

import numpy as np
import pytest
from synthetic_runs import oscillatory_run

from sheared.analysis import (
    AnalysisError,
    close_pairs,
    cluster_labels,
    cluster_snapshot,
    clusters,
    size_distribution,
)


def test_labels_of_a_known_graph():
    # 0-1-2 chain, 5-6 pair, 3 4 7 isolated, 8-9-10-11 star
    i = np.array([0, 1, 5, 8, 8, 8])
    j = np.array([1, 2, 6, 9, 10, 11])
    labels, sizes = cluster_labels(12, i, j)
    assert sizes.tolist() == [4, 3, 2]
    assert labels.tolist() == [1, 1, 1, -1, -1, 2, 2, -1, 0, 0, 0, 0]


def test_size_ties_are_ordered_by_smallest_particle():
    labels, sizes = cluster_labels(6, np.array([4, 0]), np.array([5, 1]))
    assert sizes.tolist() == [2, 2]
    assert labels.tolist() == [0, 0, -1, -1, 1, 1]


def test_cluster_across_periodic_faces():
    box = 10.0
    pos = np.array(
        [
            [9.4, 5.0, 5.0],  # touches 1 across the x face
            [0.5, 5.0, 5.0],
            [5.0, 5.0, 9.3],  # touches 3 across the z face
            [5.0, 5.0, 0.6],
            [5.0, 2.0, 5.0],  # alone
        ]
    )
    i, j, h = close_pairs(pos, np.ones(5), box)
    assert list(zip(i.tolist(), j.tolist(), strict=True)) == [(0, 1), (2, 3)]
    np.testing.assert_allclose(h, [-0.9, -0.7], atol=1e-12)


def test_cluster_across_the_sheared_face_needs_the_shift():
    """A chain 0-1-2 that closes only through the Lees-Edwards image with x_shift = 3."""
    box, shift = 10.0, 3.0
    pos = np.array(
        [
            [1.0, 9.3, 5.0],  # near the top face
            [8.0, 0.5, 5.0],  # its image above sits at x = 8 + 3 - 10 = 1.0, y = 10.5
            [8.0, 2.3, 5.0],  # touches 1 directly
            [1.0, 1.2, 5.0],  # would touch 0's unshifted image: must not with the shift
        ]
    )
    radii = np.ones(4)
    i, j, _ = close_pairs(pos, radii, box, x_shift=shift)
    labels, sizes = cluster_labels(4, i, j)
    assert sizes.tolist() == [3]
    assert labels.tolist() == [0, 0, 0, -1]
    i0, j0, _ = close_pairs(pos, radii, box, x_shift=0.0)
    assert set(zip(i0.tolist(), j0.tolist(), strict=True)) == {(0, 3), (1, 2)}
    # and a shift by a whole box is no shift
    i1, j1, _ = close_pairs(pos, radii, box, x_shift=box)
    assert set(zip(i1.tolist(), j1.tolist(), strict=True)) == {(0, 3), (1, 2)}


def test_gap_threshold_adds_near_pairs():
    pos = np.array([[1.0, 1.0, 1.0], [3.05, 1.0, 1.0]])
    assert close_pairs(pos, np.ones(2), 10.0)[0].size == 0
    assert close_pairs(pos, np.ones(2), 10.0, gap_max=0.1)[0].tolist() == [0]


def _dense_run(seed=0, n=60, frames=6):
    rng = np.random.default_rng(seed)
    box = 8.0
    pos = rng.uniform(0, box, size=(frames + 1, n, 3))
    radii = np.where(np.arange(n) < 40, 1.0, 1.4)
    contacts = []
    for f in range(frames + 1):
        i, j, _ = close_pairs(pos[f], radii, box)
        contacts += [(f, a, b) for a, b in zip(i, j, strict=True)]
    run = oscillatory_run(
        n_periods=frames,
        positions=pos,
        n_particles=n,
        radius=radii,
        box_length=box,
        contacts=contacts,
    )
    return run, pos, radii, box


def test_run_contacts_and_positions_give_the_same_clusters():
    run, *_ = _dense_run()
    a = clusters(run, frames=[1, 2, 3, 4, 5, 6])
    b = clusters(run, method="positions", frames=[1, 2, 3, 4, 5, 6])
    np.testing.assert_array_equal(a["label"].values, b["label"].values)
    np.testing.assert_array_equal(a["size"].values, b["size"].values)
    assert a["frame"].values.tolist() == [1, 2, 3, 4, 5, 6]
    # sizes are consistent with the labels
    for f in range(6):
        lab = a["label"].values[f]
        counts = np.bincount(lab[lab >= 0])
        assert sorted(counts.tolist(), reverse=True) == counts.tolist()
        assert np.all(a["cluster_size"].values[f][lab >= 0] == counts[lab[lab >= 0]])


def test_size_distribution_and_frame_zero_never_used():
    contacts = [(0, 0, 1), (0, 1, 2)]  # frame 0: ignored
    contacts += [(f, 0, 1) for f in range(1, 6)] + [(f, 2, 3) for f in range(1, 6)]
    contacts += [(f, 4, 5) for f in range(1, 6)] + [(f, 5, 6) for f in range(1, 6)]
    run = oscillatory_run(n_periods=5, n_particles=10, contacts=contacts)
    cl = clusters(run)
    assert 0 not in cl["frame"].values
    dist = size_distribution(cl)
    assert dist["n"].values.tolist() == [2, 3]
    np.testing.assert_allclose(dist["P"].values, [2 / 3, 1 / 3])
    assert int(dist["n_clusters_total"]) == 3 * cl.sizes["frame"]


def test_snapshot_for_fig_4d():
    run, pos, radii, box = _dense_run(seed=1)
    snap = cluster_snapshot(run)
    assert int(snap["frame"]) == 6
    np.testing.assert_allclose(snap["position"].values, pos[6])
    i, j, _ = close_pairs(pos[6], radii, box)
    labels, _ = cluster_labels(60, i, j)
    np.testing.assert_array_equal(snap["label"].values, labels)
    assert snap["active"].dtype == np.int8
    assert {"units", "long_name"} <= set(snap["label"].attrs)


def test_no_contact_data_is_a_clear_error():
    run = oscillatory_run(stroboscopic=False)
    with pytest.raises(AnalysisError, match=r"missing variable\(s\) contact_frame, contact_i"):
        clusters(run)
    with pytest.raises(AnalysisError, match=r"missing variable\(s\) positions"):
        clusters(run, method="positions")


def test_run_frame_with_a_lees_edwards_shift_uses_it():
    """Steady-shear frames sit at nonzero box strain: the frame's shift (gamma mod 1) L joins a
    pair across the sheared face that the plain periodic image would miss."""
    box = 10.0
    pos = np.full((2, 3, 3), 5.0)
    pos[1, 0] = [1.0, 9.3, 5.0]
    pos[1, 1] = [8.0, 0.5, 5.0]  # image above at x = 8 + 3 - 10 = 1 when gamma = 2.3
    pos[1, 2] = [5.0, 5.0, 5.0]
    run = oscillatory_run(
        n_periods=1, positions=pos, n_particles=3, radius=np.ones(3), box_length=box
    )
    run.attrs["protocol"] = "steady"
    run["frame_strain_total"].values = np.array([0.0, 2.3])
    cl = clusters(run, method="positions", frames=[1])
    assert cl["label"].values[0].tolist() == [0, 0, -1]
    run["frame_strain_total"].values = np.array([0.0, 2.0])
    cl = clusters(run, method="positions", frames=[1])
    assert cl["label"].values[0].tolist() == [-1, -1, -1]
