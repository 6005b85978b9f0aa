"""Maximum-likelihood fit of a discrete power law (Clauset, Shalizi & Newman 2009, §3).

Model, for integers ``n >= n_min``::

    p(n) = n^(-s) / zeta(s, n_min),        zeta(s, q) = sum_{k>=0} (k + q)^(-s)  (Hurwitz)

Log-likelihood of sizes ``n_1..n_N``: ``L(s) = -s sum ln n_i - N ln zeta(s, n_min)``, maximised
numerically in ``s`` (bounded Brent search on ``(1, 20]``). The standard error is
``1 / sqrt(N I(s))`` with the per-observation Fisher information
``I(s) = d^2/ds^2 ln zeta(s, n_min)`` (the variance of ``ln n`` under the model), evaluated at
the estimate by central differences; the 95 % interval is ``s +- 1.96 se``.

``n_min`` is stated, not hidden: it defaults to 2 (clusters are pairs or larger, as in
docs/claims.md). ``n_min="ks"`` chooses it as in Clauset et al.: the candidate minimising the
Kolmogorov–Smirnov distance between the data above it and the fitted model, among candidates
leaving at least ``min_tail`` observations.
"""

from __future__ import annotations

import numpy as np
import xarray as xr
from scipy.optimize import minimize_scalar
from scipy.special import zeta

from sheared.analysis._common import AnalysisError, finish, variable

#: Search interval of the exponent.
EXPONENT_BOUNDS = (1.0 + 1e-6, 20.0)
#: Fewest observations at or above n_min for a fit.
MIN_OBSERVATIONS = 10


def _log_zeta(s: float, q: int) -> float:
    return float(np.log(zeta(s, q)))


def _mle(values: np.ndarray, counts: np.ndarray, n_min: int) -> float:
    total = counts.sum()
    sum_log = float(np.dot(counts, np.log(values)))

    def negative_log_likelihood(s: float) -> float:
        return s * sum_log + total * _log_zeta(s, n_min)

    res = minimize_scalar(
        negative_log_likelihood, bounds=EXPONENT_BOUNDS, method="bounded", options={"xatol": 1e-10}
    )
    return float(res.x)


def _fisher_information(s: float, n_min: int) -> float:
    h = 1e-4 * max(1.0, s)
    return (_log_zeta(s + h, n_min) - 2.0 * _log_zeta(s, n_min) + _log_zeta(s - h, n_min)) / h**2


def _ks_distance(values: np.ndarray, counts: np.ndarray, s: float, n_min: int) -> float:
    empirical = np.cumsum(counts) / counts.sum()
    model = 1.0 - zeta(s, values + 1) / zeta(s, n_min)
    # Both CDFs are step functions jumping at the observed values (the model also between
    # them, but its largest gap to the empirical CDF is attained just at an observed value or
    # just before one).
    before = np.concatenate([[0.0], empirical[:-1]])
    model_before = 1.0 - zeta(s, values) / zeta(s, n_min)
    return float(max(np.max(np.abs(empirical - model)), np.max(np.abs(before - model_before))))


def fit_discrete_power_law(
    sizes: np.ndarray | xr.DataArray,
    *,
    n_min: int | str = 2,
    min_tail: int = 50,
) -> xr.Dataset:
    """Exponent ``s`` of ``P(n) ~ n^-s`` by discrete maximum likelihood.

    Parameters
    ----------
    sizes:
        One integer per observation (e.g. the ``size`` variable of
        :func:`sheared.analysis.clusters.clusters`). Values below ``n_min`` are ignored.
    n_min:
        Smallest size of the fitted tail, or ``"ks"`` to choose it by the KS criterion.
    min_tail:
        With ``n_min="ks"``: fewest observations a candidate ``n_min`` must leave.

    Returns
    -------
    xarray.Dataset
        Scalars ``exponent``, ``exponent_se``, ``exponent_ci_low``, ``exponent_ci_high``,
        ``n_min``, ``n_tail`` (observations used), ``ks_distance``, ``log_likelihood``.
    """
    data = np.asarray(sizes.values if isinstance(sizes, xr.DataArray) else sizes)
    if data.size and not np.all(np.equal(np.mod(data, 1), 0)):
        raise AnalysisError("discrete power-law fit: sizes must be integers")
    data = data.astype(np.int64)
    if np.any(data < 1):
        raise AnalysisError("discrete power-law fit: sizes must be >= 1")
    values_all, counts_all = np.unique(data, return_counts=True)

    def fit_at(q: int) -> tuple[float, np.ndarray, np.ndarray]:
        keep = values_all >= q
        v, c = values_all[keep], counts_all[keep]
        if c.sum() < MIN_OBSERVATIONS or v.size < 2:
            raise AnalysisError(
                f"discrete power-law fit: {c.sum()} observation(s) with {v.size} distinct "
                f"size(s) >= n_min = {q}; need at least {MIN_OBSERVATIONS} and 2 distinct sizes"
            )
        return _mle(v, c, q), v, c

    if n_min == "ks":
        candidates = [
            int(q) for q in values_all if counts_all[values_all >= q].sum() >= max(min_tail, 1)
        ]
        candidates = [q for q in candidates if np.count_nonzero(values_all >= q) >= 2]
        if not candidates:
            raise AnalysisError(f"discrete power-law fit: no n_min leaves {min_tail} observations")
        best = None
        for q in candidates:
            s_q, v, c = fit_at(q)
            ks = _ks_distance(v, c, s_q, q)
            if best is None or ks < best[0]:
                best = (ks, q)
        assert best is not None
        q = best[1]
        rule = f"n_min chosen by minimum KS distance (tail >= {min_tail} observations)"
    elif isinstance(n_min, int | np.integer) and n_min >= 1:
        q = int(n_min)
        rule = "n_min fixed by the caller"
    else:
        raise ValueError(f"n_min must be a positive integer or 'ks', got {n_min!r}")
    s, v, c = fit_at(q)
    total = int(c.sum())
    info = _fisher_information(s, q)
    se = float(1.0 / np.sqrt(total * info))
    loglik = float(-s * np.dot(c, np.log(v)) - total * _log_zeta(s, q))
    out = xr.Dataset(
        {
            "exponent": variable(s, (), units="1", long_name="power-law exponent s, P(n) ~ n^-s"),
            "exponent_se": variable(
                se, (), units="1", long_name="standard error of s (Fisher information)"
            ),
            "exponent_ci_low": variable(
                s - 1.959964 * se, (), units="1", long_name="lower end of the 95% interval of s"
            ),
            "exponent_ci_high": variable(
                s + 1.959964 * se, (), units="1", long_name="upper end of the 95% interval of s"
            ),
            "n_min": variable(q, (), units="1", long_name="smallest size in the fit"),
            "n_tail": variable(total, (), units="1", long_name="observations with n >= n_min"),
            "ks_distance": variable(
                _ks_distance(v, c, s, q), (), units="1", long_name="KS distance data vs fit"
            ),
            "log_likelihood": variable(loglik, (), units="1", long_name="maximised log-likelihood"),
        }
    )
    sources = sizes if isinstance(sizes, xr.DataArray) else ()
    return finish(
        out,
        sources,
        title="discrete power-law fit",
        method="discrete MLE with the Hurwitz zeta (Clauset, Shalizi & Newman 2009)",
        n_min_rule=rule,
    )


def sample_discrete_power_law(
    s: float, n_min: int, size: int, *, rng: np.random.Generator, n_max: int = 10**5
) -> np.ndarray:
    """Draw from the discrete power law by inverting its CDF (truncated at ``n_max``).

    For tests: the truncation changes the distribution by ``zeta(s, n_max) / zeta(s, n_min)``,
    negligible for ``s > 2``.
    """
    n = np.arange(n_min, n_max + 1)
    cdf = 1.0 - zeta(s, n + 1) / zeta(s, n_min)
    return n[np.minimum(np.searchsorted(cdf, rng.uniform(size=size)), n.size - 1)]
