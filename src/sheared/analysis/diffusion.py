"""Stroboscopic mean-square displacements and effective diffusivities (docs/claims.md).

Definition: ``D_i = <(Delta_i / a)^2> / (2 gamma_tot)`` with ``Delta_i`` the displacement along
``i`` between stroboscopic frames (zero box strain, once per period) and
``gamma_tot = 4 gamma0 n_cyc`` the accumulated strain over the ``n_cyc`` periods separating
them. Conventions fixed here:

* ``a = a_1 = 1`` (code units) for every particle by default (``length="a_1"``);
  ``length="a_i"`` divides each particle's displacement by its own radius instead.
* Positions are unwrapped with the plain minimum image between consecutive frames; a step
  longer than 0.45 L makes the unwrapping ambiguous and is an error.
* Transient: MSER on the per-period mean-square step ``<|Delta_k|^2>``; frames before the cut
  are dropped (``discard_periods`` overrides).
* MSD: average over particles and over all time origins of the retained ``K`` periods, for lags
  ``1..K`` periods.
* **Fit range rule**: lags ``l_lo..l_hi`` periods with ``l_lo = max(1, ceil(K/10))`` (skips the
  short-time, sub-diffusive part) and ``l_hi = floor(K/2)`` (keeps at least ``K/2`` time
  origins per lag); at least 3 lags are needed, i.e. ``K >= 6``.
* ``D_i`` = half the least-squares slope of ``MSD_i`` against ``gamma_tot`` over the fit range
  (an intercept absorbs a short-time offset). The uncertainty is a bootstrap over particles
  (whole trajectories resampled, so the correlation of overlapping time windows is kept),
  with a seeded generator.
* No drift is removed by default (the paper's definition); ``remove_drift=True`` subtracts the
  mean displacement of all particles frame by frame.
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from sheared.analysis._common import (
    AXES,
    AnalysisError,
    RunLike,
    coordinate,
    extrapolated_periods,
    finish,
    open_run,
    require,
    require_protocol,
    run_float,
    run_source,
    variable,
)
from sheared.analysis.geometry import unwrap
from sheared.analysis.stats import mser_truncation

#: Fewest lags in the diffusivity fit.
MIN_FIT_LAGS = 3
#: Largest frame-to-frame step, as a fraction of the box, accepted by the unwrapping.
MAX_STEP_FRACTION = 0.45


def _msd_per_particle(path: np.ndarray) -> np.ndarray:
    """MSD over all time origins, per particle and direction, for lags ``1..n-1``.

    ``path`` is ``(n_frames, ...)``; returns ``(n_frames - 1, ...)``. Uses the FFT form
    ``MSD(m) = S1(m) - 2 S2(m)`` so long runs cost ``O(n log n)`` rather than ``O(n^2)``.
    """
    x = path - path[:1]
    n = x.shape[0]
    sq = x**2
    prefix = np.concatenate([np.zeros_like(sq[:1]), np.cumsum(sq, axis=0)])
    lags = np.arange(1, n)
    total = prefix[-1]
    # sum_{k=0}^{n-m-1} x_k^2 + sum_{k=m}^{n-1} x_k^2
    s1 = prefix[n - lags] + (total - prefix[lags])
    size = 1 << (2 * n - 1).bit_length()
    f = np.fft.rfft(x, n=size, axis=0)
    acf = np.fft.irfft(f * np.conj(f), n=size, axis=0)[1:n]
    counts = (n - lags).reshape((-1,) + (1,) * (x.ndim - 1))
    return np.maximum((s1 - 2.0 * acf) / counts, 0.0)


def _fit_slopes(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Least-squares slopes of ``y`` against ``x`` along axis -2 (``y``: ``(..., lag, xyz)``)."""
    xc = x - x.mean()
    yc = y - y.mean(axis=-2, keepdims=True)
    return np.einsum("l,...lk->...k", xc, yc) / np.dot(xc, xc)


def fit_range(n_periods: int) -> tuple[int, int]:
    """Lags (in periods) of the linear-regime fit for ``n_periods`` retained periods."""
    lo = max(1, math.ceil(n_periods / 10))
    hi = n_periods // 2
    return lo, hi


def stroboscopic_displacements(run: RunLike) -> xr.Dataset:
    """Unwrapped positions and per-period steps of an oscillatory run.

    In a run that skipped periods (``period_extrapolated``) the frames inside a jump are NaN,
    and so are their positions here and the steps into and out of them; the step of every
    simulated period is its simulated displacement (from the previous frame, which is the
    jump's result after a jump).

    Returns
    -------
    xarray.Dataset
        ``unwrapped_positions`` (frame, particle, xyz) and ``steps`` (period, particle, xyz),
        in a_1, with ``gamma_tot`` on ``frame``.
    """
    ds = open_run(run)
    src = run_source(ds)
    what = "stroboscopic displacements"
    require_protocol(ds, "oscillatory", what)
    require(ds, ["positions", "frame_strain_total"], what)
    box = run_float(ds, "box_length", what)
    pos = np.asarray(ds["positions"].values, dtype=float)
    if pos.ndim != 3 or pos.shape[0] < 2 or pos.shape[2] != 3:
        raise AnalysisError(
            f"{src}: cannot compute {what}: positions have shape {pos.shape}, need at least "
            "two frames of (particle, xyz)"
        )
    path, steps = unwrap(pos, box)
    # an extrapolated period's step is the jump's prediction, never a simulated displacement
    steps[extrapolated_periods(ds, steps.shape[0])] = np.nan
    biggest = float(np.nanmax(np.abs(steps))) if np.isfinite(steps).any() else 0.0
    if biggest > MAX_STEP_FRACTION * box:
        raise AnalysisError(
            f"{src}: a stroboscopic step of {biggest:.3g} a_1 exceeds {MAX_STEP_FRACTION} L; the "
            "minimum-image unwrapping is ambiguous"
        )
    gtot = np.asarray(ds["frame_strain_total"].values, dtype=float)
    increments = np.diff(gtot)
    if np.any(increments <= 0) or np.ptp(increments) > 1e-6 * increments.mean():
        raise AnalysisError(f"{src}: frames are not equally spaced in accumulated strain")
    n_frames = pos.shape[0]
    out = xr.Dataset(
        {
            "unwrapped_positions": variable(
                path,
                ("frame", "particle", "xyz"),
                units="a_1",
                long_name="unwrapped stroboscopic positions",
            ),
            "steps": variable(
                steps,
                ("period", "particle", "xyz"),
                units="a_1",
                long_name="stroboscopic displacement over each period",
            ),
        },
        coords={
            "frame": coordinate(np.arange(n_frames), "frame", units="1", long_name="frame"),
            "period": coordinate(
                np.arange(1, n_frames), "period", units="1", long_name="oscillation period number"
            ),
            "xyz": ("xyz", list(AXES)),
            "frame_gamma_tot": coordinate(
                gtot, "frame", units="1", long_name="accumulated strain at the frame"
            ),
        },
    )
    return finish(out, ds, title="stroboscopic displacements")


def diffusivity(
    run: RunLike,
    *,
    discard_periods: int | None = None,
    length: str = "a_1",
    remove_drift: bool = False,
    n_boot: int = 200,
    seed: int = 0,
) -> xr.Dataset:
    """MSD curve and effective diffusivities ``D_x, D_y, D_z`` with bootstrap errors.

    Parameters
    ----------
    run:
        An oscillatory run with stroboscopic positions.
    discard_periods:
        Leading periods to drop; ``None`` applies the MSER rule (module docstring).
    length:
        ``"a_1"`` (default, ``Delta / a_1``) or ``"a_i"`` (each particle's own radius).
    remove_drift:
        Subtract the mean displacement of all particles at each frame.
    n_boot, seed:
        Bootstrap resamples over particles and the seed of ``numpy.random.default_rng``.

    Returns
    -------
    xarray.Dataset
        ``msd`` (lag, xyz) in a^2, ``running_D`` = ``msd / (2 gamma_tot)`` (lag, xyz),
        ``D`` (xyz) with ``D_se`` and ``D_ci_low``/``D_ci_high`` (95 % percentile bootstrap),
        all in a^2 per unit accumulated strain; scalars ``transient_periods``,
        ``n_periods_used``, ``fit_lag_min``, ``fit_lag_max``, ``max_step``.
    """
    ds = open_run(run)
    src = run_source(ds)
    disp = stroboscopic_displacements(ds)
    path = disp["unwrapped_positions"].values
    if np.isnan(path).any():
        raise AnalysisError(
            f"{src}: cannot compute a diffusivity: the run skipped periods "
            "(integrator.period_skipping; see period_extrapolated), and the MSD over all time "
            "origins needs every frame simulated; use a run without period skipping"
        )
    steps = disp["steps"].values
    if length == "a_i":
        require(ds, ["radius"], "a diffusivity scaled by each radius")
        scale = np.asarray(ds["radius"].values, dtype=float)[None, :, None]
    elif length == "a_1":
        scale = 1.0
    else:
        raise ValueError(f"length must be 'a_1' or 'a_i', got {length!r}")
    n_per = steps.shape[0]
    if discard_periods is None:
        if n_per < 2 * MIN_FIT_LAGS:
            d = 0
        else:
            d = mser_truncation(np.mean(np.sum(steps**2, axis=-1), axis=-1), min_keep=6)
    else:
        d = int(discard_periods)
        if not 0 <= d < n_per:
            raise AnalysisError(f"{src}: cannot discard {d} of {n_per} periods")
    k = n_per - d
    lo, hi = fit_range(k)
    if hi - lo + 1 < MIN_FIT_LAGS:
        raise AnalysisError(
            f"{src}: a diffusivity fit needs at least {2 * MIN_FIT_LAGS} periods after the "
            f"transient, this run has {k} ({n_per} recorded, {d} discarded)"
        )
    traj = path[d:] / scale
    if remove_drift:
        traj = traj - traj.mean(axis=1, keepdims=True)
    msd_p = _msd_per_particle(traj)  # (lag, particle, xyz)
    gtot = disp["frame_gamma_tot"].values
    lag_strain = (gtot[1] - gtot[0]) * np.arange(1, k + 1)
    msd = msd_p.mean(axis=1)
    sel = slice(lo - 1, hi)
    D = _fit_slopes(lag_strain[sel], msd[sel]) / 2.0
    rng = np.random.default_rng(seed)
    n_part = msd_p.shape[1]
    counts = rng.multinomial(n_part, np.full(n_part, 1.0 / n_part), size=n_boot)
    fit_block = msd_p[sel]  # (lag, particle, xyz)
    boot = np.einsum("bp,lpk->blk", counts, fit_block) / n_part
    D_boot = _fit_slopes(lag_strain[sel], boot) / 2.0
    unit = "a_1^2" if length == "a_1" else "a_i^2"
    coords = {
        "lag": coordinate(np.arange(1, k + 1), "lag", units="1", long_name="lag in periods"),
        "lag_gamma_tot": coordinate(
            lag_strain, "lag", units="1", long_name="accumulated strain 4 gamma0 n_cyc of the lag"
        ),
        "n_origins": coordinate(
            k + 1 - np.arange(1, k + 1), "lag", units="1", long_name="time origins per lag"
        ),
        "xyz": ("xyz", list(AXES)),
    }
    out = xr.Dataset(
        {
            "msd": variable(
                msd,
                ("lag", "xyz"),
                units=unit,
                long_name="stroboscopic mean-square displacement <(Delta_i/a)^2>",
            ),
            "running_D": variable(
                msd / (2.0 * lag_strain[:, None]),
                ("lag", "xyz"),
                units=unit,
                long_name="<(Delta_i/a)^2> / (2 gamma_tot) at each lag",
            ),
            "D": variable(
                D,
                "xyz",
                units=unit,
                long_name="effective diffusivity D_i (half the MSD slope in gamma_tot)",
            ),
            "D_se": variable(
                D_boot.std(axis=0, ddof=1),
                "xyz",
                units=unit,
                long_name="standard error of D_i (bootstrap over particles)",
            ),
            "D_ci_low": variable(
                np.percentile(D_boot, 2.5, axis=0),
                "xyz",
                units=unit,
                long_name="2.5th percentile of the bootstrap D_i",
            ),
            "D_ci_high": variable(
                np.percentile(D_boot, 97.5, axis=0),
                "xyz",
                units=unit,
                long_name="97.5th percentile of the bootstrap D_i",
            ),
            "transient_periods": variable(
                d, (), units="1", long_name="leading periods discarded as transient"
            ),
            "n_periods_used": variable(k, (), units="1", long_name="periods after the transient"),
            "fit_lag_min": variable(lo, (), units="1", long_name="first lag (periods) of the fit"),
            "fit_lag_max": variable(hi, (), units="1", long_name="last lag (periods) of the fit"),
            "max_step": variable(
                float(np.max(np.abs(steps))),
                (),
                units="a_1",
                long_name="largest stroboscopic step component (unwrapping check)",
            ),
        },
        coords=coords,
    )
    return finish(
        out,
        ds,
        title="stroboscopic diffusivity",
        length_scale=length,
        remove_drift=str(remove_drift).lower(),
        n_boot=int(n_boot),
        seed=int(seed),
        transient_rule="MSER on the per-period mean-square step",
        fit_rule="lags ceil(K/10)..floor(K/2) periods; D = slope/2 of MSD vs gamma_tot",
    )
