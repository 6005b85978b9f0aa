"""Shared plumbing of the analysis: errors, reading run files, attributes and provenance.

Every analysis function takes a *run* (an :class:`xarray.Dataset` in the layout of
``docs/run_file.md``, or a path to such a netCDF file) and returns xarray objects whose
variables all carry ``units`` and ``long_name``. xarray drops attributes under arithmetic, so
results are built with :func:`variable`, which attaches them explicitly.

Provenance (issue item 10): every product carries the global attribute ``source_runs``, a JSON
list of ``{"path": ..., "config_sha256": ...}`` records, one per run file it was derived from.
Products made from other products take the union of their sources (:func:`merge_sources`).
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from sheared.labels import COMPONENTS, CONTRIBUTIONS

#: What the functions accept as a run: an open dataset or the path of a run file.
RunLike = xr.Dataset | str | os.PathLike[str]

#: Name of the provenance attribute on every derived product.
SOURCE_RUNS_ATTR = "source_runs"

#: Stress contributions in the order of the run file (defined with the kernels' stress
#: accumulator), plus their sum.
CONTRIBUTIONS_WITH_TOTAL = (*CONTRIBUTIONS, "total")
AXES = ("x", "y", "z")


class AnalysisError(ValueError):
    """A run (or a table of results) cannot give the quantity asked for.

    The message names the run file and what was missing or inadequate, so that a bad input
    stops the pipeline with an explanation rather than putting a NaN into a figure.
    """


# --------------------------------------------------------------------------------------------
# Runs
# --------------------------------------------------------------------------------------------


def open_run(run: RunLike) -> xr.Dataset:
    """Return the run as an in-memory dataset (a path is read with ``xarray.load_dataset``).

    The file name is kept in ``encoding["source"]`` (xarray's own convention), which
    :func:`run_source` reads for provenance.
    """
    if isinstance(run, xr.Dataset):
        return run
    path = Path(run)
    if not path.is_file():
        raise AnalysisError(f"{path}: run file not found")
    try:
        ds = xr.load_dataset(path)
    except (OSError, ValueError) as exc:
        raise AnalysisError(f"{path}: cannot read as netCDF: {exc}") from exc
    ds.encoding["source"] = str(path)
    return ds


def run_source(ds: xr.Dataset) -> str:
    """The file a run was read from, or a stand-in naming an in-memory run."""
    source = ds.encoding.get("source")
    if source:
        return str(source)
    title = ds.attrs.get("title")
    return f"<in-memory run: {title}>" if title else "<in-memory run>"


def run_record(ds: xr.Dataset) -> dict[str, str]:
    """The provenance record ``{"path", "config_sha256"}`` of one run."""
    return {
        "path": run_source(ds),
        "config_sha256": str(ds.attrs.get("config_sha256", "unknown")),
    }


def require(ds: xr.Dataset, names: Iterable[str], what: str) -> None:
    """Raise :class:`AnalysisError` unless every variable in ``names`` is in the run.

    ``what`` says what they are needed for (e.g. ``"a diffusivity"``).
    """
    missing = [name for name in names if name not in ds.variables]
    if missing:
        hint = ""
        if any(n in ("positions", "active", "contact_frame", "frame_time") for n in missing):
            hint = " (stroboscopic data are written only with record.stroboscopic: true)"
        raise AnalysisError(
            f"{run_source(ds)}: cannot compute {what}: missing variable(s) "
            f"{', '.join(missing)}{hint}"
        )


def extrapolated_periods(ds: xr.Dataset, n_periods: int) -> np.ndarray:
    """Boolean (n_periods,): True for periods that period skipping extrapolated instead of
    simulating (run-file variable ``period_extrapolated``; all False in files without it).

    Such periods have NaN stresses and frames; every estimator uses only the others."""
    if "period_extrapolated" not in ds.variables:
        return np.zeros(n_periods, dtype=bool)
    flags = np.asarray(ds["period_extrapolated"].values).astype(bool)
    if flags.size < n_periods:
        raise AnalysisError(
            f"{run_source(ds)}: period_extrapolated has {flags.size} periods, "
            f"the stress series {n_periods}"
        )
    return flags[:n_periods]


def run_attr(ds: xr.Dataset, name: str, what: str) -> Any:
    """A global attribute of the run, or :class:`AnalysisError` naming it."""
    if name not in ds.attrs:
        raise AnalysisError(f"{run_source(ds)}: cannot compute {what}: missing attribute {name!r}")
    return ds.attrs[name]


def run_float(ds: xr.Dataset, name: str, what: str) -> float:
    """A numeric global attribute as a finite float."""
    value = run_attr(ds, name, what)
    try:
        out = float(value)
    except (TypeError, ValueError) as exc:
        raise AnalysisError(
            f"{run_source(ds)}: attribute {name!r} = {value!r} is not a number"
        ) from exc
    if not np.isfinite(out):
        raise AnalysisError(f"{run_source(ds)}: attribute {name!r} = {value!r} is not finite")
    return out


def protocol(ds: xr.Dataset) -> str:
    """``"oscillatory"`` or ``"steady"`` (the run's ``protocol`` attribute)."""
    value = str(run_attr(ds, "protocol", "the shear protocol"))
    if value not in ("oscillatory", "steady"):
        raise AnalysisError(f"{run_source(ds)}: unknown protocol {value!r}")
    return value


def require_protocol(ds: xr.Dataset, expected: str, what: str) -> None:
    """Raise unless the run used the ``expected`` protocol."""
    found = protocol(ds)
    if found != expected:
        raise AnalysisError(f"{run_source(ds)}: {what} needs a {expected} run, this one is {found}")


def stress_array(ds: xr.Dataset) -> xr.DataArray:
    """The ``stress`` variable with labelled ``contribution`` and ``component`` coordinates.

    If the engine wrote the dimensions without coordinate labels, the order of
    ``docs/run_file.md`` is assumed.
    """
    require(ds, ["stress"], "stresses")
    stress = ds["stress"]
    if stress.dims != ("sample", "contribution", "component"):
        raise AnalysisError(
            f"{run_source(ds)}: stress has dims {stress.dims}, "
            "expected ('sample', 'contribution', 'component')"
        )
    coords = {}
    if "contribution" not in stress.coords:
        coords["contribution"] = list(CONTRIBUTIONS)[: stress.sizes["contribution"]]
    if "component" not in stress.coords:
        coords["component"] = list(COMPONENTS)[: stress.sizes["component"]]
    if coords:
        stress = stress.assign_coords(coords)
    labels = [str(c) for c in stress["contribution"].values]
    if labels != list(CONTRIBUTIONS):
        raise AnalysisError(
            f"{run_source(ds)}: stress contributions {labels}, expected {list(CONTRIBUTIONS)}"
        )
    return stress


# --------------------------------------------------------------------------------------------
# Building results
# --------------------------------------------------------------------------------------------


def variable(
    values: Any,
    dims: str | Sequence[str] = (),
    *,
    units: str,
    long_name: str,
    coords: Mapping[str, Any] | None = None,
    **attrs: Any,
) -> xr.DataArray:
    """A DataArray with its ``units`` and ``long_name`` (and further attributes) attached."""
    if isinstance(values, xr.DataArray):
        out = values.copy()
        if coords:
            out = out.assign_coords(coords)
    else:
        out = xr.DataArray(values, dims=(dims,) if isinstance(dims, str) else tuple(dims))
        if coords:
            out = out.assign_coords(coords)
    out.attrs = {"units": units, "long_name": long_name, **attrs}
    return out


def coordinate(values: Any, dim: str, *, units: str, long_name: str) -> xr.DataArray:
    """A 1-D coordinate variable with metadata."""
    return xr.DataArray(
        np.asarray(values), dims=(dim,), attrs={"units": units, "long_name": long_name}
    )


def label_coords(ds: xr.Dataset) -> xr.Dataset:
    """Give the string coordinates used by the analysis their metadata."""
    meta = {
        "contribution": ("1", "stress contribution (stk, lub, ctt, vdw and their total)"),
        "component": ("1", "component of the symmetric stress tensor"),
        "xyz": ("1", "direction: x flow, y velocity gradient, z vorticity"),
        "quantity": ("1", "quantity fitted"),
    }
    for name, (units, long_name) in meta.items():
        if name in ds.coords and "units" not in ds[name].attrs:
            ds[name].attrs.update(units=units, long_name=long_name)
    return ds


# --------------------------------------------------------------------------------------------
# Provenance
# --------------------------------------------------------------------------------------------


def _records(obj: Any) -> list[dict[str, str]]:
    """Source records of a run, a product, or a list of either."""
    if isinstance(obj, xr.Dataset | xr.DataArray):
        text = obj.attrs.get(SOURCE_RUNS_ATTR)
        if text is not None:
            return list(json.loads(text)) if isinstance(text, str) else list(text)
        if isinstance(obj, xr.Dataset) and (
            "run_file_version" in obj.attrs or "config_sha256" in obj.attrs
        ):
            return [run_record(obj)]
        return []
    if isinstance(obj, Mapping):
        return [dict(obj)]
    if isinstance(obj, Sequence) and not isinstance(obj, str | bytes):
        out: list[dict[str, str]] = []
        for item in obj:
            out.extend(_records(item))
        return out
    return []


def merge_sources(*objs: Any) -> str:
    """The JSON ``source_runs`` list of all inputs, in first-seen order, without duplicates."""
    seen: set[tuple[str, str]] = set()
    merged: list[dict[str, str]] = []
    for obj in objs:
        for rec in _records(obj):
            key = (str(rec.get("path")), str(rec.get("config_sha256")))
            if key not in seen:
                seen.add(key)
                merged.append({"path": key[0], "config_sha256": key[1]})
    return json.dumps(merged, separators=(",", ":"))


def source_runs(obj: xr.Dataset | xr.DataArray) -> list[dict[str, str]]:
    """Decode the ``source_runs`` attribute of a product (or the record of a run)."""
    return _records(obj)


def finish(ds: xr.Dataset, *sources: Any, **attrs: Any) -> xr.Dataset:
    """Attach provenance and descriptive attributes to a product and check its metadata."""
    ds = label_coords(ds)
    ds.attrs.update({k: v for k, v in attrs.items() if v is not None})
    ds.attrs[SOURCE_RUNS_ATTR] = merge_sources(*sources)
    missing = [
        str(name)
        for name, var in ds.variables.items()
        if not {"units", "long_name"} <= set(var.attrs)
    ]
    if missing:
        # A programming error in this package, not bad input: fail loudly in tests.
        raise AssertionError(f"analysis product variables without units/long_name: {missing}")
    return ds
