"""The onset of rate dependence fitted on the master curve, and the Hamaker constant it implies.

A check of the pipeline (``sheared ingest --fit-onset``), not one of the products.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import xarray as xr

from sheared.analysis.parameters import PAPER_SR_C, PAPER_SUSPENSION, Suspension


def fit_onset(
    master: xr.Dataset,
    *,
    sr_c: float = PAPER_SR_C,
    eps2: float = PAPER_SUSPENSION.eps2_over_a2,
    n_grid: int = 1200,
) -> dict[str, Any]:
    """Fit the onset rate of the master curve and the Hamaker constant it implies.

    Model, in log-log with one onset rate r_c shared by all phi and a level P and exponent
    alpha per phi: ``ln eta*_R = ln P - alpha * min(ln(gamma0 omega / r_c), 0)``, i.e. a power
    law eta*_R ~ (gamma0 omega)^-alpha below r_c and a plateau above. Least squares in
    ln eta*_R, profiled over a grid of ln r_c; the 1-sigma interval of r_c is where the sum of
    squares stays within s^2 of its minimum (s^2 the residual variance).

    The Hamaker constant follows from Sr_c = 6 eta0 eps^2 a r_c / A (with eps^2 = ``eps2`` a^2):
    ``A = 6 eta0 eps^2 a r_c / sr_c`` (:attr:`sheared.analysis.parameters.Suspension.
    viscous_scale_j_s`), using the mean eta0 and particle radius of the series; the defaults
    are the paper's Sr_c and eps^2 / a^2 (:mod:`sheared.analysis.parameters`).

    Returns
    -------
    dict
        ``rate_c`` (1/s) with ``rate_c_low``/``rate_c_high``, ``alpha`` and ``plateau`` per phi,
        ``hamaker`` (J) with its interval, and ``n_series``.
    """
    ok = np.isfinite(master["eta_star_R"].values) & (master["eta_star_R"].values > 0)
    x = np.log(master["rate"].values[ok])
    y = np.log(master["eta_star_R"].values[ok])
    phis = master["phi"].values[ok]
    groups = sorted(set(phis.tolist()))
    if len(x) < 2 * len(groups) + 2:
        raise ValueError("too few time sweeps to fit an onset")
    grid = np.linspace(x.min(), x.max(), n_grid)

    def solve(xc: float) -> tuple[float, dict[float, tuple[float, float, float]]]:
        sse, params = 0.0, {}
        for p in groups:
            m = phis == p
            design = np.column_stack([np.ones(m.sum()), -np.minimum(x[m] - xc, 0.0)])
            coef, *_ = np.linalg.lstsq(design, y[m], rcond=None)
            r = y[m] - design @ coef
            sse += float(r @ r)
            params[p] = (float(coef[0]), float(coef[1]), float(r @ r))
        return sse, params

    sse = np.array([solve(xc)[0] for xc in grid])
    best = int(np.argmin(sse))
    dof = max(len(x) - 2 * len(groups) - 1, 1)
    s2 = sse[best] / dof
    inside = grid[sse <= sse[best] + s2]
    _, params = solve(grid[best])
    rate_c = float(np.exp(grid[best]))
    lo, hi = float(np.exp(inside.min())), float(np.exp(inside.max()))
    eta0 = float(np.mean(master["eta0"].values[ok]))
    radius = float(np.mean(master["particle_radius"].values[ok]))
    suspension = Suspension(radius_m=radius, eta0_pa_s=eta0, eps2_over_a2=eps2)
    scale = suspension.viscous_scale_j_s / sr_c
    return {
        "rate_c": rate_c,
        "rate_c_low": lo,
        "rate_c_high": hi,
        "alpha": {p: params[p][1] for p in groups},
        "plateau": {p: float(np.exp(params[p][0])) for p in groups},
        "hamaker": scale * rate_c,
        "hamaker_low": scale * lo,
        "hamaker_high": scale * hi,
        "n_series": int(ok.sum()),
        "sr_c": sr_c,
        "eps2": eps2,
    }
