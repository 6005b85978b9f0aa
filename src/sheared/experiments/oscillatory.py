"""The oscillatory product: every oscillation point against the accumulated strain gamma_tot.

Every oscillation data point (dimension ``point``) with eta'_R = eta'/eta0,
eta''_R = eta''/eta0 and |eta*|_R against the accumulated strain gamma_tot, plus one row per
step (dimension ``series``): phi, nominal gamma0 and omega, kind (time/frequency/amplitude
sweep), file, step, sample.

Rules (also stored in the product's attributes):

* A step is a *time sweep* when its angular frequency stays within 1 % and its strain
  amplitude within 5 % of their medians. The nominal omega is its median rounded to 3
  significant digits; the nominal gamma0 is the median (of the commanded strain, when
  exported) rounded to 2 significant digits if that changes it by at most 0.5 %, else to 3, so
  that a measured 0.09994 and a set point of 0.1 group together.
* Cycles: n_cyc(t_k) = sum_{j<=k} omega_j (t_j - t_{j-1}) / (2 pi) with t the step time and
  t_{-1} = 0, i.e. omega t / (2 pi) at constant omega. gamma_tot = 4 gamma0 n_cyc with the
  nominal gamma0 for time sweeps, sum_j 4 gamma0_j omega_j dt_j / (2 pi) otherwise.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import xarray as xr

from sheared.experiments.identities import angular_frequency
from sheared.experiments.product_tables import (
    POINT_META,
    SERIES_VARS,
    series_meta,
    stack_table,
)
from sheared.experiments.series import Series, usable_rows

OMEGA_RTOL = 0.01
GAMMA0_RTOL = 0.05
NOMINAL_DIGITS = 3

CYCLE_RULE = (
    "n_cyc(t_k) = sum_{j<=k} omega_j (t_j - t_{j-1}) / (2 pi), t = step time, t_{-1} = 0; "
    "gamma_tot = 4 gamma0_nominal n_cyc for time sweeps, sum_j 4 gamma0_j omega_j dt_j / (2 pi) "
    "otherwise"
)
TIME_SWEEP_RULE = (
    f"time sweep: angular frequency within {OMEGA_RTOL:.0%} and strain amplitude within "
    f"{GAMMA0_RTOL:.0%} of their medians over the step; nominal omega = median rounded to 3 "
    "significant digits; nominal gamma0 = median (of the commanded strain when exported) rounded "
    "to 2 significant digits if within 0.5 %, else 3"
)


def round_significant(value: float, digits: int = NOMINAL_DIGITS) -> float:
    """``value`` rounded to ``digits`` significant digits (NaN and 0 unchanged)."""
    if not np.isfinite(value) or value == 0:
        return float(value)
    return float(round(value, digits - 1 - int(np.floor(np.log10(abs(value))))))


def nominal_value(median: float) -> float:
    """The set point behind a measured median: 2 significant digits if within 0.5 %, else 3.

    A measured strain amplitude scatters around its set point (0.1 reads 0.09994), so plain
    3-digit rounding would split one set point into 0.0999 and 0.1.
    """
    coarse = round_significant(median, NOMINAL_DIGITS - 1)
    if np.isfinite(median) and abs(coarse - median) <= 0.005 * abs(median):
        return coarse
    return round_significant(median, NOMINAL_DIGITS)


def _oscillation_series(series: Series) -> dict[str, Any]:
    step = series.step
    t = step.values("step_time")
    if t is None:
        t = step.values("time")
    omega = angular_frequency(step)
    gamma0 = step.values("strain_amplitude")
    gp, gpp = step.values("storage_modulus"), step.values("loss_modulus")
    assert t is not None and omega is not None and gamma0 is not None
    assert gp is not None and gpp is not None
    keep = usable_rows(
        series, {"step_time": t, "angular_frequency": omega, "strain_amplitude": gamma0}
    )
    t, omega, gamma0, gp, gpp = (a[keep] for a in (t, omega, gamma0, gp, gpp))
    lines = step.row_lines[keep]
    temperature = step.values("temperature")
    temperature = np.full(len(t), np.nan) if temperature is None else temperature[keep]

    if len(t):
        omega_med, gamma0_med = float(np.median(omega)), float(np.median(gamma0))
        const_omega = bool(np.max(np.abs(omega / omega_med - 1.0)) <= OMEGA_RTOL)
        const_gamma0 = bool(np.max(np.abs(gamma0 / gamma0_med - 1.0)) <= GAMMA0_RTOL)
    else:
        omega_med = gamma0_med = np.nan
        const_omega = const_gamma0 = False
    kind = {
        (True, True): "time_sweep",
        (False, True): "frequency_sweep",
        (True, False): "amplitude_sweep",
        (False, False): "other",
    }[(const_omega, const_gamma0)]
    command = step.values("strain_amplitude_command")
    if command is not None and len(t) and np.isfinite(command[keep]).all():
        # the commanded amplitude, when exported, is the set point itself
        gamma0_med = float(np.median(command[keep]))
    # omega is imposed exactly by the motor: 3 digits keep 2 pi x 10 Hz = 62.8 rad/s apart from 63
    omega_nom = round_significant(omega_med) if const_omega else np.nan
    gamma0_nom = nominal_value(gamma0_med) if const_gamma0 else np.nan

    dt = np.diff(t, prepend=0.0)
    n_cyc = np.cumsum(omega * dt) / (2.0 * np.pi)
    if kind == "time_sweep":
        gamma_tot = 4.0 * gamma0_nom * n_cyc
    else:
        gamma_tot = 4.0 * np.cumsum(gamma0 * omega * dt) / (2.0 * np.pi)
    eta0 = series.entry.eta0
    with np.errstate(divide="ignore", invalid="ignore"):
        eta_p, eta_pp, eta_star = gpp / omega, gp / omega, np.hypot(gp, gpp) / omega
    return {
        "kind": kind,
        "omega_nominal": omega_nom,
        "gamma0_nominal": gamma0_nom,
        "point": {
            "step_time": t,
            "n_cyc": n_cyc,
            "gamma_tot": gamma_tot,
            "omega": omega,
            "gamma0": gamma0,
            "strain_rate_amplitude": gamma0 * omega,
            "eta_prime": eta_p,
            "eta_double_prime": eta_pp,
            "eta_star": eta_star,
            "eta_prime_R": eta_p / eta0,
            "eta_double_prime_R": eta_pp / eta0,
            "eta_star_R": eta_star / eta0,
            "temperature": temperature,
            "source_line": lines,
        },
    }


_OSC_POINT_VARS = {
    "step_time": ("s", "time since the start of the step"),
    "n_cyc": ("1", "number of oscillation cycles since the start of the step"),
    "gamma_tot": ("1", "accumulated strain gamma_tot = 4 gamma0 n_cyc"),
    "omega": ("rad s-1", "measured angular frequency omega"),
    "gamma0": ("1", "measured strain amplitude gamma0"),
    "strain_rate_amplitude": ("s-1", "peak strain rate gamma0 omega"),
    "eta_prime": ("Pa s", "dynamic viscosity eta' = G''/omega"),
    "eta_double_prime": ("Pa s", "out-of-phase viscosity eta'' = G'/omega"),
    "eta_star": ("Pa s", "magnitude of the complex viscosity |eta*| = |G*|/omega"),
    "eta_prime_R": ("1", "relative dynamic viscosity eta'_R = eta'/eta0"),
    "eta_double_prime_R": ("1", "relative out-of-phase viscosity eta''_R = eta''/eta0"),
    "eta_star_R": ("1", "relative complex viscosity |eta*|_R = |eta*|/eta0"),
    "temperature": ("degC", "measured sample temperature"),
    "source_line": ("1", "line of the data row in its export"),
}


def oscillatory_dataset(series: Sequence[Series]) -> xr.Dataset:
    """Tidy dataset of every oscillation point (see module doc), without global attributes."""
    rows, meta = [], []
    for s in (s for s in series if s.protocol == "oscillation"):
        info = _oscillation_series(s)
        n = len(info["point"]["step_time"])
        sid = len(meta)
        rows.append(
            {
                **info["point"],
                "series_id": np.full(n, sid),
                "phi": np.full(n, s.entry.phi),
                "gamma0_nominal": np.full(n, info["gamma0_nominal"]),
                "omega_nominal": np.full(n, info["omega_nominal"]),
            }
        )
        meta.append(
            {
                **series_meta(s, n),
                "series_kind": info["kind"],
                "series_gamma0": info["gamma0_nominal"],
                "series_omega": info["omega_nominal"],
                "series_rate": info["gamma0_nominal"] * info["omega_nominal"],
            }
        )
    series_vars = {
        **SERIES_VARS,
        "series_kind": ("1", "time_sweep, frequency_sweep, amplitude_sweep or other"),
        "series_gamma0": ("1", "nominal strain amplitude gamma0 (NaN if it varies)"),
        "series_omega": ("rad s-1", "nominal angular frequency omega (NaN if it varies)"),
        "series_rate": ("s-1", "nominal peak strain rate gamma0 omega"),
    }
    ds = stack_table(rows, meta, _OSC_POINT_VARS, series_vars, POINT_META)
    ds.attrs.update({"cycle_rule": CYCLE_RULE, "time_sweep_rule": TIME_SWEEP_RULE})
    return ds
