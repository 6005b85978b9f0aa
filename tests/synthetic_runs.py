"""Synthetic run files in the exact layout of ``docs/run_file.md``, for the tests.

These are *not* simulations: the stresses are prescribed sinusoids (or constants), positions
are prescribed random walks, contacts and activity flags are whatever the caller passes. They
let the analysis, the figures and the workflow be checked against known answers. Every file
carries the provenance attributes of :func:`sheared.provenance.global_attributes`, with
``"synthetic": true`` in its config.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from sheared.analysis._common import AXES, COMPONENTS, CONTRIBUTIONS
from sheared.dimensionless import SR_DEFINITIONS, hamaker_from_sr
from sheared.netcdf import write_dataset
from sheared.provenance import global_attributes

#: Default eta' per contribution (stk = 1 + 2.5 phi at phi = 0.4) and eta'' (elastic part).
DEFAULT_ETA_PRIME = {"stk": 2.0, "lub": 3.0, "ctt": 0.5, "vdw": 0.01}
DEFAULT_ETA_DOUBLE_PRIME = {"stk": 0.0, "lub": 0.03, "ctt": 0.02, "vdw": -0.005}
#: Default time-independent normal stresses per contribution (xx, yy, zz), mu*gdot_ref.
DEFAULT_NORMAL = {
    "stk": (0.0, 0.0, 0.0),
    "lub": (-0.5, -1.0, -0.8),
    "ctt": (-0.2, -0.4, -0.3),
    "vdw": (0.01, 0.02, 0.01),
}


def _meta(units: str, long_name: str) -> dict[str, str]:
    return {"units": units, "long_name": long_name}


def box_length_for(phi: float, n_particles: int, radii: np.ndarray) -> float:
    """Cubic box edge (a_1) holding spheres of ``radii`` at volume fraction ``phi``."""
    return float((np.sum(4.0 / 3.0 * np.pi * radii**3) / phi) ** (1.0 / 3.0))


def bidisperse_radii(n_particles: int, size_ratio: float = 1.4) -> np.ndarray:
    """Radii of an equal-volume bidisperse mixture (small spheres first), in a_1."""
    n_small = round(n_particles * size_ratio**3 / (1.0 + size_ratio**3))
    return np.concatenate([np.ones(n_small), np.full(n_particles - n_small, size_ratio)])


def random_walk(
    n_frames: int,
    n_particles: int,
    box_length: float,
    step_variance: Sequence[float] | float,
    *,
    rng: np.random.Generator,
    start: np.ndarray | None = None,
) -> np.ndarray:
    """Positions ``(frame, particle, xyz)`` of independent Gaussian random walkers, wrapped.

    ``step_variance`` is the variance of one frame-to-frame step per direction (a_1^2); a
    walker with diffusivity ``D_i`` (in a_1^2 per unit strain, the paper's definition) over a
    period of accumulated strain ``4 gamma0`` has ``step_variance = 2 D_i 4 gamma0``.
    """
    var = np.broadcast_to(np.asarray(step_variance, dtype=float), (3,))
    if start is None:
        start = rng.uniform(0.0, box_length, size=(n_particles, 3))
    steps = rng.normal(size=(n_frames - 1, n_particles, 3)) * np.sqrt(var)
    path = np.concatenate([start[None], start[None] + np.cumsum(steps, axis=0)])
    return np.mod(path, box_length)


def _provenance(config: Mapping[str, Any], run_attrs: Mapping[str, Any]) -> dict[str, Any]:
    attrs = global_attributes(
        config,
        f"synthetic {config['protocol']} run (test data, not a simulation)",
        action="tests/synthetic_runs.py",
    )
    attrs.update(run_attrs)
    return attrs


def oscillatory_run(
    *,
    gamma0: float = 0.05,
    n_periods: int = 20,
    samples_per_period: int = 64,
    include_t0: bool = True,
    eta_prime: Mapping[str, float] | None = None,
    eta_double_prime: Mapping[str, float] | None = None,
    normal: Mapping[str, Sequence[float]] | None = None,
    third_harmonic: float = 0.0,
    noise: float = 0.0,
    transient_amplitude: float = 0.0,
    transient_periods: float = 2.0,
    phi: float = 0.4,
    n_particles: int = 40,
    radius: np.ndarray | None = None,
    box_length: float | None = None,
    positions: np.ndarray | None = None,
    active: np.ndarray | None = None,
    contacts: Sequence[tuple[int, int, int]] | None = None,
    stroboscopic: bool = True,
    Sr: float = 100.0,
    eps2: float = 1e-5,
    seed: int = 0,
    label: str = "synthetic",
) -> xr.Dataset:
    """An oscillatory run with prescribed stresses and stroboscopic data.

    Stress of contribution ``c`` (code units, ``gamma0 omega = 1``, ``omega = 1/gamma0``)::

        Sigma_xy,c(t) = gamma0 omega [eta'_c(t) cos(omega t) + eta''_c sin(omega t)]
                        + third_harmonic cos(3 omega t) + noise N(0, 1)
        eta'_c(t) = eta'_c (1 + transient_amplitude exp(-t / (transient_periods T)))

    so the answer of the projection is ``eta'_c``, ``eta''_c`` (after the transient). The
    normal components are constants from ``normal`` and ``xz = yz = 0``.

    Parameters
    ----------
    positions:
        ``(n_periods + 1, N, 3)`` stroboscopic positions; default: spheres at rest at random
        places.
    active:
        ``(n_periods, N)`` 0/1 flags; default: from ``contacts`` (a particle is active in
        period ``k`` when it is in a contact at frame ``k``), else zeros.
    contacts:
        ``(frame, i, j)`` triples written as ``contact_frame``, ``contact_i``, ``contact_j``.
    """
    rng = np.random.default_rng(seed)
    eta_p = {**DEFAULT_ETA_PRIME, **(eta_prime or {})}
    eta_pp = {**DEFAULT_ETA_DOUBLE_PRIME, **(eta_double_prime or {})}
    normals = {**DEFAULT_NORMAL, **(normal or {})}
    omega = 1.0 / gamma0
    period = 2.0 * np.pi / omega
    m = samples_per_period
    j0 = 0 if include_t0 else 1
    time = np.arange(j0, n_periods * m + 1) * (period / m)
    ns = time.size
    stress = np.zeros((ns, len(CONTRIBUTIONS), len(COMPONENTS)))
    decay = 1.0 + transient_amplitude * np.exp(-time / (transient_periods * period))
    for ci, c in enumerate(CONTRIBUTIONS):
        sxy = (
            gamma0
            * omega
            * (eta_p[c] * decay * np.cos(omega * time) + eta_pp[c] * np.sin(omega * time))
        )
        sxy = sxy + third_harmonic * np.cos(3.0 * omega * time)
        if noise:
            sxy = sxy + noise * rng.normal(size=ns)
        stress[:, ci, 3] = sxy
        stress[:, ci, :3] = np.asarray(normals[c], dtype=float)
    strain = gamma0 * np.sin(omega * time)
    strain_total = 4.0 * gamma0 * time / period  # exact at quarter periods; fine for tests
    radii = bidisperse_radii(n_particles) if radius is None else np.asarray(radius, float)
    n = radii.size
    box = box_length_for(phi, n, radii) if box_length is None else float(box_length)
    n_frames = n_periods + 1
    data: dict[str, Any] = {
        "strain_total": ("sample", strain_total, _meta("1", "accumulated strain int |gdot| dt")),
        "gamma_dot": ("sample", np.cos(omega * time), _meta("1", "imposed rate gdot/gdot_ref")),
        "stress": (
            ("sample", "contribution", "component"),
            stress,
            _meta("mu*gdot_ref", "particle + solvent stress per contribution"),
        ),
        "dt": ("sample", np.full(ns, 2e-4), _meta("1/gdot_ref", "time step in use")),
        "max_overlap": ("sample", np.zeros(ns), _meta("a_1", "largest overlap since last sample")),
        "max_tangential_stretch": (
            "sample",
            np.zeros(ns),
            _meta("a_1", "largest tangential stretch since last sample"),
        ),
        "min_gap": ("sample", np.full(ns, 0.01), _meta("a_1", "smallest gap since last sample")),
        "n_contacts": ("sample", np.zeros(ns, np.int32), _meta("1", "pairs with h < 0")),
        "n_large_overlaps": (
            "sample",
            np.zeros(ns, np.int32),
            _meta("1", "pair-steps with -h > 0.05 a_1 since last sample"),
        ),
        "radius": ("particle", radii, _meta("a_1", "sphere radius a_i")),
    }
    coords: dict[str, Any] = {
        "time": ("sample", time, _meta("1/gdot_ref", "sampling instant")),
        "strain": ("sample", strain, _meta("1", "box strain gamma(t)")),
        "contribution": ("contribution", list(CONTRIBUTIONS), _meta("1", "stress contribution")),
        "component": ("component", list(COMPONENTS), _meta("1", "stress tensor component")),
        "xyz": ("xyz", list(AXES), _meta("1", "direction")),
    }
    if positions is None:
        positions = np.broadcast_to(rng.uniform(0.0, box, size=(n, 3)), (n_frames, n, 3))
    positions = np.asarray(positions, dtype=float)
    if stroboscopic:
        coords["frame_time"] = ("frame", np.arange(n_frames) * period, _meta("1/gdot_ref", "t"))
        data["frame_strain_total"] = (
            "frame",
            4.0 * gamma0 * np.arange(n_frames),
            _meta("1", "accumulated strain at the frame"),
        )
        data["positions"] = (
            ("frame", "particle", "xyz"),
            positions,
            _meta("a_1", "positions wrapped into [0, L)"),
        )
        triples = np.asarray(contacts if contacts else np.zeros((0, 3)), dtype=np.int32)
        triples = triples.reshape(-1, 3)
        if active is None:
            active = np.zeros((n_periods, n), dtype=np.int8)
            for f, i, j in triples:
                if f >= 1:
                    active[f - 1, [i, j]] = 1
        data["active"] = (
            ("period", "particle"),
            np.asarray(active, dtype=np.int8),
            _meta("1", "1 if the particle had a contact during the period"),
        )
        lo, hi = np.minimum(triples[:, 1], triples[:, 2]), np.maximum(triples[:, 1], triples[:, 2])
        data["contact_frame"] = ("contact", triples[:, 0], _meta("1", "frame of the pair"))
        data["contact_i"] = ("contact", lo, _meta("1", "first particle (i < j)"))
        data["contact_j"] = ("contact", hi, _meta("1", "second particle (i < j)"))
    data["final_position"] = (("particle", "xyz"), positions[-1], _meta("a_1", "final position"))
    data["final_velocity"] = (
        ("particle", "xyz"),
        np.zeros((n, 3)),
        _meta("a_1*gdot_ref", "final velocity"),
    )
    data["final_spin"] = (("particle", "xyz"), np.zeros((n, 3)), _meta("gdot_ref", "final spin"))
    data["final_contact_i"] = ("final_contact", np.array([0], np.int32), _meta("1", "pair i"))
    data["final_contact_j"] = ("final_contact", np.array([1], np.int32), _meta("1", "pair j"))
    data["final_stretch"] = (
        ("final_contact", "xyz"),
        np.zeros((1, 3)),
        _meta("a_1", "tangential stretch"),
    )
    config = {
        "synthetic": True,
        "label": label,
        "protocol": "oscillatory",
        "phi": phi,
        "gamma0": gamma0,
        "Sr": Sr,
        "N": n,
        "n_periods": n_periods,
        "seed": seed,
    }
    run_attrs = _run_attrs(
        "oscillatory", phi, n, box, Sr, eps2, seed, gamma0=gamma0, omega=omega, period=period
    )
    return xr.Dataset(data, coords=coords, attrs=_provenance(config, run_attrs))


def _run_attrs(
    protocol: str,
    phi: float,
    n: int,
    box: float,
    sr: float,
    eps2: float,
    seed: int,
    **extra: float,
) -> dict[str, Any]:
    return {
        "run_file_version": 1,
        "protocol": protocol,
        "phi": float(phi),
        "N": int(n),
        "box_length": float(box),
        "Sr": float(sr),
        "Sr_definition": SR_DEFINITIONS[protocol],
        "hamaker": hamaker_from_sr(float(sr), protocol, float(eps2)),
        "k_n": 1e4,
        "k_t": 1e4 * 2.0 / 7.0,
        "mu_c": 0.5,
        "h_inner": 1e-3,
        "h_outer": 0.2,
        "eps2": float(eps2),
        "integrator": "synthetic",
        "seed": int(seed),
        "wall_time_s": 0.0,
        "n_steps": 0,
        "completed": "true",
        **{k: float(v) for k, v in extra.items()},
    }


def steady_run(
    *,
    strain: float = 5.0,
    samples_per_strain: int = 40,
    eta: Mapping[str, float] | None = None,
    normal: Mapping[str, Sequence[float]] | None = None,
    noise: float = 0.0,
    transient_amplitude: float = 0.0,
    transient_strain: float = 0.3,
    phi: float = 0.4,
    n_particles: int = 40,
    Sr: float = 100.0,
    eps2: float = 1e-5,
    seed: int = 0,
    label: str = "synthetic",
) -> xr.Dataset:
    """A steady-shear run with constant stresses (plus an optional start-up overshoot).

    ``Sigma_xy,c = eta_c (1 + transient_amplitude exp(-t/transient_strain)) + noise``;
    normal components from ``normal``. No stroboscopic data.
    """
    rng = np.random.default_rng(seed)
    etas = {**DEFAULT_ETA_PRIME, **(eta or {})}
    normals = {**DEFAULT_NORMAL, **(normal or {})}
    time = np.arange(0, round(strain * samples_per_strain) + 1) / samples_per_strain
    ns = time.size
    stress = np.zeros((ns, len(CONTRIBUTIONS), len(COMPONENTS)))
    decay = 1.0 + transient_amplitude * np.exp(-time / transient_strain)
    for ci, c in enumerate(CONTRIBUTIONS):
        stress[:, ci, 3] = etas[c] * decay + (noise * rng.normal(size=ns) if noise else 0.0)
        stress[:, ci, :3] = np.asarray(normals[c], dtype=float) + (
            noise * rng.normal(size=(ns, 3)) if noise else 0.0
        )
    radii = bidisperse_radii(n_particles)
    box = box_length_for(phi, radii.size, radii)
    data = {
        "strain_total": ("sample", time, _meta("1", "accumulated strain")),
        "gamma_dot": ("sample", np.ones(ns), _meta("1", "imposed rate gdot/gdot_ref")),
        "stress": (
            ("sample", "contribution", "component"),
            stress,
            _meta("mu*gdot_ref", "particle + solvent stress per contribution"),
        ),
        "radius": ("particle", radii, _meta("a_1", "sphere radius a_i")),
    }
    coords = {
        "time": ("sample", time, _meta("1/gdot_ref", "sampling instant")),
        "strain": ("sample", time, _meta("1", "box strain gamma(t)")),
        "contribution": ("contribution", list(CONTRIBUTIONS), _meta("1", "stress contribution")),
        "component": ("component", list(COMPONENTS), _meta("1", "stress tensor component")),
    }
    config = {
        "synthetic": True,
        "label": label,
        "protocol": "steady",
        "phi": phi,
        "Sr": Sr,
        "strain": strain,
        "seed": seed,
    }
    run_attrs = _run_attrs("steady", phi, radii.size, box, Sr, eps2, seed)
    return xr.Dataset(data, coords=coords, attrs=_provenance(config, run_attrs))


def write_run(ds: xr.Dataset, path: str | os.PathLike[str]) -> Path:
    """Write a synthetic run with :func:`sheared.netcdf.write_dataset` (metadata checked)."""
    return write_dataset(ds, path)
