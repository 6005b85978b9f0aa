"""The master curve: the steady-state |eta*|_R of every oscillatory time sweep against gamma0 omega.

One row per time sweep: the steady-state |eta*|_R, eta'_R and eta''_R (with uncertainties)
against the peak strain rate gamma0*omega, by the last-cycles rule (also stored in the
product's attributes):

* Steady state (master curve): the points in the last ``last_fraction`` of the series'
  accumulated strain (gamma_tot >= (1 - last_fraction) * max gamma_tot), at least
  ``min_points`` of them (the last ``min_points`` points otherwise). Value: their mean.
  Uncertainty: sqrt(s^2/n + (|b| w / 2)^2), with s the standard deviation of the window's
  points, n their number, b the least-squares slope of the quantity against gamma_tot in the
  window and w the window's gamma_tot span: the statistical error of the mean combined with
  half the change the residual drift makes across the window.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import xarray as xr

from sheared.experiments import DEFAULT_LAST_FRACTION, DEFAULT_MIN_POINTS
from sheared.experiments.oscillatory import CYCLE_RULE, TIME_SWEEP_RULE
from sheared.experiments.product_tables import index_coord


def steady_state_rule(last_fraction: float, min_points: int) -> str:
    """Text of the last-cycles rule, for the attributes of the master curve."""
    return (
        f"mean over the points with gamma_tot >= (1 - {last_fraction:g}) * max(gamma_tot) of "
        f"each time sweep (the last {last_fraction:.0%} of its accumulated strain, i.e. of its "
        f"cycles), at least the last {min_points} points"
    )


UNCERTAINTY_RULE = (
    "sqrt(s^2/n + (|b| w/2)^2): s standard deviation and n number of the window's points, b "
    "least-squares slope against gamma_tot in the window, w the window's gamma_tot span "
    "(statistical error of the mean and half the residual drift across the window)"
)


def window_estimate(
    gamma_tot: np.ndarray, values: np.ndarray, last_fraction: float, min_points: int
) -> dict[str, float]:
    """Steady-state estimate of ``values`` by the last-cycles rule (module doc).

    Returns mean, uncertainty, relative drift across the window, number of window points and
    the window's gamma_tot bounds. Non-finite values are ignored.
    """
    ok = np.isfinite(gamma_tot) & np.isfinite(values)
    g, v = gamma_tot[ok], values[ok]
    order = np.argsort(g, kind="stable")
    g, v = g[order], v[order]
    nan = float("nan")
    if len(g) == 0:
        return {"mean": nan, "uncertainty": nan, "drift": nan, "n": 0, "start": nan, "end": nan}
    inside = g >= (1.0 - last_fraction) * g[-1]
    if inside.sum() < min_points:
        inside = np.zeros(len(g), dtype=bool)
        inside[-min_points:] = True
    gw, vw = g[inside], v[inside]
    n = len(vw)
    mean = float(np.mean(vw))
    if n >= 2:
        sem2 = float(np.var(vw, ddof=1)) / n
        span = float(gw[-1] - gw[0])
        slope = float(np.polyfit(gw, vw, 1)[0]) if n >= 3 and span > 0 else 0.0
        uncertainty = float(np.sqrt(sem2 + (abs(slope) * span / 2.0) ** 2))
        drift = slope * span / mean if mean else nan
    else:
        uncertainty, drift = nan, nan
    return {
        "mean": mean,
        "uncertainty": uncertainty,
        "drift": float(drift),
        "n": n,
        "start": float(gw[0]),
        "end": float(gw[-1]),
    }


def master_curve_dataset(
    oscillatory: xr.Dataset,
    *,
    last_fraction: float = DEFAULT_LAST_FRACTION,
    min_points: int = DEFAULT_MIN_POINTS,
) -> xr.Dataset:
    """Steady-state eta*_R (and eta'_R, eta''_R) of every time sweep against gamma0 omega.

    Rows are sorted by phi, then gamma0 omega, then gamma0.
    """
    if not 0.0 < last_fraction <= 1.0:
        raise ValueError(f"last_fraction must be in (0, 1], got {last_fraction}")
    if min_points < 1:
        raise ValueError(f"min_points must be >= 1, got {min_points}")
    kinds = oscillatory["series_kind"].values
    ids = [int(i) for i in oscillatory["series"].values if kinds[i] == "time_sweep"]
    ids.sort(
        key=lambda i: (
            float(oscillatory["series_phi"][i]),
            float(oscillatory["series_rate"][i]),
            float(oscillatory["series_gamma0"][i]),
        )
    )
    sid = oscillatory["series_id"].values
    g_all = oscillatory["gamma_tot"].values
    cols: dict[str, list[Any]] = {}
    for i in ids:
        sel = sid == i
        row: dict[str, Any] = {
            "phi": float(oscillatory["series_phi"][i]),
            "gamma0": float(oscillatory["series_gamma0"][i]),
            "omega": float(oscillatory["series_omega"][i]),
            "rate": float(oscillatory["series_rate"][i]),
            "source_series": i,
        }
        for q in ("eta_star_R", "eta_prime_R", "eta_double_prime_R"):
            est = window_estimate(g_all[sel], oscillatory[q].values[sel], last_fraction, min_points)
            row[q] = est["mean"]
            row[f"{q}_uncertainty"] = est["uncertainty"]
            if q == "eta_star_R":
                row["relative_drift"] = est["drift"]
                row["n_window"] = est["n"]
                row["window_start"] = est["start"]
                row["window_end"] = est["end"]
                row["gamma_tot_max"] = float(np.nanmax(g_all[sel])) if sel.any() else np.nan
        for name in _MASTER_COPY:
            row[name] = oscillatory[f"series_{name}"].values[i]
        for key, value in row.items():
            cols.setdefault(key, []).append(value)
    data = {}
    for name, (units, long_name) in _MASTER_VARS.items():
        values = cols.get(name, [])
        if not values:
            values = np.array([], dtype=str if name in _MASTER_TEXT else float)
        data[name] = ("series", np.asarray(values), {"units": units, "long_name": long_name})
    ds = xr.Dataset(data, coords={"series": ("series", np.arange(len(ids)), index_coord("series"))})
    ds = ds.set_coords(["phi", "gamma0", "omega", "rate"])
    ds.attrs.update(
        {
            "steady_state_rule": steady_state_rule(last_fraction, min_points),
            "uncertainty_rule": UNCERTAINTY_RULE,
            "last_fraction": float(last_fraction),
            "min_points": int(min_points),
            "cycle_rule": CYCLE_RULE,
            "time_sweep_rule": TIME_SWEEP_RULE,
        }
    )
    return ds


_MASTER_COPY = ("sample", "eta0", "temperature", "particle_radius", "synthetic", "file", "step")
_MASTER_TEXT = {"sample", "file", "step"}
_MASTER_VARS = {
    "phi": ("1", "particle volume fraction phi"),
    "gamma0": ("1", "nominal strain amplitude gamma0"),
    "omega": ("rad s-1", "nominal angular frequency omega"),
    "rate": ("s-1", "peak strain rate gamma0 omega"),
    "eta_star_R": ("1", "steady-state relative complex viscosity |eta*|_R"),
    "eta_star_R_uncertainty": ("1", "uncertainty of eta_star_R (uncertainty_rule)"),
    "eta_prime_R": ("1", "steady-state relative dynamic viscosity eta'_R"),
    "eta_prime_R_uncertainty": ("1", "uncertainty of eta_prime_R (uncertainty_rule)"),
    "eta_double_prime_R": ("1", "steady-state relative out-of-phase viscosity eta''_R"),
    "eta_double_prime_R_uncertainty": ("1", "uncertainty of eta_double_prime_R"),
    "relative_drift": ("1", "change of eta_star_R across the window (slope x span / mean)"),
    "n_window": ("1", "number of points in the steady-state window"),
    "window_start": ("1", "accumulated strain gamma_tot at the window's first point"),
    "window_end": ("1", "accumulated strain gamma_tot at the window's last point"),
    "gamma_tot_max": ("1", "largest accumulated strain of the series"),
    "source_series": ("1", "index of the series in the oscillatory product"),
    "sample": ("1", "sample name (manifest)"),
    "eta0": ("Pa s", "suspending-fluid viscosity eta0 (manifest)"),
    "temperature": ("degC", "nominal test temperature (manifest)"),
    "particle_radius": ("m", "mean particle radius a (manifest)"),
    "synthetic": ("1", "1 for synthetic demonstration data, 0 for measurements"),
    "file": ("1", "export file (relative to the manifest)"),
    "step": ("1", "step name in the export"),
}
