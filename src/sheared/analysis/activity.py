"""Fraction of active particles per period and its long-time mean <f_a^inf>.

Three definitions (docs/claims.md):

* ``"contact"`` (primary, used for Fig. 4b): a particle is active in period ``k`` when it had at
  least one contact (``h < 0``) at any step of the period: the run's ``active`` flags.
* ``"displacement"``: a particle is active in period ``k`` when its stroboscopic displacement
  ``|Delta_k| / a`` over the period exceeds ``threshold`` (default 0.1; ``a = a_1`` unless
  ``length="a_i"``).
* ``"gap"``: a particle is active in period ``k`` when its smallest surface gap to any neighbour
  during the period (the run's ``closest_gap``) fell below ``threshold`` (a_1; default 0, which
  is the contact definition; ``h_inner`` or ``eps`` count near-contacts too). Runs written
  before ``closest_gap`` was recorded have only the contact definition.

``f_a(k)`` is the fraction of the ``N`` particles active in period ``k``. ``<f_a^inf>`` is the
batch-means average of ``f_a(k)`` after the transient cut by MSER on ``f_a(k)``
(:mod:`sheared.analysis.stats`).
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from sheared.analysis._common import (
    AnalysisError,
    RunLike,
    coordinate,
    extrapolated_periods,
    finish,
    open_run,
    require,
    require_protocol,
    run_source,
    variable,
)
from sheared.analysis.diffusion import stroboscopic_displacements
from sheared.analysis.stats import steady_state_mean

DEFAULT_DISPLACEMENT_THRESHOLD = 0.1
DEFAULT_GAP_THRESHOLD = 0.0


def _threshold(definition: str, threshold: float | None) -> float:
    if threshold is not None:
        return float(threshold)
    return DEFAULT_GAP_THRESHOLD if definition == "gap" else DEFAULT_DISPLACEMENT_THRESHOLD


def active_flags(
    run: RunLike,
    *,
    definition: str = "contact",
    threshold: float | None = None,
    length: str = "a_1",
) -> xr.DataArray:
    """Per-period, per-particle activity flags ``(period, particle)`` (int8, 0/1).

    ``threshold``: the displacement (in ``length``) or gap (a_1) threshold of the definition;
    None takes its default (0.1 and 0)."""
    ds = open_run(run)
    threshold = _threshold(definition, threshold)
    if definition == "contact":
        require(ds, ["active"], "the active fraction")
        flags = np.asarray(ds["active"].values)
        if flags.ndim != 2:
            raise AnalysisError(f"{run_source(ds)}: active has shape {flags.shape}")
        long_name = "1 if the particle had a contact (h < 0) during the period"
    elif definition == "displacement":
        disp = stroboscopic_displacements(ds)
        steps = disp["steps"].values
        if length == "a_i":
            require(ds, ["radius"], "a displacement threshold in units of each radius")
            steps = steps / np.asarray(ds["radius"].values, dtype=float)[None, :, None]
        elif length != "a_1":
            raise ValueError(f"length must be 'a_1' or 'a_i', got {length!r}")
        flags = np.linalg.norm(steps, axis=-1) > threshold
        long_name = f"1 if the stroboscopic displacement over the period exceeds {threshold} a"
    elif definition == "gap":
        require(ds, ["closest_gap"], "the active fraction by a gap threshold")
        closest = np.asarray(ds["closest_gap"].values, dtype=float)
        # NaN (extrapolated periods) compares False; active_fraction masks those periods
        flags = closest < threshold
        long_name = f"1 if the particle came within h < {threshold:g} a_1 during the period"
    else:
        raise ValueError(
            f"definition must be 'contact', 'displacement' or 'gap', got {definition!r}"
        )
    n_per = flags.shape[0]
    return variable(
        flags.astype(np.int8),
        ("period", "particle"),
        units="1",
        long_name=long_name,
        coords={
            "period": coordinate(
                np.arange(1, n_per + 1), "period", units="1", long_name="oscillation period number"
            )
        },
    )


def active_fraction(
    run: RunLike,
    *,
    definition: str = "contact",
    threshold: float | None = None,
    length: str = "a_1",
    discard_periods: int | None = None,
) -> xr.Dataset:
    """Period series ``f_a`` and long-time mean ``f_a_inf`` with batch-means error bar.

    ``f_a`` is NaN in periods that period skipping extrapolated (``period_extrapolated``);
    the transient cut and the mean count only the simulated periods.

    Returns
    -------
    xarray.Dataset
        ``f_a`` (period); scalars ``f_a_inf``, ``f_a_inf_se``, ``f_a_inf_ci95``,
        ``transient_periods``, ``transient_at_limit``, ``n_periods_used``; attribute
        ``definition``.
    """
    ds = open_run(run)
    require_protocol(ds, "oscillatory", "the active fraction")
    threshold = _threshold(definition, threshold)
    flags = active_flags(ds, definition=definition, threshold=threshold, length=length)
    fa = flags.values.mean(axis=1)
    # Periods that period skipping extrapolated are unknown (NaN), as are, by displacement,
    # the periods without a stroboscopic step; the long-time mean uses the others, in order.
    unknown = extrapolated_periods(ds, fa.size)
    if definition == "displacement":
        steps = stroboscopic_displacements(ds)["steps"].values
        unknown = unknown | np.isnan(steps).any(axis=(1, 2))
    fa = np.where(unknown, np.nan, fa)
    src = run_source(ds)
    cut = steady_state_mean(fa[~unknown], discard=discard_periods, what=f"{src}: f_a period series")
    est = cut.estimate
    label = {
        "contact": "contact",
        "displacement": f"displacement > {threshold} a",
        "gap": f"gap < {threshold:g} a_1",
    }[definition]
    out = xr.Dataset(
        {
            "f_a": variable(
                fa, "period", units="1", long_name=f"fraction of active particles ({label})"
            ),
            "f_a_inf": variable(
                est.mean, (), units="1", long_name=f"long-time mean active fraction ({label})"
            ),
            "f_a_inf_se": variable(
                est.se, (), units="1", long_name="standard error of <f_a^inf> (batch means)"
            ),
            "f_a_inf_ci95": variable(
                est.ci95, (), units="1", long_name="95% confidence half-width of <f_a^inf>"
            ),
            "transient_periods": variable(
                cut.discarded, (), units="1", long_name="leading periods discarded as transient"
            ),
            "transient_at_limit": variable(
                np.int8(cut.at_limit), (), units="1", long_name="1 if the MSER cut hit its limit"
            ),
            "n_periods_used": variable(
                est.n_values, (), units="1", long_name="periods after the transient"
            ),
        },
        coords={"period": flags["period"]},
    )
    return finish(
        out,
        ds,
        title="active fraction",
        definition=definition,
        threshold=float(threshold) if definition != "contact" else None,
        length_scale=length if definition == "displacement" else None,
        transient_rule="MSER on f_a per period",
        block_rule="batch means, block size max(1, n // 10), Student t 95% interval",
    )


def contact_onset(f_a: np.ndarray) -> tuple[float, float, int]:
    """(first contact-free period, first period with a contact after it, periods in the
    series); periods counted from 1, NaN where there is none.

    A run can start with contacts that its first strain closes and reopens (the packing's
    closest pairs); the onset is the first contact once the run has been free of contacts,
    which is what attraction, or integration error, makes later. NaN entries (periods that
    period skipping extrapolated) are neither contact-free nor in contact.
    """
    f_a = np.asarray(f_a, dtype=float)
    free = np.flatnonzero(f_a == 0)
    if not free.size:
        return math.nan, math.nan, int(f_a.size)
    after = np.flatnonzero(f_a[free[0] :] > 0)
    onset = float(free[0] + after[0] + 1) if after.size else math.nan
    return float(free[0] + 1), onset, int(f_a.size)
