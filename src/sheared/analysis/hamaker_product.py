"""The Hamaker constant product (``sheared hamaker``, fits/hamaker.nc; Figs. 2 and 5).

The experimental onset ``(gamma0 omega)_c`` is the two-regime fit of the master curve's
``eta*_R`` against ``gamma0 omega`` (1/s), one series per phi (:func:`experiment_onset`);
:func:`sheared.analysis.hamaker.hamaker_constant` turns it and the simulated ``Sr_c`` into A.
An onset the data cannot give is NaN with a note (:mod:`sheared.analysis._products`).
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from sheared.analysis._common import AnalysisError, coordinate, finish, variable
from sheared.analysis._products import attempt, flag, scalar
from sheared.analysis.fits import two_regime_fit
from sheared.analysis.hamaker import LN10, hamaker_constant
from sheared.analysis.parameters import PAPER_SUSPENSION, Suspension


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
    onset, note = attempt(experiment_onset, master, n_boot=n_boot, seed=seed)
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
            "onset_rate_log10_se": scalar(log_se, "1", "bootstrap standard error of log10 onset"),
            "onset_ci_low": scalar(float(onset["x_c_ci_low"]), "1/s", "2.5th percentile onset"),
            "onset_ci_high": scalar(float(onset["x_c_ci_high"]), "1/s", "97.5th pct. onset"),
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
                "hamaker_constant": scalar(nan, "J", "Hamaker constant A (no onset fit)"),
                "hamaker_constant_se": scalar(nan, "J", "standard error of A"),
                "tau_a": scalar(nan, "s", "attraction time 6 eta0 eps^2 a / A"),
                "tau_a_se": scalar(nan, "s", "standard error of tau_a"),
                "onset_rate": scalar(nan, "1/s", "experimental onset (gamma0 omega)_c"),
                "onset_rate_se": scalar(nan, "1/s", "standard error of the onset"),
                "Sr_c": scalar(sr_c, "1", "simulated critical rate Sr_c"),
                "Sr_c_se": scalar(sr_c_se, "1", "standard error of Sr_c"),
            }
        )
        exp_phi = np.zeros(0)
        extra = {
            "onset_rate_log10_se": scalar(nan, "1", "bootstrap standard error of log10 onset"),
            "onset_ci_low": scalar(nan, "1/s", "2.5th percentile onset"),
            "onset_ci_high": scalar(nan, "1/s", "97.5th percentile onset"),
            "exp_exponent": variable(np.zeros(0), "exp_phi", units="1", long_name="slope"),
            "exp_exponent_se": variable(np.zeros(0), "exp_phi", units="1", long_name="se"),
            "exp_plateau": variable(np.zeros(0), "exp_phi", units="1", long_name="plateau"),
        }
    out = product.assign(extra)
    out["hamaker_ok"] = flag(onset is not None, what="the Hamaker constant")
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
