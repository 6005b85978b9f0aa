"""Exception types shared across the package (kept free of heavy imports for the CLI)."""

from __future__ import annotations


class SimulationError(RuntimeError):
    """A run stopped because its numerical health failed (NaN, overlap, neighbour overflow)."""


class PackingError(ValueError):
    """A packing cannot be built or read as requested."""
