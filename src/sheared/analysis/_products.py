"""Shared by the fit, Hamaker and phase-diagram products (``sheared fit|hamaker|phase-diagram``).

A fit that the data cannot support (too few points, a non-positive value on a log axis, no
cluster) does not stop the workflow: its value is NaN, its ``<name>_fitted`` flag is 0 and the
attribute ``<name>_note`` says why, so figures omit the line and the claims table reports the
claim as not testable. Nothing is NaN without such a note. :func:`attempt` turns the
:class:`~sheared.analysis.AnalysisError` of a fit into that note.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, TypeVar

import numpy as np
import xarray as xr

from sheared.analysis._common import AnalysisError, variable

T = TypeVar("T")


def attempt(fn: Callable[..., T], *args: Any, **kwargs: Any) -> tuple[T | None, str]:
    """``(result, "")`` or ``(None, reason)`` when the data cannot give the quantity."""
    try:
        return fn(*args, **kwargs), ""
    except AnalysisError as exc:
        return None, str(exc)


def scalar(value: float, units: str, long_name: str) -> xr.DataArray:
    """A 0-d variable with its ``units`` and ``long_name``."""
    return variable(float(value), (), units=units, long_name=long_name)


def flag(ok: bool | Sequence[bool], dims: str | tuple = (), what: str = "") -> xr.DataArray:
    """The ``<name>_fitted`` flag(s): 1 where ``what`` could be fitted, else 0 (int8)."""
    return variable(
        np.asarray(ok, dtype=np.int8), dims, units="1", long_name=f"1 if {what} could be fitted"
    )
