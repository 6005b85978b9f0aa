"""The tidy table layout shared by the derived products.

Per-series point arrays are stacked along dimension ``point`` and one row of metadata per
series goes along ``series``; every variable carries ``units`` and ``long_name``, and derived
point variables the export columns they come from (``derived_from``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import xarray as xr

from sheared.experiments.series import Series

POINT_META = {
    "series_id": ("1", "index of the point's series (dimension series)"),
    "phi": ("1", "particle volume fraction"),
    "gamma0_nominal": ("1", "nominal strain amplitude gamma0 of the series (NaN if it varies)"),
    "omega_nominal": (
        "rad s-1",
        "nominal angular frequency omega of the series (NaN if it varies)",
    ),
}

SERIES_VARS = {
    "series_phi": ("1", "particle volume fraction phi (manifest)"),
    "series_sample": ("1", "sample name (manifest)"),
    "series_eta0": ("Pa s", "suspending-fluid viscosity eta0 (manifest)"),
    "series_temperature": ("degC", "nominal test temperature (manifest)"),
    "series_particle_radius": ("m", "mean particle radius a (manifest)"),
    "series_synthetic": ("1", "1 for synthetic demonstration data, 0 for measurements"),
    "series_file": ("1", "export file (relative to the manifest)"),
    "series_step": ("1", "step name in the export"),
    "series_protocol": ("1", "oscillation or steady_shear"),
    "series_n_points": ("1", "number of data points of the series"),
}


def series_meta(series: Series, n_points: int) -> dict[str, Any]:
    e = series.entry
    return {
        "series_phi": e.phi,
        "series_sample": e.sample,
        "series_eta0": e.eta0,
        "series_temperature": e.temperature,
        "series_particle_radius": e.particle_radius,
        "series_synthetic": np.int8(e.synthetic),
        "series_file": e.file,
        "series_step": series.step.name,
        "series_protocol": series.protocol,
        "series_n_points": n_points,
    }


def stack_table(
    rows: Sequence[Mapping[str, Any]],
    meta: Sequence[Mapping[str, Any]],
    point_vars: Mapping[str, tuple[str, str]],
    series_vars: Mapping[str, tuple[str, str]],
    point_meta: Mapping[str, tuple[str, str]],
) -> xr.Dataset:
    """Stack per-series point arrays (dimension ``point``) and series metadata (``series``)."""
    data: dict[str, Any] = {}
    for name, (units, long_name) in {**point_meta, **point_vars}.items():
        parts = [np.asarray(r[name]) for r in rows]
        values = np.concatenate(parts) if parts else np.array([], dtype=float)
        if name in ("series_id", "source_line"):
            values = values.astype(np.int64)
        attrs = {"units": units, "long_name": long_name}
        if name in DERIVED_FROM:
            attrs["derived_from"] = DERIVED_FROM[name]
        data[name] = ("point", values, attrs)
    for name, (units, long_name) in series_vars.items():
        values = np.array([m[name] for m in meta])
        if not len(meta):
            values = np.array([], dtype=str if name in _TEXT_SERIES else float)
        data[name] = ("series", values, {"units": units, "long_name": long_name})
    coords = {
        "point": (
            "point",
            np.arange(sum(len(r["source_line"]) for r in rows)),
            index_coord("point"),
        ),
        "series": ("series", np.arange(len(meta)), index_coord("series")),
    }
    return xr.Dataset(data, coords=coords)


#: The export columns (TRIOS names) behind each derived point variable, kept in its attributes.
DERIVED_FROM = {
    "step_time": "'Step time' (or 'Time')",
    "omega": "'Angular frequency' (or 2 pi 'Frequency')",
    "gamma0": "'Oscillation strain'",
    "strain_rate_amplitude": "'Oscillation strain' x 'Angular frequency'",
    "eta_prime": "'Loss modulus' / 'Angular frequency'",
    "eta_double_prime": "'Storage modulus' / 'Angular frequency'",
    "eta_star": "hypot('Storage modulus', 'Loss modulus') / 'Angular frequency'",
    "eta_prime_R": "'Loss modulus' / 'Angular frequency' / manifest eta0",
    "eta_double_prime_R": "'Storage modulus' / 'Angular frequency' / manifest eta0",
    "eta_star_R": "hypot('Storage modulus', 'Loss modulus') / 'Angular frequency' / eta0",
    "shear_rate": "'Shear rate'",
    "viscosity": "'Viscosity' (or 'Stress' / 'Shear rate')",
    "eta_R": "'Viscosity' (or 'Stress' / 'Shear rate') / manifest eta0",
    "shear_stress": "'Stress' (or 'Viscosity' x 'Shear rate')",
    "N1": "'Normal stress difference N1' (aliases 'First normal stress difference', 'N1')",
    "temperature": "'Temperature'",
}

_TEXT_SERIES = {
    "series_sample",
    "series_file",
    "series_step",
    "series_protocol",
    "series_kind",
}


def index_coord(name: str) -> dict[str, str]:
    return {"units": "1", "long_name": f"{name} index"}
