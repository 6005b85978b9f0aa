"""Checkpoints of a run: the whole mutable state and the recorded series in one ``.npz``.

A checkpoint belongs to one run config (its sha256 is stored and checked on loading), is
written atomically, and restores the arrays in place so that the kernels' state tuples, which
hold those arrays, stay valid. ``state`` and ``rec`` are the driver's ``State`` and
``Recorder`` (simulation.py): objects whose ``ARRAYS`` / ``SERIES`` name their arrays.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from sheared.config import ConfigError
from sheared.netcdf import atomic_path


def checkpoint_path(out_path: str | os.PathLike[str]) -> Path:
    """Where the checkpoint of a run writing ``out_path`` lives."""
    out = Path(out_path)
    return out.with_name(out.name + ".checkpoint.npz")


def save_checkpoint(
    path: Path,
    sha: str,
    k: int,
    state: Any,
    rec: Any,
    wall: float,
    extra: Mapping[str, np.ndarray] | None = None,
) -> None:
    """Write the whole state and the recorded series after sample ``k`` (atomically).

    ``extra``: further named arrays (the period-skipping controller's state, envelope.py),
    stored with the prefix ``extra_`` and given back by :func:`load_checkpoint`."""
    arrays: dict[str, Any] = {f"state_{name}": getattr(state, name) for name in state.ARRAYS}
    arrays |= {f"extra_{name}": value for name, value in (extra or {}).items()}
    arrays |= {f"rec_{name}": getattr(rec, name) for name in rec.SERIES}
    if rec.stroboscopic:
        arrays["rec_positions"] = rec.positions
        arrays["rec_frame_shift"] = rec.frame_shift
        arrays["rec_active"] = rec.active
        arrays["rec_closest_gap"] = rec.closest_gap
        frames = rec.contact_frame or [np.zeros(0, dtype=np.int64)]
        pairs = rec.contact_pairs or [np.zeros((0, 2), dtype=np.int64)]
        arrays["rec_contact_frame"] = np.concatenate(frames)
        arrays["rec_contact_pairs"] = np.concatenate(pairs)
    arrays["meta_sample"] = np.array(k)
    arrays["meta_wall"] = np.array(wall)
    arrays["meta_sha"] = np.array(sha)
    with atomic_path(path) as tmp, open(tmp, "wb") as handle:
        np.savez(handle, **arrays)


def load_checkpoint(
    path: Path, sha: str, state: Any, rec: Any, extra: dict[str, np.ndarray] | None = None
) -> tuple[int, float]:
    """Restore ``state`` and ``rec`` in place; returns (last sample, wall time so far).

    ``extra``, when given, is filled with the arrays saved as ``extra`` (prefix removed)."""
    with np.load(path) as data:
        if str(data["meta_sha"]) != sha:
            raise ConfigError(
                f"{path}: checkpoint belongs to a different run config "
                f"(sha256 {str(data['meta_sha'])[:12]}..., this config {sha[:12]}...); "
                "delete it to start afresh"
            )
        expected = [f"state_{name}" for name in state.ARRAYS]
        expected += [f"rec_{name}" for name in rec.SERIES]
        if rec.stroboscopic:
            expected += ["rec_positions", "rec_active", "rec_closest_gap"]
        missing = [key for key in expected if key not in data.files]
        if missing:
            raise ConfigError(
                f"{path}: checkpoint written by an older version of sheared lacks "
                f"{', '.join(missing)}; delete it to start afresh"
            )
        for name in state.ARRAYS:
            getattr(state, name)[...] = data[f"state_{name}"]
        for name in rec.SERIES:
            getattr(rec, name)[...] = data[f"rec_{name}"]
        if rec.stroboscopic:
            rec.positions[...] = data["rec_positions"]
            rec.frame_shift[...] = data["rec_frame_shift"]
            rec.active[...] = data["rec_active"]
            rec.closest_gap[...] = data["rec_closest_gap"]
            rec.contact_frame = [data["rec_contact_frame"]]
            rec.contact_pairs = [data["rec_contact_pairs"]]
        if extra is not None:
            extra.update(
                {
                    key[len("extra_") :]: np.array(data[key])
                    for key in data.files
                    if key.startswith("extra_")
                }
            )
        return int(data["meta_sample"]), float(data["meta_wall"])
