"""Initial configurations: random non-overlapping bidisperse packings and the seed-file format.

Composition. ``N`` spheres of radii ``a_1 = 1`` and ``a_2 = size_ratio``; the volume-fraction
ratio ``volume_ratio = phi_2 / phi_1`` fixes ``N_2 / N_1 = volume_ratio / size_ratio^3``, rounded
to the nearest integer count of small spheres (366 + 134 for the paper's N = 500, 1.4, 1). The
cubic box edge then follows from the requested total ``phi`` exactly.

Seed-file format (the authors' and LF_DEM's text format)::

    # np1 np2 vf lx ly lz vf1 vf2 disp
    # 366 134 0.4 19.73 19.73 19.73 0.2 0.2 0
    x y z a
    ...

Axis convention. The authors' code shears these files with the flow along file column 2, the
velocity gradient along column 3 and the vorticity along column 1 (their initial velocity is
``shear_rate * (column 3 - L/2)`` along column 2). This project's axes are x = flow, y = gradient,
z = vorticity, so the reader takes (x, y, z) = (column 2, column 3, column 1) and the writer
writes the inverse, (column 1, column 2, column 3) = (z, x, y): a file written here and read
back gives the same positions bit for bit, and the authors' files are sheared in the plane in
which the authors sheared them. Reading the columns in file order would shear the same spheres
in another plane: a statistically equivalent state, but not the state the authors ran.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sheared.errors import PackingError
from sheared.kernels.packing import remove_overlaps

#: Smallest surface gap (a_1) of a random packing. The authors' seed configurations (N = 500,
#: phi = 0.40 and 0.50) have no gap below 0.0118 and most near pairs at 0.015-0.03; a gap of
#: 1e-3 would leave about 540 pairs below the van der Waals range eps = 3.2e-3, at 90% of the
#: peak attraction and at the lubrication cutoff, in contact within the first period at any Sr.
DEFAULT_MIN_GAP = 0.01


@dataclass(frozen=True)
class Packing:
    """Sphere centres ``positions`` (N, 3) in [0, L)^3 and ``radii`` (N,), units of a_1."""

    positions: np.ndarray
    radii: np.ndarray
    box_length: float

    @property
    def n_particles(self) -> int:
        """Number of spheres."""
        return int(self.radii.size)

    @property
    def volume_fraction(self) -> float:
        """Total solid volume fraction sum(4/3 pi a^3) / L^3."""
        return float(4.0 / 3.0 * math.pi * np.sum(self.radii**3) / self.box_length**3)

    def min_gap(self) -> float:
        """Smallest surface gap between any two spheres (periodic minimum image), units of a_1."""
        from sheared.kernels.lees_edwards import all_pair_vectors

        if self.n_particles > 5000:
            raise PackingError("min_gap is brute force; use it for N <= 5000")
        vectors, _ = all_pair_vectors(self.positions, self.box_length, 0.0)
        i, j = np.triu_indices(self.n_particles, 1)
        dist = np.sqrt(np.sum(vectors**2, axis=1))
        return float(np.min(dist - self.radii[i] - self.radii[j]))


def composition(n_particles: int, size_ratio: float, volume_ratio: float) -> tuple[int, int]:
    """Numbers (N_1, N_2) of small and large spheres for the requested volume ratio."""
    if n_particles < 1:
        raise PackingError(f"N must be positive, got {n_particles}")
    if size_ratio == 1.0 or volume_ratio == 0.0:
        return n_particles, 0
    n_small = round(n_particles / (1.0 + volume_ratio / size_ratio**3))
    return n_small, n_particles - n_small


def box_length_for(radii: np.ndarray, phi: float) -> float:
    """Edge of the cubic box holding spheres ``radii`` at volume fraction ``phi``."""
    return float((4.0 / 3.0 * math.pi * np.sum(radii**3) / phi) ** (1.0 / 3.0))


def random_packing(
    n_particles: int,
    phi: float,
    *,
    size_ratio: float = 1.4,
    volume_ratio: float = 1.0,
    seed: int = 0,
    min_gap: float = DEFAULT_MIN_GAP,
    max_sweeps: int = 200_000,
) -> Packing:
    """Random non-overlapping bidisperse packing, deterministic for a given ``seed``.

    Centres are drawn uniformly, then overlaps are relaxed away until every surface gap is at
    least ``min_gap`` (units of a_1; see :data:`DEFAULT_MIN_GAP` for why 0.01). The relaxation
    leaves many pairs between ``min_gap`` and ``2 min_gap``. Works up to phi = 0.55 (random
    close packing of this mixture is near 0.65). Small spheres come first in the arrays.
    """
    if not 0.0 < phi <= 0.58:
        raise PackingError(f"phi must be in (0, 0.58] for a random packing, got {phi}")
    n_small, n_large = composition(n_particles, size_ratio, volume_ratio)
    radii = np.concatenate([np.ones(n_small), np.full(n_large, float(size_ratio))])
    box = box_length_for(radii, phi)
    if box < 2.0 * (2.0 * radii.max() + 0.2) + 1e-9:
        raise PackingError(
            f"box edge {box:.3f} a_1 is too small for N = {n_particles} at phi = {phi}: it must "
            f"exceed twice the interaction range ({2 * (2 * radii.max() + 0.2):.3f} a_1)"
        )
    rng = np.random.default_rng(seed)
    positions = rng.uniform(0.0, box, size=(n_particles, 3))
    sweeps, gap = remove_overlaps(positions, radii, box, 2.0 * min_gap + 1e-9, min_gap, max_sweeps)
    if gap < min_gap:
        raise PackingError(
            f"overlap removal did not converge in {sweeps} sweeps at phi = {phi} "
            f"(smallest gap {gap:.3g} a_1, wanted >= {min_gap:g})"
        )
    return Packing(positions=positions, radii=radii, box_length=box)


SEED_HEADER = "# np1 np2 vf lx ly lz vf1 vf2 disp"

#: File column (0-based) holding each of this project's axes (flow x, gradient y, vorticity z).
SEED_COLUMN_OF_AXIS = (1, 2, 0)
#: This project's axis written to each file column: the inverse permutation of the above.
SEED_AXIS_OF_COLUMN = tuple(SEED_COLUMN_OF_AXIS.index(column) for column in range(3))


def read_seed_file(path: str | os.PathLike[str]) -> Packing:
    """Read a packing in the authors' / LF_DEM text format, in the authors' axes.

    Returns positions in this project's axes (x = flow = file column 2, y = gradient = column 3,
    z = vorticity = column 1; see the module docstring), wrapped into [0, L), units of a_1.
    """
    path = Path(path)
    try:
        lines = path.read_text().splitlines()
    except OSError as exc:
        raise PackingError(f"{path}: cannot read: {exc.strerror}") from exc
    if len(lines) < 3 or lines[0].split() != SEED_HEADER.split():
        raise PackingError(f"{path}:1: expected the header line {SEED_HEADER!r}")
    values = lines[1].lstrip("#").split()
    if len(values) != 9:
        raise PackingError(f"{path}:2: expected 9 values (np1 np2 vf lx ly lz vf1 vf2 disp)")
    try:
        np1, np2 = int(values[0]), int(values[1])
        vf, lx, ly, lz = (float(v) for v in values[2:6])
    except ValueError as exc:
        raise PackingError(f"{path}:2: {exc}") from exc
    if not (lx == ly == lz):
        raise PackingError(f"{path}:2: only cubic boxes are supported, got {lx} x {ly} x {lz}")
    rows = []
    for number, line in enumerate(lines[2:], start=3):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        fields = line.split()
        if len(fields) != 4:
            raise PackingError(f"{path}:{number}: expected 'x y z a', got {line!r}")
        try:
            rows.append([float(f) for f in fields])
        except ValueError as exc:
            raise PackingError(f"{path}:{number}: {exc}") from exc
    data = np.asarray(rows)
    if data.shape[0] != np1 + np2:
        raise PackingError(
            f"{path}: header announces {np1} + {np2} particles, file has {data.shape[0]}"
        )
    positions = np.mod(data[:, list(SEED_COLUMN_OF_AXIS)], lx)
    packing = Packing(positions=positions, radii=data[:, 3].copy(), box_length=lx)
    if abs(packing.volume_fraction - vf) > 1e-3 * vf:
        raise PackingError(
            f"{path}: header vf = {vf} but the particles fill {packing.volume_fraction:.6f}"
        )
    return packing


def write_seed_file(packing: Packing, path: str | os.PathLike[str]) -> None:
    """Write ``packing`` in the seed-file format, in the authors' axes (the inverse of the reader).

    Small spheres are those with the least radius. Column 1 holds z (vorticity), column 2 x
    (flow), column 3 y (gradient), so :func:`read_seed_file` returns the positions exactly.
    """
    radii = packing.radii
    small = radii <= radii.min() * (1 + 1e-12)
    box = packing.box_length
    volume = box**3
    vf1 = 4.0 / 3.0 * math.pi * np.sum(radii[small] ** 3) / volume
    vf2 = 4.0 / 3.0 * math.pi * np.sum(radii[~small] ** 3) / volume
    lines = [
        SEED_HEADER,
        f"# {int(small.sum())} {int((~small).sum())} {vf1 + vf2:.17g} {box:.17g} {box:.17g} "
        f"{box:.17g} {vf1:.17g} {vf2:.17g} 0",
    ]
    columns = packing.positions[:, list(SEED_AXIS_OF_COLUMN)]
    lines += [
        f"{c1:.17g} {c2:.17g} {c3:.17g} {a:.17g}"
        for (c1, c2, c3), a in zip(columns, radii, strict=True)
    ]
    from sheared.netcdf import atomic_path

    with atomic_path(path) as tmp:
        tmp.write_text("\n".join(lines) + "\n")
