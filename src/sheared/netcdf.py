"""Writing netCDF products: schema checks and atomic writes.

Every product must be traceable and never half-written:

* each data variable and coordinate carries ``units`` and ``long_name``;
* attributes are encoded for netCDF (see :mod:`sheared.provenance`);
* the file is written to a temporary name in the destination folder and renamed into place,
  so a killed job never leaves a file that looks complete.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

import xarray as xr

from sheared.provenance import sanitize_attributes


class SchemaError(ValueError):
    """A dataset is missing required metadata."""


def check_metadata(ds: xr.Dataset, *, source: str = "dataset") -> None:
    """Raise :class:`SchemaError` unless every variable has ``units`` and ``long_name``."""
    missing = [
        f"{name} (missing {', '.join(k for k in ('units', 'long_name') if k not in var.attrs)})"
        for name, var in ds.variables.items()
        if not {"units", "long_name"} <= set(var.attrs)
    ]
    if missing:
        raise SchemaError(f"{source}: variables without units/long_name: {'; '.join(missing)}")


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path next to ``path``; rename it onto ``path`` only on success."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".part", dir=target.parent)
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        yield tmp
        # mkstemp creates the file private (0600); give it the usual umask-based mode
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, target)
    finally:
        tmp.unlink(missing_ok=True)


def write_dataset(ds: xr.Dataset, path: str | os.PathLike[str], *, check: bool = True) -> Path:
    """Write ``ds`` to ``path`` atomically as netCDF4, after the metadata check.

    Attributes of the dataset and of each variable are encoded for netCDF first (dicts become
    JSON, booleans ``"true"``/``"false"``, ``None`` ``"null"``).
    """
    if check:
        check_metadata(ds, source=str(path))
    out = ds.copy(deep=False)
    out.attrs = sanitize_attributes(ds.attrs)
    for name in out.variables:
        out[name].attrs = sanitize_attributes(ds[name].attrs)
    with atomic_path(path) as tmp:
        out.to_netcdf(tmp, engine="netcdf4", format="NETCDF4")
    return Path(path)
