"""Power-law fits in log-log space and the critical rate Sr_c (docs/claims.md).

**Power law.** ``log10 y = log10 c + p log10 x`` by ordinary least squares over the points with
``x_min <= x <= x_max``; standard errors ``sqrt(diag(s^2 (X^T X)^-1))`` with the residual
variance ``s^2 = RSS / (n - 2)``; at least 3 points. For ``eta* ~ Sr^-alpha``, ``alpha = -p``.

**Two-regime model for Sr_c** (onset of rate dependence, of diverging D and f_a). In
``u = log10 x``::

    log10 y = c + p min(0, u - u_c)

a plateau ``10^c`` for ``x >= x_c = 10^u_c`` and a power law ``y ~ x^p`` below, continuous at
``x_c``. For a given ``u_c`` the model is linear in ``(c, p)``; ``u_c`` minimises the residual
sum of squares, found on a 400-point grid, refined by a bounded Brent search around the best
grid point and polished by Gauss-Newton steps (so exact data give the exact break). ``x_c`` is
restricted so that at least ``min_below = 3`` distinct ``x`` lie at or below it and
``min_above = 2`` at or above it. Several series (e.g. ``|eta*|``, ``D_x``, ``f_a``, or one
series per ``phi``) can share one ``x_c``: a joint fit, each series with its own ``c`` and ``p``
and possibly its own ``x``.

Uncertainty: bootstrap over the points (each series' points resampled with replacement,
``n_boot`` times, ``numpy.random.default_rng(seed)``), refitting each resample; the standard
error of ``log10 x_c`` is the bootstrap standard deviation and the interval the 2.5-97.5
percentiles of ``x_c``. Resamples with too few distinct ``x`` for the restriction are skipped
and counted (``n_boot_valid``).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import xarray as xr
from scipy.optimize import minimize_scalar

from sheared.analysis._common import AnalysisError, finish, variable

#: Grid points of the profile search over log10 x_c.
GRID_POINTS = 400


def _as_1d(arr: xr.DataArray | np.ndarray, name: str) -> np.ndarray:
    values = np.asarray(arr.values if isinstance(arr, xr.DataArray) else arr, dtype=float)
    if values.ndim != 1:
        raise AnalysisError(f"{name}: expected a 1-D series, got shape {values.shape}")
    return values


def _check_positive(values: np.ndarray, name: str) -> None:
    bad = ~np.isfinite(values) | (values <= 0)
    if np.any(bad):
        raise AnalysisError(
            f"{name}: log-log fit needs positive finite values; {int(bad.sum())} point(s) are "
            f"not (first: {values[bad][0]!r})"
        )


def power_law_fit(
    x: xr.DataArray | np.ndarray,
    y: xr.DataArray | np.ndarray,
    *,
    x_min: float | None = None,
    x_max: float | None = None,
    name: str | None = None,
) -> xr.Dataset:
    """Least-squares fit ``y = c x^p`` in log10-log10 space, with standard errors.

    Returns
    -------
    xarray.Dataset
        Scalars ``exponent``, ``exponent_se``, ``log10_prefactor``, ``log10_prefactor_se``,
        ``n_points``, ``x_min_used``, ``x_max_used``, ``rss`` (log10 units).
    """
    label = name or (y.name if isinstance(y, xr.DataArray) and y.name else "y")
    xs, ys = _as_1d(x, f"{label}: x"), _as_1d(y, str(label))
    if xs.size != ys.size:
        raise AnalysisError(f"{label}: x and y differ in length ({xs.size} vs {ys.size})")
    keep = np.ones(xs.size, dtype=bool)
    if x_min is not None:
        keep &= xs >= x_min
    if x_max is not None:
        keep &= xs <= x_max
    xs, ys = xs[keep], ys[keep]
    if xs.size < 3:
        raise AnalysisError(
            f"{label}: power-law fit needs at least 3 points in [{x_min}, {x_max}], got {xs.size}"
        )
    _check_positive(xs, f"{label}: x")
    _check_positive(ys, str(label))
    if np.ptp(xs) == 0:
        raise AnalysisError(f"{label}: all x are equal; no slope to fit")
    u, v = np.log10(xs), np.log10(ys)
    design = np.column_stack([np.ones_like(u), u])
    coef, *_ = np.linalg.lstsq(design, v, rcond=None)
    resid = v - design @ coef
    rss = float(resid @ resid)
    cov = rss / (u.size - 2) * np.linalg.inv(design.T @ design)
    out = xr.Dataset(
        {
            "exponent": variable(coef[1], (), units="1", long_name=f"log-log slope of {label}"),
            "exponent_se": variable(
                np.sqrt(cov[1, 1]), (), units="1", long_name="standard error of the slope"
            ),
            "log10_prefactor": variable(
                coef[0], (), units="1", long_name="log10 of the prefactor c"
            ),
            "log10_prefactor_se": variable(
                np.sqrt(cov[0, 0]), (), units="1", long_name="standard error of log10 c"
            ),
            "n_points": variable(u.size, (), units="1", long_name="points in the fit"),
            "x_min_used": variable(xs.min(), (), units="1", long_name="smallest x in the fit"),
            "x_max_used": variable(xs.max(), (), units="1", long_name="largest x in the fit"),
            "rss": variable(rss, (), units="1", long_name="residual sum of squares (log10)"),
        }
    )
    return finish(
        out,
        *[a for a in (x, y) if isinstance(a, xr.DataArray)],
        title=f"power-law fit of {label}",
        method="ordinary least squares of log10 y on log10 x",
        x_range=f"[{x_min}, {x_max}]",
    )


def _profile(us: list[np.ndarray], vs: list[np.ndarray], uc: np.ndarray) -> np.ndarray:
    """Total RSS of the per-series linear (c, p) fits for each break in ``uc`` (grid)."""
    total = np.zeros(uc.size)
    for u, v in zip(us, vs, strict=True):
        m = np.minimum(0.0, u[None, :] - uc[:, None])  # (grid, point)
        mc = m - m.mean(axis=1, keepdims=True)
        vc = v - v.mean()
        smm = np.einsum("gn,gn->g", mc, mc)
        smv = mc @ vc
        with np.errstate(invalid="ignore", divide="ignore"):
            rss = vc @ vc - np.where(smm > 0, smv**2 / smm, 0.0)
        total += np.maximum(rss, 0.0)
    return total


def _coefficients(u: np.ndarray, v: np.ndarray, uc: float) -> tuple[float, float]:
    """Plateau ``c`` and slope ``p`` of one series for a given break."""
    m = np.minimum(0.0, u - uc)
    mc = m - m.mean()
    smm = float(mc @ mc)
    p = float((v - v.mean()) @ mc / smm) if smm > 0 else 0.0
    return float(v.mean() - p * m.mean()), p


def _rss_at(us: list[np.ndarray], vs: list[np.ndarray], uc: float) -> float:
    """RSS at one break from the explicit residuals (no cancellation, unlike the profile)."""
    total = 0.0
    for u, v in zip(us, vs, strict=True):
        c, p = _coefficients(u, v, uc)
        total += float(np.sum((v - c - p * np.minimum(0.0, u - uc)) ** 2))
    return total


def _break_bounds(
    us: list[np.ndarray], min_below: int, min_above: int
) -> tuple[float, float] | None:
    """Allowed break interval: every series keeps enough distinct x on both sides."""
    lo, hi = -np.inf, np.inf
    for u in us:
        distinct = np.unique(u)
        if distinct.size < max(min_below, min_above) + 1:
            return None
        lo = max(lo, float(distinct[min_below - 1]))
        hi = min(hi, float(distinct[distinct.size - min_above]))
    return (lo, hi) if lo < hi else None


def _fit_break(
    us: list[np.ndarray], vs: list[np.ndarray], bounds: tuple[float, float]
) -> tuple[float, float]:
    lo, hi = bounds
    grid = np.linspace(lo, hi, GRID_POINTS)
    rss = _profile(us, vs, grid)
    g = int(np.argmin(rss))
    a, b = grid[max(g - 1, 0)], grid[min(g + 1, grid.size - 1)]
    res = minimize_scalar(
        lambda t: _rss_at(us, vs, t),
        bounds=(a, b),
        method="bounded",
        options={"xatol": 1e-12},
    )
    best_uc = float(res.x) if res.fun <= rss[g] else float(grid[g])
    return _polish(us, vs, best_uc, _rss_at(us, vs, best_uc), bounds)


def _polish(
    us: list[np.ndarray],
    vs: list[np.ndarray],
    uc: float,
    rss: float,
    bounds: tuple[float, float],
) -> tuple[float, float]:
    """Gauss-Newton steps on all (c_q, p_q) and u_c jointly, points kept on their side.

    The profile search locates u_c only to about sqrt(machine epsilon), because the residual is
    quadratic at its minimum; these steps converge quadratically, so exact data give the exact
    break. A step is kept only if it lowers the residual and stays within the bounds.
    """
    nq = len(us)
    for _ in range(20):
        blocks_j, blocks_r = [], []
        for q, (u, v) in enumerate(zip(us, vs, strict=True)):
            c, p = _coefficients(u, v, uc)
            m = np.minimum(0.0, u - uc)
            jac = np.zeros((u.size, 2 * nq + 1))
            jac[:, q] = -1.0
            jac[:, nq + q] = -m
            jac[:, -1] = p * (u < uc)
            blocks_j.append(jac)
            blocks_r.append(v - c - p * m)
        step, *_ = np.linalg.lstsq(np.vstack(blocks_j), -np.concatenate(blocks_r), rcond=None)
        trial = uc + float(step[-1])
        if not bounds[0] <= trial <= bounds[1]:
            break
        trial_rss = _rss_at(us, vs, trial)
        if trial_rss >= rss:
            break
        uc, rss = trial, trial_rss
    return uc, rss


SeriesLike = xr.DataArray | np.ndarray


def two_regime_fit(
    x: SeriesLike | None,
    y: SeriesLike | Mapping[str, SeriesLike | tuple[SeriesLike, SeriesLike]],
    *,
    n_boot: int = 1000,
    seed: int = 0,
    min_below: int = 3,
    min_above: int = 2,
    x_name: str = "x",
) -> xr.Dataset:
    """Fit the plateau + power-law model (module docstring) and bootstrap its break point.

    Parameters
    ----------
    x:
        The rate (e.g. Sr, or gamma0 omega in 1/s for experiments), one value per point;
        ``None`` if every series of ``y`` brings its own.
    y:
        One series, or a mapping name -> series (sharing ``x``) or name -> ``(x_q, y_q)``, for a
        joint fit with one break ``x_c`` and a plateau and slope per series. The bootstrap
        resamples the points of each series independently.
    x_name:
        Name of ``x`` used in the long names (``"Sr"`` gives ``Sr_c``).

    Returns
    -------
    xarray.Dataset
        Scalars ``x_c``, ``log10_x_c``, ``log10_x_c_se``, ``x_c_ci_low``, ``x_c_ci_high``,
        ``n_points``, ``n_boot_valid``, ``rss``; over ``quantity``: ``exponent`` (p, the
        power-law slope below ``x_c``), ``exponent_se``, ``plateau`` (``10^c``).
    """
    if isinstance(y, Mapping):
        raw = dict(y)
    else:
        raw = {(y.name if isinstance(y, xr.DataArray) and y.name else "y"): y}
    names = [str(k) for k in raw]
    us, vs, sources = [], [], []
    for key, item in raw.items():
        xq, yq = item if isinstance(item, tuple) else (x, item)
        if xq is None:
            raise AnalysisError(f"{key}: no x values given")
        xs, vals = _as_1d(xq, f"{key}: {x_name}"), _as_1d(yq, str(key))
        if vals.size != xs.size:
            raise AnalysisError(f"{key}: {vals.size} values for {xs.size} {x_name} values")
        _check_positive(xs, f"{key}: {x_name}")
        _check_positive(vals, str(key))
        us.append(np.log10(xs))
        vs.append(np.log10(vals))
        sources += [a for a in (xq, yq) if isinstance(a, xr.DataArray)]
    bounds = _break_bounds(us, min_below, min_above)
    if bounds is None:
        raise AnalysisError(
            f"two-regime fit of {', '.join(names)}: too few distinct {x_name} values; each "
            f"series needs at least {min_below} at or below the break and {min_above} at or "
            f"above it ({[np.unique(u).size for u in us]} distinct)"
        )
    uc, rss = _fit_break(us, vs, bounds)
    coef = [_coefficients(u, v, uc) for u, v in zip(us, vs, strict=True)]
    rng = np.random.default_rng(seed)
    boot_uc, boot_p = [], []
    for _ in range(n_boot):
        idx = [rng.integers(0, u.size, size=u.size) for u in us]
        bu = [u[i] for u, i in zip(us, idx, strict=True)]
        bv = [v[i] for v, i in zip(vs, idx, strict=True)]
        b_bounds = _break_bounds(bu, min_below, min_above)
        if b_bounds is None:
            continue
        b_uc, _ = _fit_break(bu, bv, b_bounds)
        boot_uc.append(b_uc)
        boot_p.append([_coefficients(u, v, b_uc)[1] for u, v in zip(bu, bv, strict=True)])
    if n_boot and len(boot_uc) < 2:
        raise AnalysisError(f"two-regime fit: fewer than 2 of {n_boot} bootstrap fits succeeded")
    buc = np.asarray(boot_uc)
    bp = np.asarray(boot_p).reshape(-1, len(names))
    se_uc = float(buc.std(ddof=1)) if buc.size > 1 else 0.0
    ci = np.percentile(10.0**buc, [2.5, 97.5]) if buc.size else np.array([np.nan, np.nan])
    xc_name = f"{x_name}_c"
    out = xr.Dataset(
        {
            "x_c": variable(10.0**uc, (), units="1", long_name=f"break point {xc_name}"),
            "log10_x_c": variable(uc, (), units="1", long_name=f"log10 {xc_name}"),
            "log10_x_c_se": variable(
                se_uc, (), units="1", long_name=f"bootstrap standard error of log10 {xc_name}"
            ),
            "x_c_ci_low": variable(
                ci[0], (), units="1", long_name=f"2.5th bootstrap percentile of {xc_name}"
            ),
            "x_c_ci_high": variable(
                ci[1], (), units="1", long_name=f"97.5th bootstrap percentile of {xc_name}"
            ),
            "exponent": variable(
                [p for _, p in coef],
                "quantity",
                units="1",
                long_name=f"power-law slope below {xc_name}",
            ),
            "exponent_se": variable(
                bp.std(axis=0, ddof=1) if bp.shape[0] > 1 else np.zeros(len(names)),
                "quantity",
                units="1",
                long_name="bootstrap standard error of the slope",
            ),
            "plateau": variable(
                [10.0**c for c, _ in coef],
                "quantity",
                units="1",
                long_name=f"plateau value above {xc_name}",
            ),
            "n_points": variable(
                sum(u.size for u in us), (), units="1", long_name="points in the fit"
            ),
            "n_boot_valid": variable(
                buc.size, (), units="1", long_name="bootstrap resamples that could be fitted"
            ),
            "rss": variable(rss, (), units="1", long_name="residual sum of squares (log10)"),
        },
        coords={"quantity": ("quantity", names)},
    )
    return finish(
        out,
        sources,
        title=f"two-regime fit: plateau above {xc_name}, power law below",
        model="log10 y = c + p min(0, log10 x - log10 x_c)",
        x_name=x_name,
        n_boot=int(n_boot),
        seed=int(seed),
        min_below=int(min_below),
        min_above=int(min_above),
    )
