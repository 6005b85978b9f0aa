"""Oscillatory and steady rheology per stress contribution (model.md §6).

Conventions (code units mu = 1, stresses in mu*gdot_ref, time in 1/gdot_ref):

* Oscillation ``gamma(t) = gamma0 sin(omega t)``, ``gdot(t) = gamma0 omega cos(omega t)``,
  period ``T = 2 pi / omega`` (``omega = 1/gamma0`` in code units, so ``gamma0 omega = 1``).
* Over ``M`` whole periods::

      eta'  = (2 / (M T)) int Sigma_xy cos(omega t) dt / (mu gamma0 omega)    (viscous)
      eta'' = (2 / (M T)) int Sigma_xy sin(omega t) dt / (mu gamma0 omega)    (elastic)
      |eta*| = sqrt(eta'^2 + eta''^2),    eta* = eta' - i eta''

  so ``eta'' > 0`` for an elastic, solid-like response ``Sigma_xy = G gamma`` (then
  ``eta'' = G / omega``, i.e. ``G' = omega eta''``, ``G'' = omega eta'``). Both are in units of
  ``mu`` (relative viscosities). They are linear in the stress, so the per-contribution values
  add up to the total.
* **Period assignment.** Sample ``t`` belongs to period ``k`` (``k = 1, 2, ...``) when
  ``(k-1) T < t <= k T`` (a relative tolerance of 1e-6 of a period absorbs round-off in the
  sample times). The sample at ``t = 0`` (the initial state) belongs to no period. A period is
  used when it is complete: its ``m`` samples are uniformly spaced by ``T/m`` (``m >= 4``), and
  ``k T`` does not exceed the last sample time (a run stopped mid-period loses only its last,
  partial period). The integral over a period is the rectangle rule ``(T/m) sum_j``, exact for
  stress harmonics below ``m - 1`` on a uniform grid. A complete period with non-uniform
  samples is an error.
* The transient is detected on the per-period ``|eta*|`` of the total stress by the MSER rule
  and the same periods are discarded for every contribution; means and errors are batch means
  (see :mod:`sheared.analysis.stats`).

Steady shear: ``eta_r = Sigma_xy / (mu gdot)``, ``N1 = Sigma_xx - Sigma_yy``,
``N2 = Sigma_yy - Sigma_zz``, ``Pi = -tr(Sigma)/3`` (stresses in mu*gdot_ref), averaged over
strain bins of width ``bin_strain`` (samples with accumulated strain in ``((k-1) w, k w]``),
the start-up transient cut by MSER on the total ``eta_r`` of the bins.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from sheared.analysis._common import (
    CONTRIBUTIONS_WITH_TOTAL,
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
    stress_array,
    variable,
)
from sheared.analysis.stats import BlockEstimate, batch_means, steady_state_mean

#: Relative tolerance (fraction of a period or bin) for assigning samples.
_TIME_TOL = 1e-6
#: Fewest samples per period for an exact projection of the fundamental.
MIN_SAMPLES_PER_PERIOD = 4


def _with_total(values: np.ndarray) -> np.ndarray:
    """Append the sum over the contribution axis (the last axis) as a fifth entry."""
    return np.concatenate([values, values.sum(axis=-1, keepdims=True)], axis=-1)


def _oscillation_parameters(ds: xr.Dataset) -> tuple[float, float, float]:
    what = "the oscillatory rheology"
    gamma0 = run_float(ds, "gamma0", what)
    omega = run_float(ds, "omega", what)
    if gamma0 <= 0 or omega <= 0:
        raise AnalysisError(f"{run_source(ds)}: gamma0 = {gamma0}, omega = {omega} must be > 0")
    period = 2 * np.pi / omega
    if "period" in ds.attrs:
        stated = run_float(ds, "period", what)
        if abs(stated - period) > 1e-6 * period:
            raise AnalysisError(
                f"{run_source(ds)}: attribute period = {stated} differs from 2 pi / omega = "
                f"{period}"
            )
    return gamma0, omega, period


def _assign_periods(ds: xr.Dataset, period: float) -> tuple[np.ndarray, np.ndarray]:
    """Period index of every sample (0 = none) and the numbers of the complete periods.

    A run file that records its schedule (attribute ``samples_per_period``, written by the
    simulation) is split by it; older files and synthetic ones are split by their time stamps.
    """
    t = np.asarray(ds["time"].values, dtype=float)
    if t.size == 0:
        raise AnalysisError(f"{run_source(ds)}: no stress samples")
    if np.any(np.diff(t) <= 0):
        raise AnalysisError(f"{run_source(ds)}: sample times are not strictly increasing")
    per_period = int(ds.attrs.get("samples_per_period", 0))
    if per_period > 0:
        return _periods_of_schedule(ds, t, period, per_period)
    k = np.ceil(t / period - _TIME_TOL).astype(np.int64)
    last_full = int(np.floor(t[-1] / period + _TIME_TOL))
    k[(k < 1) | (k > last_full)] = 0
    if last_full < 1:
        raise AnalysisError(
            f"{run_source(ds)}: the samples cover {t[-1] / period:.3g} periods, "
            "no whole period to project on"
        )
    counts = np.bincount(k, minlength=last_full + 1)
    # Uniform spacing inside each period: consecutive samples of the same period must be
    # T/m apart, m being that period's sample count.
    same = (k[1:] == k[:-1]) & (k[1:] > 0)
    gaps = np.diff(t)[same]
    expected = period / np.maximum(counts[k[1:][same]], 1)
    bad = np.abs(gaps - expected) > _TIME_TOL * period
    complete = np.ones(last_full + 1, dtype=bool)
    complete[0] = False
    complete[np.unique(k[1:][same][bad])] = False
    complete[counts < MIN_SAMPLES_PER_PERIOD] = False
    numbers = np.flatnonzero(complete)
    broken = np.setdiff1d(np.arange(1, last_full + 1), numbers)
    if broken.size:
        raise AnalysisError(
            f"{run_source(ds)}: period(s) {broken[:5].tolist()} are not sampled uniformly "
            f"with at least {MIN_SAMPLES_PER_PERIOD} samples; the projection needs whole, "
            "uniformly sampled periods"
        )
    return k, numbers


def _periods_of_schedule(
    ds: xr.Dataset, t: np.ndarray, period: float, per_period: int
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_assign_periods` for a recorded schedule: sample s (from 0) is taken at
    (s + 1) T / m and belongs to period s // m + 1."""
    sample = np.arange(t.size)
    off = np.flatnonzero(np.abs(t - (sample + 1) * (period / per_period)) > _TIME_TOL * period)
    if off.size:
        raise AnalysisError(
            f"{run_source(ds)}: sample {int(off[0])} is not at the instant of the "
            f"recorded schedule ({per_period} samples per period)"
        )
    if per_period < MIN_SAMPLES_PER_PERIOD:
        raise AnalysisError(
            f"{run_source(ds)}: {per_period} samples per period; the projection needs at least "
            f"{MIN_SAMPLES_PER_PERIOD}"
        )
    last_full = t.size // per_period
    if last_full < 1:
        raise AnalysisError(
            f"{run_source(ds)}: the samples cover {t[-1] / period:.3g} periods, "
            "no whole period to project on"
        )
    k = sample // per_period + 1
    k[k > last_full] = 0
    return k, np.arange(1, last_full + 1)


def _check_strain(ds: xr.Dataset, gamma0: float, omega: float) -> None:
    if "strain" not in ds.variables:
        return
    t = np.asarray(ds["time"].values, dtype=float)
    expected = gamma0 * np.sin(omega * t)
    err = float(np.max(np.abs(np.asarray(ds["strain"].values) - expected)))
    if err > 1e-6 * gamma0 + 1e-12:
        raise AnalysisError(
            f"{run_source(ds)}: strain deviates from gamma0 sin(omega t) by {err:.3g}: the "
            "projection assumes the time origin of docs/run_file.md"
        )


def oscillatory_periods(run: RunLike) -> xr.Dataset:
    """Period-by-period ``eta'``, ``eta''`` and ``|eta*|`` of every stress contribution.

    Parameters
    ----------
    run:
        An oscillatory run (dataset or path).

    Returns
    -------
    xarray.Dataset
        Dims ``(period, contribution)``; ``contribution`` holds ``stk, lub, ctt, vdw, total``;
        coordinates ``period`` (1, 2, ...), ``period_end_time``, ``gamma_tot``
        (``4 gamma0 k`` at the end of period ``k``) and ``extrapolated`` (True for a period
        that period skipping extrapolated: its values are NaN). Values in units of mu.
    """
    ds = open_run(run)
    require_protocol(ds, "oscillatory", "the oscillatory rheology")
    require(ds, ["time", "stress"], "the oscillatory rheology")
    gamma0, omega, period = _oscillation_parameters(ds)
    _check_strain(ds, gamma0, omega)
    k, numbers = _assign_periods(ds, period)
    sxy = np.asarray(stress_array(ds).sel(component="xy").values, dtype=float)
    t = np.asarray(ds["time"].values, dtype=float)
    use = k > 0
    n_per = np.bincount(k[use], minlength=numbers.max() + 1)[numbers].astype(float)
    index = np.searchsorted(numbers, k[use])
    proj = {}
    for name, weight in (("cos", np.cos(omega * t[use])), ("sin", np.sin(omega * t[use]))):
        sums = np.stack(
            [
                np.bincount(index, weights=sxy[use, c] * weight, minlength=numbers.size)
                for c in range(sxy.shape[1])
            ],
            axis=1,
        )
        # (2/T) * (T/m) * sum = (2/m) * sum, per unit peak rate gamma0*omega.
        proj[name] = _with_total(2.0 * sums / n_per[:, None] / (gamma0 * omega))
    eta_p, eta_pp = proj["cos"], proj["sin"]
    eta_abs = np.hypot(eta_p, eta_pp)
    skipped = extrapolated_periods(ds, int(numbers.max()))[numbers - 1]
    coords = {
        "period": coordinate(numbers, "period", units="1", long_name="oscillation period number"),
        "extrapolated": coordinate(
            skipped,
            "period",
            units="1",
            long_name="period extrapolated by period skipping, not simulated (values NaN)",
        ),
        "contribution": ("contribution", list(CONTRIBUTIONS_WITH_TOTAL)),
        "period_end_time": coordinate(
            numbers * period, "period", units="1/gdot_ref", long_name="time at the period's end"
        ),
        "gamma_tot": coordinate(
            4.0 * gamma0 * numbers,
            "period",
            units="1",
            long_name="accumulated strain 4 gamma0 n_cyc at the period's end",
        ),
    }
    dims = ("period", "contribution")
    out = xr.Dataset(
        {
            "eta_prime": variable(
                eta_p,
                dims,
                units="mu",
                long_name="dynamic viscosity eta' (in phase with the rate) per period",
            ),
            "eta_double_prime": variable(
                eta_pp,
                dims,
                units="mu",
                long_name="elastic viscosity eta'' (in phase with the strain) per period",
            ),
            "eta_abs": variable(
                eta_abs, dims, units="mu", long_name="|eta*| = sqrt(eta'^2 + eta''^2) per period"
            ),
        },
        coords=coords,
    )
    return finish(
        out,
        ds,
        title="oscillatory rheology, period by period",
        period_assignment="sample t belongs to period k when (k-1) T < t <= k T",
        eta_convention=(
            "eta' = (2/(M T)) int Sigma_xy cos(omega t) dt/(gamma0 omega); eta'' same with "
            "sin(omega t), positive for an elastic response; |eta*| = sqrt(eta'^2+eta''^2)"
        ),
    )


def _estimate_vars(
    prefix: str, est: dict[str, BlockEstimate], units: str, long_name: str
) -> dict[str, xr.DataArray]:
    """Mean, standard error and 95 % half-width variables over contributions."""
    names = list(CONTRIBUTIONS_WITH_TOTAL)
    coords = {"contribution": ("contribution", names)}
    get = {
        "": ([est[c].mean for c in names], long_name),
        "_se": ([est[c].se for c in names], f"standard error of {long_name} (batch means)"),
        "_ci95": (
            [est[c].ci95 for c in names],
            f"95% confidence half-width of {long_name} (Student t over blocks)",
        ),
    }
    return {
        f"{prefix}{suffix}": variable(
            np.asarray(vals), "contribution", units=units, long_name=text, coords=coords
        )
        for suffix, (vals, text) in get.items()
    }


def oscillatory_rheology(run: RunLike, *, discard_periods: int | None = None) -> xr.Dataset:
    """Period series plus steady-state ``eta'``, ``eta''`` and ``|eta*|`` with error bars.

    Parameters
    ----------
    run:
        An oscillatory run.
    discard_periods:
        Periods to drop as the transient; ``None`` (default) detects them by the MSER rule on
        the total ``|eta*|`` series.

    Returns
    -------
    xarray.Dataset
        The variables of :func:`oscillatory_periods` plus, per contribution, ``eta_prime_mean``,
        ``eta_prime_mean_se``, ``eta_prime_mean_ci95`` and the same for ``eta_double_prime``
        and ``eta_abs``; scalars ``transient_periods``, ``transient_at_limit``,
        ``n_periods_used``, ``n_blocks``, ``block_size``. ``|eta*|`` is
        ``sqrt(<eta'>^2 + <eta''>^2)``; its error is the batch-means error of the per-period
        linearisation ``(<eta'> eta'_k + <eta''> eta''_k) / |eta*|`` (the delta method,
        covariance included).
    """
    ds = open_run(run)
    every = oscillatory_periods(ds)
    # Only simulated periods enter the estimates: a run that skipped periods contributes the
    # periods it simulated, in order (the transient cut and the blocks count those).
    series = every.isel(period=~every["extrapolated"].values)
    src = run_source(ds)
    total_abs = series["eta_abs"].sel(contribution="total").values
    cut = steady_state_mean(total_abs, discard=discard_periods, what=f"{src}: |eta*| period series")
    d = cut.discarded
    est: dict[str, dict[str, BlockEstimate]] = {"eta_prime": {}, "eta_double_prime": {}}
    abs_est: dict[str, BlockEstimate] = {}
    for c in CONTRIBUTIONS_WITH_TOTAL:
        x1 = series["eta_prime"].sel(contribution=c).values[d:]
        x2 = series["eta_double_prime"].sel(contribution=c).values[d:]
        e1 = batch_means(x1, what=f"{src}: eta' ({c})")
        e2 = batch_means(x2, what=f"{src}: eta'' ({c})")
        est["eta_prime"][c], est["eta_double_prime"][c] = e1, e2
        modulus = float(np.hypot(e1.mean, e2.mean))
        if modulus > 0:
            lin = batch_means((e1.mean * x1 + e2.mean * x2) / modulus, what=f"{src}: |eta*| ({c})")
            se, ci = lin.se, lin.ci95
        else:
            se, ci = float(np.hypot(e1.se, e2.se)), float(np.hypot(e1.ci95, e2.ci95))
        abs_est[c] = BlockEstimate(modulus, se, ci, e1.n_values, e1.n_blocks, e1.block_size)
    out = every.copy()
    out.update(_estimate_vars("eta_prime_mean", est["eta_prime"], "mu", "mean eta'"))
    out.update(_estimate_vars("eta_double_prime_mean", est["eta_double_prime"], "mu", "mean eta''"))
    out.update(_estimate_vars("eta_abs_mean", abs_est, "mu", "|eta*| of the mean eta', eta''"))
    ref = abs_est["total"]
    out.update(_bookkeeping(d, cut.at_limit, ref, "periods"))
    return finish(
        out,
        ds,
        title="oscillatory rheology",
        transient_rule="MSER (White 1997) on the total |eta*| per period; same cut for all",
        block_rule="batch means, block size max(1, n // 10), Student t 95% interval",
    )


def _bookkeeping(
    discarded: int, at_limit: bool, est: BlockEstimate, unit_name: str, key: str = "periods"
) -> dict[str, xr.DataArray]:
    return {
        f"transient_{key}": variable(
            discarded, (), units="1", long_name=f"leading {unit_name} discarded as transient"
        ),
        "transient_at_limit": variable(
            np.int8(at_limit),
            (),
            units="1",
            long_name="1 if the MSER cut hit its limit (steady state may not be reached)",
        ),
        f"n_{key}_used": variable(
            est.n_values, (), units="1", long_name=f"{unit_name} after the transient"
        ),
        "n_blocks": variable(est.n_blocks, (), units="1", long_name="blocks of the batch means"),
        "block_size": variable(
            est.block_size, (), units="1", long_name=f"{unit_name} per block of the batch means"
        ),
    }


def steady_rheology(
    run: RunLike, *, bin_strain: float = 0.5, discard_bins: int | None = None
) -> xr.Dataset:
    """``eta_r``, ``N1``, ``N2`` and ``Pi`` per contribution after the start-up transient.

    Parameters
    ----------
    run:
        A steady-shear run.
    bin_strain:
        Width of the strain bins whose means form the series (strain units).
    discard_bins:
        Bins to drop as the start-up transient; ``None`` uses MSER on the total ``eta_r``.

    Returns
    -------
    xarray.Dataset
        Bin series ``eta_r``, ``N1``, ``N2``, ``Pi`` with dims ``(strain_bin, contribution)``
        and, per contribution, ``<name>_mean``, ``<name>_mean_se``, ``<name>_mean_ci95``;
        scalars ``transient_bins``, ``transient_at_limit``, ``n_bins_used``, ``n_blocks``,
        ``block_size``.
        ``eta_r`` in units of mu; ``N1``, ``N2``, ``Pi`` in mu*gdot_ref.
    """
    ds = open_run(run)
    src = run_source(ds)
    require_protocol(ds, "steady", "the steady rheology")
    require(ds, ["time", "stress"], "the steady rheology")
    if not bin_strain > 0:
        raise AnalysisError(f"{src}: bin_strain must be positive, got {bin_strain}")
    stress = stress_array(ds)
    if "strain_total" in ds.variables:
        strain = np.asarray(ds["strain_total"].values, dtype=float)
    else:
        strain = np.asarray(ds["time"].values, dtype=float)
    rate = np.asarray(ds["gamma_dot"].values, dtype=float) if "gamma_dot" in ds else None
    if rate is not None and np.any(rate <= 0):
        raise AnalysisError(f"{src}: gamma_dot must be positive in steady shear")
    k = np.ceil(strain / bin_strain - _TIME_TOL).astype(np.int64)
    n_bins = int(np.floor(strain[-1] / bin_strain + _TIME_TOL))
    k[(k < 1) | (k > n_bins)] = 0
    counts = np.bincount(k, minlength=n_bins + 1)
    if n_bins < 1 or np.any(counts[1:] == 0):
        raise AnalysisError(
            f"{src}: strain bins of {bin_strain} without samples (strain reached "
            f"{strain[-1]:.3g}); choose a larger bin_strain"
        )
    s = {str(c): np.asarray(stress.sel(component=c).values, float) for c in stress.component.values}
    divisor = rate[:, None] if rate is not None else 1.0
    inst = {
        "eta_r": s["xy"] / divisor,
        "N1": s["xx"] - s["yy"],
        "N2": s["yy"] - s["zz"],
        "Pi": -(s["xx"] + s["yy"] + s["zz"]) / 3.0,
    }
    use = k > 0
    binned = {}
    for name, values in inst.items():
        sums = np.stack(
            [
                np.bincount(k[use] - 1, weights=values[use, c], minlength=n_bins)
                for c in range(values.shape[1])
            ],
            axis=1,
        )
        binned[name] = _with_total(sums / counts[1:, None])
    cut = steady_state_mean(
        binned["eta_r"][:, -1], discard=discard_bins, what=f"{src}: eta_r strain-bin series"
    )
    d = cut.discarded
    meta = {
        "eta_r": ("mu", "relative viscosity Sigma_xy/(mu gdot)"),
        "N1": ("mu*gdot_ref", "first normal stress difference Sigma_xx - Sigma_yy"),
        "N2": ("mu*gdot_ref", "second normal stress difference Sigma_yy - Sigma_zz"),
        "Pi": ("mu*gdot_ref", "particle pressure -tr(Sigma)/3"),
    }
    numbers = np.arange(1, n_bins + 1)
    out = xr.Dataset(
        coords={
            "strain_bin": coordinate(numbers, "strain_bin", units="1", long_name="strain bin"),
            "bin_end_strain": coordinate(
                numbers * bin_strain, "strain_bin", units="1", long_name="strain at bin end"
            ),
            "contribution": ("contribution", list(CONTRIBUTIONS_WITH_TOTAL)),
        }
    )
    ref = None
    for name, (units, text) in meta.items():
        out[name] = variable(
            binned[name], ("strain_bin", "contribution"), units=units, long_name=f"{text}, bin mean"
        )
        est = {
            c: batch_means(binned[name][d:, i], what=f"{src}: {name} ({c})")
            for i, c in enumerate(CONTRIBUTIONS_WITH_TOTAL)
        }
        out.update(_estimate_vars(f"{name}_mean", est, units, f"mean {text}"))
        ref = est["total"]
    assert ref is not None
    out.update(_bookkeeping(d, cut.at_limit, ref, "strain bins", key="bins"))
    return finish(
        out,
        ds,
        title="steady-shear rheology",
        bin_strain=float(bin_strain),
        bin_assignment="sample with accumulated strain s belongs to bin k when (k-1) w < s <= k w",
        transient_rule="MSER (White 1997) on the total eta_r of the strain bins",
        block_rule="batch means, block size max(1, n // 10), Student t 95% interval",
    )
