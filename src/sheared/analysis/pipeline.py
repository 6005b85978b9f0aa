"""The fit, Hamaker and phase-diagram products of the workflow (Figs. 2-5, the claims table).

Each function wraps the functions of :mod:`sheared.analysis` and returns one dataset. A fit
that the data cannot support (too few points, a non-positive value on a log axis, no cluster)
does not stop the workflow: its value is NaN, its ``<name>_fitted`` flag is 0 and the
attribute ``<name>_note`` says why, so figures omit the line and the claims table reports the
claim as not testable. Nothing is NaN without such a note.

Fit choices (stated once, here):

* **Sr_c** (:func:`rheology_fits`): the two-regime fit
  (:func:`sheared.analysis.fits.two_regime_fit`) of the total ``|eta*|`` against Sr, one
  series per phi sharing the break (the paper uses one Sr_c for all phi). Downstream products
  use the fitted value; if it cannot be fitted they use the paper's ``PAPER_SR_C = 100`` (the
  value at which the paper matched experiments and simulations, and the upper end of its fits)
  and say so in ``Sr_c_origin``; the claims table then reports Sr_c and A as not testable.
* **alpha** per phi: ``-`` the log-log least-squares slope of ``|eta*|`` for ``Sr <= Sr_c``.
* **SS rate dependence**: the log-log slope of the total steady ``eta_r`` against Sr per phi,
  from :func:`loglog_slope` (works from two points on, with the runs' own errors).
* **D/D^inf** and **beta** (:func:`microstructure_fits`): log-log least squares of
  ``D_x / D_x^inf`` and of ``<f_a^inf>`` against Sr for ``Sr <= Sr_c``, pooled over phi
  (the paper does not distinguish them); ``D_x^inf`` is the mean over the largest-Sr runs of
  each phi. Points with a non-positive value (no activity) cannot enter a log fit and are
  counted in ``<name>_n_excluded``.
* **P(n)**: discrete maximum-likelihood power law of the cluster sizes ``n >= 2`` pooled over
  every microstructure run; ``pn_exponent`` is the slope ``-s`` of ``P(n) ~ n^-s``.
* **Hamaker constant** (:func:`hamaker_product`): the experimental onset ``(gamma0 omega)_c``
  by the two-regime fit of the master curve's ``eta*_R`` against ``gamma0 omega`` (1/s), one
  series per phi, then :func:`sheared.analysis.hamaker.hamaker_constant` with ``Sr_c``.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from typing import Any, TypeVar

import numpy as np
import xarray as xr

from sheared.analysis._common import AXES, AnalysisError, coordinate, finish, variable
from sheared.analysis.aggregate import diffusivity_inf, normalised_diffusivity
from sheared.analysis.fits import power_law_fit, two_regime_fit
from sheared.analysis.hamaker import LN10, hamaker_constant, tau_a
from sheared.analysis.parameters import PAPER_SR_C, PAPER_SUSPENSION, Suspension
from sheared.analysis.phase_diagram import critical_amplitude_collisions, phase_diagram
from sheared.analysis.powerlaw import fit_discrete_power_law

#: Conditions of the paper's phase-diagram numbers: a 40 % suspension at 5 rad/s.
REFERENCE_OMEGA_RAD_S = 5.0
REFERENCE_PHI = 0.40
#: Default grids of the phase diagram (Fig. 5): phi, omega tau_a (log), gamma0 (log).
PHI_GRID = (0.05, 0.55, 51)
OMEGA_TAU_A_GRID = (1e-1, 1e5, 121)
GAMMA0_GRID = (1e-3, 1e2, 101)

T = TypeVar("T")


def _attempt(fn: Callable[..., T], *args: Any, **kwargs: Any) -> tuple[T | None, str]:
    """``(result, "")`` or ``(None, reason)`` when the data cannot give the quantity."""
    try:
        return fn(*args, **kwargs), ""
    except AnalysisError as exc:
        return None, str(exc)


def _scalar(value: float, units: str, long_name: str) -> xr.DataArray:
    return variable(float(value), (), units=units, long_name=long_name)


def _flag(ok: bool | Sequence[bool], dims: str | tuple = (), what: str = "") -> xr.DataArray:
    return variable(
        np.asarray(ok, dtype=np.int8), dims, units="1", long_name=f"1 if {what} could be fitted"
    )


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


def _positive_fit(
    x: np.ndarray, y: np.ndarray, x_max: float, name: str
) -> tuple[xr.Dataset | None, str, int]:
    """Power-law fit of the points with ``x <= x_max`` and ``y > 0``; excluded count."""
    keep = np.isfinite(y) & (x <= x_max)
    positive = keep & (y > 0)
    fit, note = _attempt(power_law_fit, x[positive], y[positive], name=name)
    return fit, note, int(keep.sum() - positive.sum())


# --------------------------------------------------------------------------------------------
# Rheology: Sr_c, alpha, steady-shear rate dependence (Fig. 2)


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
        Viscosity tables (:mod:`sheared.analysis.tables` or :mod:`~sheared.analysis.aggregate`).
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
    fit, sr_c_note = _attempt(two_regime_fit, None, series, n_boot=n_boot, seed=seed, x_name="Sr")
    boot_failed = False
    if fit is None and "bootstrap" in sr_c_note:
        # With few distinct Sr most resamples lose the points a break needs; the point estimate
        # still exists, only its uncertainty is unknown (NaN, so no claim can rest on it).
        fit, _ = _attempt(two_regime_fit, None, series, n_boot=0, x_name="Sr")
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
        f, note = _attempt(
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
        "Sr_c": _scalar(sr_c, "1", "critical rate Sr_c (two-regime fit of |eta*|; NaN: no fit)"),
        "Sr_c_log10_se": _scalar(log_se, "1", "bootstrap standard error of log10 Sr_c"),
        "Sr_c_ci_low": _scalar(ci[0], "1", "2.5th bootstrap percentile of Sr_c"),
        "Sr_c_ci_high": _scalar(ci[1], "1", "97.5th bootstrap percentile of Sr_c"),
        "Sr_c_fitted": _flag(fitted, what="Sr_c"),
        "Sr_c_used": _scalar(used, "1", "Sr_c used downstream (fitted, else the paper's)"),
        "Sr_c_used_se": _scalar(used_se, "1", "standard error of Sr_c_used (0 if assumed)"),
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
        "alpha_fitted": _flag(alpha_ok, "phi", "alpha"),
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
            res, note = _attempt(loglog_slope, steady["Sr"].values[sel], eta, eta_se)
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
                "ss_fitted": _flag([r[3] for r in rows], "steady_phi", "the steady slope"),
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
        ss_rule="log-log slope of the total steady eta_r vs Sr (pipeline.loglog_slope)",
        ss_notes=json.dumps(ss_notes) if ss_notes else None,
        n_boot=int(n_boot),
        seed=int(seed),
    )


# --------------------------------------------------------------------------------------------
# Microstructure: D/D^inf, beta, P(n) (Fig. 4)


def microstructure_fits(micro: xr.Dataset, rheology: xr.Dataset) -> xr.Dataset:
    """``D/D^inf``, its slope below Sr_c, beta and the P(n) exponent (module docstring).

    Returns
    -------
    xarray.Dataset
        Over ``case``: ``D_norm``, ``D_norm_se`` (case, xyz); over ``phi``: ``D_inf``,
        ``D_inf_se`` (phi, xyz; a_1^2); scalars ``dnorm_slope``, ``dnorm_slope_se``,
        ``dnorm_log10_prefactor``, ``dnorm_n_points``, ``dnorm_n_excluded``, ``dnorm_fitted``;
        the same with prefix ``beta``; ``pn_exponent`` (``-s``), ``pn_exponent_se``,
        ``pn_n_tail``, ``pn_n_min``, ``pn_ks_distance``, ``pn_fitted``; over ``n``: ``P`` and
        ``P_count``; ``fit_x_max`` (the Sr_c used as the upper end of the fits).
    """
    x_max = float(rheology["Sr_c_used"])
    sr = micro["Sr"].values
    n_case = micro.sizes["case"]
    notes: dict[str, str] = {}
    d_inf, note = _attempt(diffusivity_inf, micro, by="phi")
    d_norm = None
    if d_inf is not None:
        d_norm, note = _attempt(normalised_diffusivity, micro, d_inf)
    phis = np.unique(micro["phi"].values)
    if d_norm is None:
        notes["dnorm"] = note
        norm = norm_se = np.full((n_case, 3), np.nan)
    else:
        norm, norm_se = d_norm["D_norm"].values, d_norm["D_norm_se"].values
    if d_inf is None:
        inf = inf_se = np.full((phis.size, 3), np.nan)
    else:
        inf, inf_se = d_inf["D_inf"].values, d_inf["D_inf_se"].values

    data: dict[str, xr.DataArray] = {
        "D_norm": variable(norm, ("case", "xyz"), units="1", long_name="D / D^inf"),
        "D_norm_se": variable(norm_se, ("case", "xyz"), units="1", long_name="standard error"),
        "D_inf": variable(
            inf,
            ("phi", "xyz"),
            units=micro["D"].attrs["units"],
            long_name="D^inf: mean D of the largest-Sr runs of each phi",
        ),
        "D_inf_se": variable(
            inf_se, ("phi", "xyz"), units=micro["D"].attrs["units"], long_name="standard error"
        ),
        "fit_x_max": _scalar(x_max, "1", "largest Sr in the fits (Sr_c_used)"),
    }
    # carried for the report's table of when contacts appeared (tables.microstructure_table)
    for name in ("contact_free_period", "contact_onset_period", "periods_run"):
        if name in micro:
            data[name] = micro[name].copy()
    for prefix, values, what in (
        ("dnorm", norm[:, 0], "D_x / D_x^inf"),
        ("beta", micro["f_a_inf"].values, "<f_a^inf>"),
    ):
        if prefix == "dnorm" and d_norm is None:
            fit, excluded = None, 0
        else:
            fit, note, excluded = _positive_fit(sr, values, x_max, what)
            if fit is None:
                notes[prefix] = note
        ok = fit is not None
        get = (lambda k, f=fit: float(f[k])) if ok else (lambda k: np.nan)
        data[prefix if prefix == "beta" else f"{prefix}_slope"] = _scalar(
            get("exponent"), "1", f"log-log slope of {what} against Sr for Sr <= Sr_c"
        )
        data[f"{prefix}_se" if prefix == "beta" else f"{prefix}_slope_se"] = _scalar(
            get("exponent_se"), "1", "standard error of the slope"
        )
        data[f"{prefix}_log10_prefactor"] = _scalar(
            get("log10_prefactor"), "1", "log10 of the prefactor of the fit"
        )
        data[f"{prefix}_n_points"] = variable(
            int(fit["n_points"]) if ok else 0, (), units="1", long_name="points in the fit"
        )
        data[f"{prefix}_n_excluded"] = variable(
            excluded, (), units="1", long_name="points in range left out: value <= 0 (no log)"
        )
        data[f"{prefix}_fitted"] = _flag(ok, what=what)

    sizes = np.asarray(micro["cluster_size"].values, dtype=np.int64)
    sizes = sizes[sizes >= 2]
    n_max = int(sizes.max()) if sizes.size else 2
    n_values = np.arange(2, n_max + 1)
    counts = np.bincount(sizes - 2, minlength=n_values.size) if sizes.size else np.zeros(1, int)
    data["P_count"] = variable(counts, "n", units="1", long_name="clusters of size n, pooled")
    data["P"] = variable(
        counts / max(sizes.size, 1), "n", units="1", long_name="cluster size distribution P(n)"
    )
    pn, note = _attempt(fit_discrete_power_law, sizes, n_min=2)
    if pn is None:
        notes["pn"] = note
    for key, src, text in (
        ("pn_exponent", "exponent", "slope -s of P(n) ~ n^-s (discrete MLE, n >= 2)"),
        ("pn_exponent_se", "exponent_se", "standard error of the slope"),
        ("pn_ks_distance", "ks_distance", "KS distance data vs fit"),
    ):
        value = np.nan if pn is None else float(pn[src]) * (-1.0 if key == "pn_exponent" else 1.0)
        data[key] = _scalar(value, "1", text)
    data["pn_n_tail"] = variable(
        int(sizes.size), (), units="1", long_name="clusters of size >= 2 pooled over the runs"
    )
    data["pn_n_min"] = variable(2, (), units="1", long_name="smallest cluster size in the fit")
    data["pn_fitted"] = _flag(pn is not None, what="the P(n) exponent")
    # The tables' per-case phi becomes case_phi: phi here is the dimension of D_inf.
    coords = {
        name: micro[name]
        for name in ("case", "label", "source", "Sr", "gamma0")
        if name in micro.coords
    }
    coords["case_phi"] = coordinate(
        micro["phi"].values, "case", units="1", long_name="volume fraction of the case"
    )
    coords["phi"] = coordinate(phis, "phi", units="1", long_name="volume fraction")
    coords["n"] = coordinate(n_values, "n", units="1", long_name="cluster size")
    coords["xyz"] = ("xyz", list(AXES))
    out = xr.Dataset(data, coords=coords)
    return finish(
        out,
        micro,
        rheology,
        title="microstructure fits: D/D^inf, beta, P(n)",
        fit_rule=(
            "log-log least squares against Sr for Sr <= Sr_c_used, pooled over phi; "
            "non-positive values left out (counted in *_n_excluded)"
        ),
        D_inf_rule="mean D of the runs at the largest Sr of each phi",
        pn_rule="discrete MLE, n_min = 2, clusters pooled over frames and runs",
        Sr_c_origin=str(rheology.attrs.get("Sr_c_origin", "")),
        **{f"{k}_note": v for k, v in notes.items()},
    )


# --------------------------------------------------------------------------------------------
# Hamaker constant (experiments + simulations)


def experiment_onset(master: xr.Dataset, *, n_boot: int = 1000, seed: int = 0) -> xr.Dataset:
    """Two-regime fit of the master curve's ``eta*_R`` against ``gamma0 omega`` (1/s), one
    series per phi sharing the onset ``(gamma0 omega)_c``."""
    eta = np.asarray(master["eta_star_R"].values, dtype=float)
    rate = np.asarray(master["rate"].values, dtype=float)
    phi = np.asarray(master["phi"].values, dtype=float)
    ok = np.isfinite(eta) & (eta > 0) & np.isfinite(rate) & (rate > 0)
    series = {
        f"eta_star_R[phi={p:g}]": (rate[ok & (phi == p)], eta[ok & (phi == p)])
        for p in np.unique(phi[ok])
    }
    if not series:
        raise AnalysisError("experimental onset: the master curve has no usable point")
    return two_regime_fit(None, series, n_boot=n_boot, seed=seed, x_name="gamma0 omega")


def hamaker_product(
    master: xr.Dataset,
    rheology: xr.Dataset,
    *,
    n_boot: int = 1000,
    seed: int = 0,
    suspension: Suspension = PAPER_SUSPENSION,
) -> xr.Dataset:
    """The Hamaker constant from the experimental onset and the simulated Sr_c (SI units).

    Returns
    -------
    xarray.Dataset
        The variables of :func:`sheared.analysis.hamaker.hamaker_constant` (``hamaker_constant``
        J, ``tau_a`` s, ``onset_rate`` 1/s, ``Sr_c``... NaN when the onset cannot be fitted),
        plus ``onset_rate_log10_se``, ``onset_ci_low``/``onset_ci_high`` (1/s),
        ``hamaker_ok``, ``Sr_c_fitted``, ``experiment_synthetic`` and, over ``exp_phi``, the
        experimental slope below the onset ``exp_exponent`` (with ``exp_exponent_se``) and
        plateau ``exp_plateau``.
    """
    sr_c = float(rheology["Sr_c_used"])
    sr_c_se = float(rheology["Sr_c_used_se"])
    onset, note = _attempt(experiment_onset, master, n_boot=n_boot, seed=seed)
    synthetic = str(master.attrs.get("synthetic", "false")).lower()
    if onset is not None:
        rate = float(onset["x_c"])
        log_se = float(onset["log10_x_c_se"])
        product = hamaker_constant(
            rate,
            sr_c,
            onset_rate_se=rate * LN10 * log_se,
            sr_c_se=sr_c_se,
            suspension=suspension,
            sources=[master, rheology],
        )
        exp_phi = np.asarray([float(q.split("=")[1].rstrip("]")) for q in onset["quantity"].values])
        extra = {
            "onset_rate_log10_se": _scalar(log_se, "1", "bootstrap standard error of log10 onset"),
            "onset_ci_low": _scalar(float(onset["x_c_ci_low"]), "1/s", "2.5th percentile onset"),
            "onset_ci_high": _scalar(float(onset["x_c_ci_high"]), "1/s", "97.5th pct. onset"),
            "exp_exponent": variable(
                onset["exponent"].values,
                "exp_phi",
                units="1",
                long_name="experimental log-log slope of eta*_R below the onset",
            ),
            "exp_exponent_se": variable(
                onset["exponent_se"].values,
                "exp_phi",
                units="1",
                long_name="bootstrap standard error of that slope",
            ),
            "exp_plateau": variable(
                onset["plateau"].values,
                "exp_phi",
                units="1",
                long_name="experimental plateau of eta*_R above the onset",
            ),
        }
    else:
        nan = np.nan
        product = xr.Dataset(
            {
                "hamaker_constant": _scalar(nan, "J", "Hamaker constant A (no onset fit)"),
                "hamaker_constant_se": _scalar(nan, "J", "standard error of A"),
                "tau_a": _scalar(nan, "s", "attraction time 6 eta0 eps^2 a / A"),
                "tau_a_se": _scalar(nan, "s", "standard error of tau_a"),
                "onset_rate": _scalar(nan, "1/s", "experimental onset (gamma0 omega)_c"),
                "onset_rate_se": _scalar(nan, "1/s", "standard error of the onset"),
                "Sr_c": _scalar(sr_c, "1", "simulated critical rate Sr_c"),
                "Sr_c_se": _scalar(sr_c_se, "1", "standard error of Sr_c"),
            }
        )
        exp_phi = np.zeros(0)
        extra = {
            "onset_rate_log10_se": _scalar(nan, "1", "bootstrap standard error of log10 onset"),
            "onset_ci_low": _scalar(nan, "1/s", "2.5th percentile onset"),
            "onset_ci_high": _scalar(nan, "1/s", "97.5th percentile onset"),
            "exp_exponent": variable(np.zeros(0), "exp_phi", units="1", long_name="slope"),
            "exp_exponent_se": variable(np.zeros(0), "exp_phi", units="1", long_name="se"),
            "exp_plateau": variable(np.zeros(0), "exp_phi", units="1", long_name="plateau"),
        }
    out = product.assign(extra)
    out["hamaker_ok"] = _flag(onset is not None, what="the Hamaker constant")
    out["Sr_c_fitted"] = variable(
        np.int8(int(rheology["Sr_c_fitted"])), (), units="1", long_name="1 if Sr_c was fitted"
    )
    out["experiment_synthetic"] = variable(
        np.int8(synthetic in ("true", "partly")),
        (),
        units="1",
        long_name="1 if the experimental data are (partly) synthetic",
    )
    out = out.assign_coords(
        exp_phi=coordinate(exp_phi, "exp_phi", units="1", long_name="volume fraction (experiment)")
    )
    return finish(
        out,
        master,
        rheology,
        title="Hamaker constant from the experimental onset and the simulated Sr_c",
        formula="A = 6 eta0 eps^2 a (gamma0 omega)_c / Sr_c",
        onset_rule="two-regime fit of eta*_R vs gamma0 omega, one series per phi, shared onset",
        onset_note=note or None,
        Sr_c_origin=str(rheology.attrs.get("Sr_c_origin", "")),
        data_label=str(master.attrs.get("data_label", "")),
        synthetic=synthetic,
        n_boot=int(n_boot),
        seed=int(seed),
    )


# --------------------------------------------------------------------------------------------
# Phase diagram (Fig. 5)


def _grid(spec: tuple[float, float, int], log: bool) -> np.ndarray:
    lo, hi, n = spec
    return np.logspace(np.log10(lo), np.log10(hi), int(n)) if log else np.linspace(lo, hi, int(n))


def phase_diagram_product(
    hamaker: xr.Dataset,
    *,
    phi: tuple[float, float, int] = PHI_GRID,
    omega_tau_a: tuple[float, float, int] = OMEGA_TAU_A_GRID,
    gamma0: tuple[float, float, int] = GAMMA0_GRID,
    omega_reference: float = REFERENCE_OMEGA_RAD_S,
    phi_reference: float = REFERENCE_PHI,
    suspension: Suspension = PAPER_SUSPENSION,
) -> xr.Dataset:
    """:func:`sheared.analysis.phase_diagram.phase_diagram` on grids (``(min, max, n)``; phi
    linear, omega tau_a and gamma0 logarithmic) with the Sr_c of ``hamaker``, plus the
    paper's reference numbers and the reversible-window volume.

    Extra variables: ``omega_tau_a_reference`` (omega tau_a at ``omega_reference`` rad/s, from
    the fitted A), ``gamma0_omega_c_reference`` with its standard error (Sr_c cancels:
    ``gamma0_omega^c = Sr_c / (omega tau_a) = (gamma0 omega)_c / omega``, so only the onset's
    error enters), ``gamma0_phi_c_reference`` (at ``phi_reference``), ``window_volume``
    (``int int window dphi dlog10(omega tau_a)`` over the grid).
    """
    sr_c = float(hamaker["Sr_c"])
    sr_c_se = float(hamaker["Sr_c_se"])
    g_phi, g_w, g_0 = _grid(phi, False), _grid(omega_tau_a, True), _grid(gamma0, True)
    pd = phase_diagram(
        g_phi, g_w, g_0, sr_c=sr_c, sr_c_se=sr_c_se if sr_c_se > 0 else None, sources=[hamaker]
    )
    a = float(hamaker["hamaker_constant"])
    if np.isfinite(a) and a > 0:
        w_ref = omega_reference * tau_a(a, suspension)
        g_ref = sr_c / w_ref
        rel = float(hamaker["onset_rate_se"]) / float(hamaker["onset_rate"])
        g_ref_se = g_ref * rel
        ref_note = ""
    else:
        w_ref = g_ref = g_ref_se = np.nan
        ref_note = "no Hamaker constant (experimental onset not fitted)"
    window = pd["window"].values
    log_w = np.log10(g_w)
    volume = (
        float(np.trapezoid(np.trapezoid(window, log_w, axis=1), g_phi))
        if g_phi.size > 1 and log_w.size > 1
        else np.nan
    )
    pd["omega_tau_a_reference"] = _scalar(
        w_ref, "1", f"omega tau_a at omega = {omega_reference:g} rad/s"
    )
    pd["gamma0_omega_c_reference"] = _scalar(
        g_ref, "1", f"gamma0_omega^c at omega = {omega_reference:g} rad/s"
    )
    pd["gamma0_omega_c_reference_se"] = _scalar(
        g_ref_se, "1", "standard error (the experimental onset's; Sr_c cancels)"
    )
    pd["gamma0_phi_c_reference"] = _scalar(
        float(critical_amplitude_collisions(phi_reference).values[0]),
        "1",
        f"gamma0_phi^c at phi = {phi_reference:g}",
    )
    pd["window_volume"] = _scalar(
        volume, "1", "volume of the reversible states: int int window dphi dlog10(omega tau_a)"
    )
    pd["hamaker_constant"] = _scalar(a, "J", "Hamaker constant A used for the reference point")
    return finish(
        pd,
        hamaker,
        title="irreversibility phase diagram (Fig. 5)",
        omega_reference=float(omega_reference),
        phi_reference=float(phi_reference),
        reference_note=ref_note or None,
        Sr_c_origin=str(hamaker.attrs.get("Sr_c_origin", "")),
        grids=json.dumps(
            {"phi": list(phi), "omega_tau_a": list(omega_tau_a), "gamma0": list(gamma0)}
        ),
    )
