"""Random packings and the seed-file format."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import FIXTURES

from sheared.packing import (
    DEFAULT_MIN_GAP,
    PackingError,
    composition,
    random_packing,
    read_seed_file,
    write_seed_file,
)

SEED_040 = FIXTURES / "seeds" / "D3N500VF0.4Bidi1.4_0.5Cubic_1_.dat"
SEED_050 = FIXTURES / "seeds" / "D3N500VF0.5Bidi1.4_0.5Cubic_1_.dat"


def test_paper_composition():
    assert composition(500, 1.4, 1.0) == (366, 134)
    assert composition(100, 1.0, 1.0) == (100, 0)


@pytest.mark.parametrize("phi", [0.1, 0.4, 0.55])
def test_random_packing_has_no_overlaps_and_requested_phi(phi):
    packing = random_packing(500, phi, seed=7)
    assert packing.volume_fraction == pytest.approx(phi, rel=1e-12)
    assert packing.min_gap() >= DEFAULT_MIN_GAP * (1 - 1e-9)
    radii = packing.radii
    assert (radii == 1.0).sum() == 366 and (radii == 1.4).sum() == 134
    phi_small = 4 / 3 * np.pi * np.sum(radii[radii == 1.0] ** 3) / packing.box_length**3
    assert phi_small == pytest.approx(phi / 2, rel=0.01)
    assert ((packing.positions >= 0) & (packing.positions < packing.box_length)).all()


def test_random_packing_is_deterministic_and_seed_dependent():
    a = random_packing(200, 0.45, seed=1)
    b = random_packing(200, 0.45, seed=1)
    c = random_packing(200, 0.45, seed=2)
    np.testing.assert_array_equal(a.positions, b.positions)
    assert not np.array_equal(a.positions, c.positions)


def test_too_small_box_is_refused():
    with pytest.raises(PackingError, match="too small"):
        random_packing(4, 0.4)


@pytest.mark.parametrize(
    ("path", "phi", "box"), [(SEED_040, 0.4, 19.7325), (SEED_050, 0.5, 18.3181)]
)
def test_authors_seed_files(path, phi, box):
    packing = read_seed_file(path)
    assert packing.n_particles == 500
    assert packing.box_length == pytest.approx(box, abs=1e-4)
    assert packing.volume_fraction == pytest.approx(phi, rel=1e-9)
    assert packing.min_gap() > 0
    assert sorted(set(packing.radii)) == [1.0, 1.4]


def test_seed_file_round_trip(tmp_path):
    packing = random_packing(100, 0.3, seed=4)
    path = tmp_path / "seed.dat"
    write_seed_file(packing, path)
    back = read_seed_file(path)
    np.testing.assert_array_equal(back.positions, packing.positions)
    np.testing.assert_array_equal(back.radii, packing.radii)
    assert back.box_length == packing.box_length
    assert path.read_text().splitlines()[0] == "# np1 np2 vf lx ly lz vf1 vf2 disp"


def test_seed_file_axes_follow_the_authors_convention(tmp_path):
    """Known answer: the authors shear along file column 2 with the gradient along column 3
    and the vorticity along column 1, so (x, y, z) = (column 2, column 3, column 1)."""
    path = tmp_path / "three.dat"
    box = 10.0
    path.write_text(
        "# np1 np2 vf lx ly lz vf1 vf2 disp\n"
        f"# 2 1 {4 / 3 * np.pi * (2 + 1.4**3) / box**3!r} 10 10 10 0 0 0\n"
        "1 2 3 1\n"
        "4 5 6 1\n"
        "7.5 8.25 -0.5 1.4\n"
    )
    packing = read_seed_file(path)
    np.testing.assert_array_equal(
        packing.positions, [[2.0, 3.0, 1.0], [5.0, 6.0, 4.0], [8.25, 9.5, 7.5]]
    )
    np.testing.assert_array_equal(packing.radii, [1.0, 1.0, 1.4])
    # and the writer puts (z, x, y) in columns 1-3, so the authors' code would read it back
    # with the same flow, gradient and vorticity
    out = tmp_path / "out.dat"
    write_seed_file(packing, out)
    rows = [line.split() for line in out.read_text().splitlines()[2:]]
    assert [[float(v) for v in row] for row in rows] == [
        [1.0, 2.0, 3.0, 1.0],
        [4.0, 5.0, 6.0, 1.0],
        [7.5, 8.25, 9.5, 1.4],
    ]


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("# wrong header\n# 1\n0 0 0 1\n", ":1: expected the header"),
        ("# np1 np2 vf lx ly lz vf1 vf2 disp\n# 1 0 0.1\n0 0 0 1\n", ":2: expected 9 values"),
        ("# np1 np2 vf lx ly lz vf1 vf2 disp\n# 2 0 0.1 5 5 5 0.1 0 0\n0 0 0 1\n1 1 x 1\n", ":4:"),
        ("# np1 np2 vf lx ly lz vf1 vf2 disp\n# 3 0 0.1 5 5 5 0.1 0 0\n0 0 0 1\n", "announces 3"),
    ],
)
def test_bad_seed_files(tmp_path, text, match):
    path = tmp_path / "bad.dat"
    path.write_text(text)
    with pytest.raises(PackingError, match=match):
        read_seed_file(path)


def test_default_gap_keeps_pairs_out_of_the_attraction_range_like_the_authors_seed():
    """No pair of a default packing starts inside the van der Waals range (eps = 3.2e-3 a_1),
    as in the authors' phi = 0.40 seed; a gap of 1e-3 would put hundreds of pairs there."""
    seed = read_seed_file(SEED_040)
    ours = random_packing(500, 0.4, seed=1)
    tight = random_packing(500, 0.4, seed=1, min_gap=1e-3)
    eps = np.sqrt(1e-5)

    def pairs_within(packing, gap):
        x, a, box = packing.positions, packing.radii, packing.box_length
        d = x[:, None, :] - x[None, :, :]
        d -= box * np.round(d / box)
        h = np.sqrt((d**2).sum(-1)) - (a[:, None] + a[None, :])
        return int((h[np.triu_indices(len(a), 1)] < gap).sum())

    assert pairs_within(seed, 3 * eps) == 0
    assert pairs_within(ours, 3 * eps) == 0
    assert pairs_within(tight, 3 * eps) > 100
