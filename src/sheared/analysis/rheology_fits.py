"""The rheology fits (``sheared fit rheology``, fits/rheology.nc; Fig. 2 and the claims table).

* **Sr_c**: the two-regime fit (:func:`sheared.analysis.fits.two_regime_fit`) of the total
  ``|eta*|`` against Sr, one series per phi sharing the break (the paper uses one Sr_c for all
  phi). Downstream products use the fitted value; if it cannot be fitted they use the paper's
  ``PAPER_SR_C = 100`` (the value at which the paper matched experiments and simulations, and
  the upper end of its fits) and say so in ``Sr_c_origin``; the claims table then reports Sr_c
  and A as not testable.
* **alpha** per phi: ``-`` the log-log least-squares slope of ``|eta*|`` for ``Sr <= Sr_c``.
* **SS rate dependence**: the log-log slope of the total steady ``eta_r`` against Sr per phi,
  from :func:`loglog_slope` (works from two points on, with the runs' own errors).

A fit the data cannot support is NaN with a note (:mod:`sheared.analysis._products`).
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np
import xarray as xr

from sheared.analysis._common import AnalysisError, coordinate, finish, variable
from sheared.analysis._products import attempt, flag, scalar
from sheared.analysis.fits import power_law_fit, two_regime_fit
from sheared.analysis.hamaker import LN10
from sheared.analysis.parameters import PAPER_SR_C


def loglog_slope(
    x: np.ndarray, y: np.ndarray, y_se: np.ndarray | None = None
) -> dict[str, float | int]:
    """Least-squares slope ``p`` of ``log10 y`` on ``log10 x`` with a standard error.

    Unlike :func:`sheared.analysis.fits.power_law_fit` this works from two points on, which a
    rate-independence check over few runs needs. The error is the larger of the OLS error from
    the residuals (three points or more) and the propagation of the points' own standard errors
    ``y_se`` (``se(log10 y) = y_se / (y ln 10)``) through the slope, which is linear in the
    ``log10 y``.
    """
    xs, ys = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if xs.size < 2 or np.unique(xs).size < 2:
        raise AnalysisError(f"a log-log slope needs two distinct x, got {np.unique(xs).size}")
    if np.any(~np.isfinite(ys) | (ys <= 0)) or np.any(xs <= 0):
        raise AnalysisError("a log-log slope needs positive finite values")
    u, v = np.log10(xs), np.log10(ys)
    du = u - u.mean()
    weights = du / float(du @ du)
    slope = float(weights @ v)
    intercept = float(v.mean() - slope * u.mean())
    se_prop = 0.0
    if y_se is not None:
        v_se = np.asarray(y_se, dtype=float) / (ys * LN10)
        se_prop = float(np.sqrt(np.sum((weights * v_se) ** 2)))
    se_ols = 0.0
    if u.size > 2:
        resid = v - intercept - slope * u
        se_ols = float(np.sqrt(resid @ resid / (u.size - 2) / float(du @ du)))
    return {
        "slope": slope,
        "slope_se": max(se_ols, se_prop),
        "log10_prefactor": intercept,
        "n_points": int(u.size),
    }


def rheology_fits(
    oscillatory: xr.Dataset,
    steady: xr.Dataset | None = None,
    *,
    n_boot: int = 1000,
    seed: int = 0,
) -> xr.Dataset:
    """Sr_c, alpha per phi and the steady-shear slope (module docstring).

    Parameters
    ----------
    oscillatory, steady:
        Viscosity tables (:mod:`sheared.analysis.tables`).
    n_boot, seed:
        Bootstrap of the Sr_c fit.

    Returns
    -------
    xarray.Dataset
        Scalars ``Sr_c`` (NaN if not fitted), ``Sr_c_log10_se``, ``Sr_c_ci_low``,
        ``Sr_c_ci_high``, ``Sr_c_fitted``, ``Sr_c_used`` (fitted, else the paper's) with
        ``Sr_c_used_se``; over ``phi``: ``alpha``, ``alpha_se``, ``alpha_log10_prefactor``,
        ``alpha_n_points``, ``alpha_fitted``, ``onset_exponent``, ``onset_plateau``; over
        ``steady_phi``: ``ss_slope``, ``ss_slope_se``, ``ss_n_points``, ``ss_fitted``,
        ``ss_eta_r_mean``, ``ss_eta_r_spread``. All dimensionless.
    """
    if oscillatory.sizes.get("case", 0) == 0:
        raise AnalysisError("rheology fits: the oscillatory table has no case")
    total = oscillatory["eta_abs"].sel(contribution="total").values
    sr = oscillatory["Sr"].values
    phis = np.unique(oscillatory["phi"].values)
    series = {
        f"eta_abs[phi={p:g}]": (
            sr[oscillatory["phi"].values == p],
            total[oscillatory["phi"].values == p],
        )
        for p in phis
    }
    fit, sr_c_note = attempt(two_regime_fit, None, series, n_boot=n_boot, seed=seed, x_name="Sr")
    boot_failed = False
    if fit is None and "bootstrap" in sr_c_note:
        # With few distinct Sr most resamples lose the points a break needs; the point estimate
        # still exists, only its uncertainty is unknown (NaN, so no claim can rest on it).
        fit, _ = attempt(two_regime_fit, None, series, n_boot=0, x_name="Sr")
        boot_failed = fit is not None
    fitted = fit is not None
    if fitted:
        sr_c = float(fit["x_c"])
        log_se = np.nan if boot_failed else float(fit["log10_x_c_se"])
        ci = (
            (np.nan, np.nan)
            if boot_failed
            else (float(fit["x_c_ci_low"]), float(fit["x_c_ci_high"]))
        )
        used, used_se, origin = sr_c, sr_c * LN10 * log_se, "fitted"
        if boot_failed:
            origin = "fitted (point estimate; its bootstrap failed, uncertainty unknown)"
        onset_p = fit["exponent"].values
        onset_c = fit["plateau"].values
    else:
        sr_c, log_se, ci = np.nan, np.nan, (np.nan, np.nan)
        used, used_se = PAPER_SR_C, 0.0
        origin = f"assumed: the paper's Sr_c = {PAPER_SR_C:g} (no fit: {sr_c_note})"
        onset_p = onset_c = np.full(phis.size, np.nan)

    alpha = {k: np.full(phis.size, np.nan) for k in ("alpha", "se", "c")}
    alpha_n = np.zeros(phis.size, dtype=np.int64)
    alpha_ok = np.zeros(phis.size, dtype=bool)
    alpha_notes: dict[str, str] = {}
    for k, p in enumerate(phis):
        sel = oscillatory["phi"].values == p
        f, note = attempt(
            power_law_fit, sr[sel], total[sel], x_max=used, name=f"|eta*| at phi = {p:g}"
        )
        if f is None:
            alpha_notes[f"{p:g}"] = note
            continue
        alpha["alpha"][k] = -float(f["exponent"])
        alpha["se"][k] = float(f["exponent_se"])
        alpha["c"][k] = float(f["log10_prefactor"])
        alpha_n[k] = int(f["n_points"])
        alpha_ok[k] = True

    data: dict[str, xr.DataArray] = {
        "Sr_c": scalar(sr_c, "1", "critical rate Sr_c (two-regime fit of |eta*|; NaN: no fit)"),
        "Sr_c_log10_se": scalar(log_se, "1", "bootstrap standard error of log10 Sr_c"),
        "Sr_c_ci_low": scalar(ci[0], "1", "2.5th bootstrap percentile of Sr_c"),
        "Sr_c_ci_high": scalar(ci[1], "1", "97.5th bootstrap percentile of Sr_c"),
        "Sr_c_fitted": flag(fitted, what="Sr_c"),
        "Sr_c_used": scalar(used, "1", "Sr_c used downstream (fitted, else the paper's)"),
        "Sr_c_used_se": scalar(used_se, "1", "standard error of Sr_c_used (0 if assumed)"),
        "onset_exponent": variable(
            onset_p, "phi", units="1", long_name="two-regime slope of |eta*| below Sr_c"
        ),
        "onset_plateau": variable(
            onset_c, "phi", units="mu", long_name="two-regime plateau of |eta*| above Sr_c"
        ),
        "alpha": variable(
            alpha["alpha"], "phi", units="1", long_name="alpha: |eta*| ~ Sr^-alpha for Sr <= Sr_c"
        ),
        "alpha_se": variable(alpha["se"], "phi", units="1", long_name="standard error of alpha"),
        "alpha_log10_prefactor": variable(
            alpha["c"], "phi", units="1", long_name="log10 of the prefactor of the alpha fit"
        ),
        "alpha_n_points": variable(alpha_n, "phi", units="1", long_name="points in the alpha fit"),
        "alpha_fitted": flag(alpha_ok, "phi", "alpha"),
    }
    coords: dict[str, Any] = {
        "phi": coordinate(phis, "phi", units="1", long_name="volume fraction")
    }
    ss_notes: dict[str, str] = {}
    if steady is not None and steady.sizes.get("case", 0) > 0:
        sphis = np.unique(steady["phi"].values)
        rows = []
        for p in sphis:
            sel = steady["phi"].values == p
            eta = steady["eta_r"].sel(contribution="total").values[sel]
            eta_se = steady["eta_r_se"].sel(contribution="total").values[sel]
            res, note = attempt(loglog_slope, steady["Sr"].values[sel], eta, eta_se)
            if res is None:
                ss_notes[f"{p:g}"] = note
                res = {"slope": np.nan, "slope_se": np.nan, "n_points": int(sel.sum())}
            spread = (eta.max() - eta.min()) / eta.mean() if eta.size else np.nan
            rows.append((res, float(eta.mean()), float(spread), not note))
        data.update(
            {
                "ss_slope": variable(
                    [r[0]["slope"] for r in rows],
                    "steady_phi",
                    units="1",
                    long_name="log-log slope of the steady eta_r against Sr",
                ),
                "ss_slope_se": variable(
                    [r[0]["slope_se"] for r in rows],
                    "steady_phi",
                    units="1",
                    long_name="standard error of that slope",
                ),
                "ss_n_points": variable(
                    [r[0]["n_points"] for r in rows],
                    "steady_phi",
                    units="1",
                    long_name="steady runs in the slope",
                ),
                "ss_fitted": flag([r[3] for r in rows], "steady_phi", "the steady slope"),
                "ss_eta_r_mean": variable(
                    [r[1] for r in rows], "steady_phi", units="mu", long_name="mean steady eta_r"
                ),
                "ss_eta_r_spread": variable(
                    [r[2] for r in rows],
                    "steady_phi",
                    units="1",
                    long_name="(max - min) / mean of the steady eta_r over Sr",
                ),
            }
        )
        coords["steady_phi"] = coordinate(
            sphis, "steady_phi", units="1", long_name="volume fraction (steady runs)"
        )
    out = xr.Dataset(data, coords=coords)
    return finish(
        out,
        oscillatory,
        *([steady] if steady is not None else []),
        title="rheology fits: Sr_c, alpha per phi, steady-shear rate dependence",
        Sr_c_note=sr_c_note or None,
        Sr_c_origin=origin,
        Sr_c_rule="two-regime fit of the total |eta*| vs Sr, one series per phi, shared break",
        alpha_rule="alpha = -slope of log10 |eta*| on log10 Sr, least squares, Sr <= Sr_c_used",
        alpha_x_max=float(used),
        alpha_notes=json.dumps(alpha_notes) if alpha_notes else None,
        ss_rule="log-log slope of the total steady eta_r vs Sr (rheology_fits.loglog_slope)",
        ss_notes=json.dumps(ss_notes) if ss_notes else None,
        n_boot=int(n_boot),
        seed=int(seed),
    )
