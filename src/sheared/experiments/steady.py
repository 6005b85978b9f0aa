"""The steady-shear product: eta_R = eta/eta0 and N1 against the shear rate.

Every steady-shear point, with per-step means of eta_R and the least-squares slope of N1
against the rate through the origin.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import xarray as xr

from sheared.experiments.product_tables import (
    POINT_META,
    SERIES_VARS,
    series_meta,
    stack_table,
)
from sheared.experiments.series import Series, usable_rows

_STEADY_POINT_VARS = {
    "shear_rate": ("s-1", "shear rate"),
    "viscosity": ("Pa s", "steady-shear viscosity eta"),
    "eta_R": ("1", "relative viscosity eta_R = eta/eta0"),
    "shear_stress": ("Pa", "shear stress"),
    "N1": ("Pa", "first normal stress difference N1 (NaN if not exported)"),
    "step_time": ("s", "time since the start of the step"),
    "temperature": ("degC", "measured sample temperature"),
    "source_line": ("1", "line of the data row in its export"),
}


def _steady_series(series: Series) -> dict[str, Any]:
    step = series.step
    rate = step.values("shear_rate")
    assert rate is not None
    stress, visc = step.values("shear_stress"), step.values("viscosity")
    with np.errstate(divide="ignore", invalid="ignore"):
        if visc is None:
            visc = stress / rate
        if stress is None:
            stress = visc * rate
    keep = usable_rows(series, {"shear_rate": rate, "viscosity": visc})
    n = int(keep.sum())

    def pick(variable: str) -> np.ndarray:
        values = step.values(variable)
        return np.full(n, np.nan) if values is None else values[keep]

    rate, visc, stress = rate[keep], visc[keep], stress[keep]
    n1 = pick("first_normal_stress_difference")
    eta_r = visc / series.entry.eta0
    ok = np.isfinite(n1) & np.isfinite(rate)
    if ok.sum() >= 2:
        x, y = rate[ok], n1[ok]
        slope = float(np.dot(x, y) / np.dot(x, x))
        resid = y - slope * x
        slope_err = float(np.sqrt(np.dot(resid, resid) / (ok.sum() - 1) / np.dot(x, x)))
    else:
        slope = slope_err = np.nan
    return {
        "point": {
            "shear_rate": rate,
            "viscosity": visc,
            "eta_R": eta_r,
            "shear_stress": stress,
            "N1": n1,
            "step_time": pick("step_time"),
            "temperature": pick("temperature"),
            "source_line": step.row_lines[keep],
        },
        "eta_R_mean": float(np.nanmean(eta_r)) if n else np.nan,
        "eta_R_std": float(np.nanstd(eta_r, ddof=1)) if n > 1 else np.nan,
        "n1_slope": slope,
        "n1_slope_uncertainty": slope_err,
    }


def steady_dataset(series: Sequence[Series]) -> xr.Dataset:
    """Tidy dataset of every steady-shear point (see module doc), without global attributes."""
    rows, meta = [], []
    for s in (s for s in series if s.protocol == "steady_shear"):
        info = _steady_series(s)
        n = len(info["point"]["shear_rate"])
        rows.append(
            {**info["point"], "series_id": np.full(n, len(meta)), "phi": np.full(n, s.entry.phi)}
        )
        meta.append(
            {
                **series_meta(s, n),
                "series_eta_R_mean": info["eta_R_mean"],
                "series_eta_R_std": info["eta_R_std"],
                "series_n1_slope": info["n1_slope"],
                "series_n1_slope_uncertainty": info["n1_slope_uncertainty"],
            }
        )
    series_vars = {
        **SERIES_VARS,
        "series_eta_R_mean": ("1", "mean relative viscosity of the series"),
        "series_eta_R_std": ("1", "standard deviation of eta_R over the series"),
        "series_n1_slope": ("Pa s", "least-squares slope c of N1 = c * shear rate (through 0)"),
        "series_n1_slope_uncertainty": ("Pa s", "standard error of series_n1_slope"),
    }
    point_meta = {k: POINT_META[k] for k in ("series_id", "phi")}
    return stack_table(rows, meta, _STEADY_POINT_VARS, series_vars, point_meta)
