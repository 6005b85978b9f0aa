"""Derived experimental datasets: oscillatory series, the steady-state master curve, steady shear.

Three tidy products are made from the exports of a manifest (every variable carries ``units``
and ``long_name``; relative viscosities are divided by the manifest's eta0):

``oscillatory``
    Every oscillation data point (dimension ``point``) with eta'_R = eta'/eta0,
    eta''_R = eta''/eta0 and |eta*|_R against the accumulated strain gamma_tot, plus one row per
    step (dimension ``series``): phi, nominal gamma0 and omega, kind (time/frequency/amplitude
    sweep), file, step, sample.

``master_curve``
    One row per oscillatory time sweep: the steady-state |eta*|_R, eta'_R and eta''_R (with
    uncertainties) against the peak strain rate gamma0*omega, by the last-cycles rule below.

``steady``
    Every steady-shear point: eta_R = eta/eta0 and N1 against the shear rate, with per-step
    means and the slope of N1 against the rate.

Rules (also stored in the products' attributes):

* A step is a *time sweep* when its angular frequency stays within 1 % and its strain
  amplitude within 5 % of their medians. The nominal omega is its median rounded to 3
  significant digits; the nominal gamma0 is the median (of the commanded strain, when
  exported) rounded to 2 significant digits if that changes it by at most 0.5 %, else to 3, so
  that a measured 0.09994 and a set point of 0.1 group together.
* Cycles: n_cyc(t_k) = sum_{j<=k} omega_j (t_j - t_{j-1}) / (2 pi) with t the step time and
  t_{-1} = 0, i.e. omega t / (2 pi) at constant omega. gamma_tot = 4 gamma0 n_cyc with the
  nominal gamma0 for time sweeps, sum_j 4 gamma0_j omega_j dt_j / (2 pi) otherwise.
* Steady state (master curve): the points in the last ``last_fraction`` of the series'
  accumulated strain (gamma_tot >= (1 - last_fraction) * max gamma_tot), at least
  ``min_points`` of them (the last ``min_points`` points otherwise). Value: their mean.
  Uncertainty: sqrt(s^2/n + (|b| w / 2)^2), with s the standard deviation of the window's
  points, n their number, b the least-squares slope of the quantity against gamma_tot in the
  window and w the window's gamma_tot span: the statistical error of the mean combined with
  half the change the residual drift makes across the window.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from sheared.analysis.parameters import PAPER_SR_C, PAPER_SUSPENSION, Suspension
from sheared.experiments import (
    DEFAULT_LAST_FRACTION,
    DEFAULT_MIN_POINTS,
    DEFAULT_RTOL,
    quantities,
)
from sheared.experiments.errors import IngestWarning, MissingColumnError
from sheared.experiments.manifest import ExportEntry, Manifest, load_manifest
from sheared.experiments.trios import Export, Step, angular_frequency, read_export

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


def steady_state_rule(last_fraction: float, min_points: int) -> str:
    """Text of the last-cycles rule, for the attributes of the master curve."""
    return (
        f"mean over the points with gamma_tot >= (1 - {last_fraction:g}) * max(gamma_tot) of "
        f"each time sweep (the last {last_fraction:.0%} of its accumulated strain, i.e. of its "
        f"cycles), at least the last {min_points} points"
    )


UNCERTAINTY_RULE = (
    "sqrt(s^2/n + (|b| w/2)^2): s standard deviation and n number of the window's points, b "
    "least-squares slope against gamma_tot in the window, w the window's gamma_tot span "
    "(statistical error of the mean and half the residual drift across the window)"
)


@dataclass
class Series:
    """One selected step of one export, with its manifest entry and protocol."""

    entry: ExportEntry
    export: Export
    step: Step
    protocol: str
    display: str


@dataclass
class IngestResult:
    """What :func:`ingest` made."""

    paths: dict[str, Path]
    datasets: dict[str, xr.Dataset]
    series: list[Series] = field(default_factory=list)


# --------------------------------------------------------------------------------------------
# reading and selecting


def classify_step(step: Step) -> str | None:
    """``"oscillation"``, ``"steady_shear"`` or None, from the columns a step carries."""
    if any(step.column(v) is not None for v in ("strain_amplitude", "storage_modulus")):
        return "oscillation"
    if step.column("shear_rate") is not None and (
        step.column("viscosity") is not None or step.column("shear_stress") is not None
    ):
        return "steady_shear"
    return None


def require_columns(step: Step, protocol: str, display: str, why: str = "") -> None:
    """Raise MissingColumnError naming the first column ``protocol`` needs and ``step`` lacks."""
    for alternatives in quantities.REQUIRED[protocol]:
        if not any(step.column(v) is not None for v in alternatives):
            wanted = quantities.TRIOS_NAME[alternatives[0]]
            others = [quantities.TRIOS_NAME[v] for v in alternatives[1:]]
            alt = f" (or '{others[0]}')" if others else ""
            raise MissingColumnError(
                display,
                step.names_line,
                wanted,
                f"required column missing: step '{step.name}' has no '{wanted}'{alt} column, "
                f"needed for {protocol.replace('_', '-')} data{why}",
            )


def read_exports(manifest: Manifest, *, rtol: float = DEFAULT_RTOL) -> dict[int, Export]:
    """Parse every export of the manifest (identity warnings on load), keyed by entry index."""
    exports = {}
    for entry in manifest.entries:
        display = os.path.normpath(str(entry.path))
        export = read_export(entry.path, entry.layout, rtol=rtol, display_name=display)
        labelled = export.header_mentions("synthetic demonstration data")
        if labelled and not entry.synthetic:
            warnings.warn(
                IngestWarning(
                    f"{manifest.path}:{manifest.line_of('exports', entry.index)}: column "
                    f"'{entry.key}.synthetic': the header of {entry.file} says it is synthetic "
                    "demonstration data but the manifest entry has synthetic: false"
                ),
                stacklevel=2,
            )
        exports[entry.index] = export
    return exports


def select_series(manifest: Manifest, exports: Mapping[int, Export]) -> list[Series]:
    """The steps to use, with their protocol; required columns checked.

    Steps named in an entry's ``steps`` must exist. With ``protocol: auto``, a step that is
    neither oscillation nor steady shear is skipped with an IngestWarning naming it (or is an
    error if the entry listed it explicitly).
    """
    selected: list[Series] = []
    for entry in manifest.entries:
        export = exports[entry.index]
        display = os.path.normpath(str(entry.path))
        names = [s.name for s in export.steps]
        for k, wanted in enumerate(entry.steps):
            if wanted not in names:
                raise manifest.error(
                    f"step '{wanted}' is not in {entry.file} (its steps: "
                    + ", ".join(f"'{n}'" for n in names)
                    + ")",
                    "exports",
                    entry.index,
                    "steps",
                    k,
                )
        for step in export.steps:
            if entry.steps and step.name not in entry.steps:
                continue
            protocol = entry.protocol if entry.protocol != "auto" else classify_step(step)
            why = f" (manifest {entry.key}.protocol: {entry.protocol})"
            if protocol is None:
                if entry.steps:
                    require_columns(step, "oscillation", display, f" ({entry.key}.steps)")
                warnings.warn(
                    IngestWarning(
                        f"{display}:{step.line}: column 'Step name': step '{step.name}' not "
                        "used: it has neither oscillation columns (Oscillation strain, Storage "
                        "modulus) nor a shear rate with a viscosity or stress"
                    ),
                    stacklevel=2,
                )
                continue
            require_columns(step, protocol, display, why if entry.protocol != "auto" else "")
            selected.append(Series(entry, export, step, protocol, display))
    return selected


# --------------------------------------------------------------------------------------------
# oscillatory series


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


def _usable_rows(series: Series, needed: Mapping[str, np.ndarray]) -> np.ndarray:
    """Rows where every needed value is present; each gap is reported (never silent)."""
    keep = np.ones(series.step.n_points, dtype=bool)
    for variable, values in needed.items():
        missing = ~np.isfinite(values)
        if missing.any():
            col = series.step.column(variable)
            lines = ", ".join(str(int(x)) for x in series.step.row_lines[missing][:10])
            warnings.warn(
                IngestWarning(
                    f"{series.display}:{int(series.step.row_lines[missing][0])}: column "
                    f"'{col.name if col else variable}': {int(missing.sum())} empty or "
                    f"non-finite cell(s) in step '{series.step.name}'; those rows are left out "
                    f"of the derived products (lines {lines})"
                ),
                stacklevel=3,
            )
            keep &= ~missing
    return keep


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
    keep = _usable_rows(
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


_POINT_META = {
    "series_id": ("1", "index of the point's series (dimension series)"),
    "phi": ("1", "particle volume fraction"),
    "gamma0_nominal": ("1", "nominal strain amplitude gamma0 of the series (NaN if it varies)"),
    "omega_nominal": (
        "rad s-1",
        "nominal angular frequency omega of the series (NaN if it varies)",
    ),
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

_SERIES_VARS = {
    "series_phi": ("1", "particle volume fraction phi (manifest)"),
    "series_sample": ("1", "sample name (manifest)"),
    "series_eta0": ("Pa s", "suspending-fluid viscosity eta0 (manifest)"),
    "series_temperature": ("degC", "nominal test temperature (manifest)"),
    "series_particle_radius": ("m", "mean particle radius a (manifest)"),
    "series_synthetic": ("1", "1 for synthetic demonstration data, 0 for measurements"),
    "series_file": ("1", "export file (relative to the manifest)"),
    "series_step": ("1", "step name in the export"),
    "series_protocol": ("1", "oscillation or steady_shear"),
    "series_n_points": ("1", "number of data points of the series"),
}


def _series_meta(series: Series, n_points: int) -> dict[str, Any]:
    e = series.entry
    return {
        "series_phi": e.phi,
        "series_sample": e.sample,
        "series_eta0": e.eta0,
        "series_temperature": e.temperature,
        "series_particle_radius": e.particle_radius,
        "series_synthetic": np.int8(e.synthetic),
        "series_file": e.file,
        "series_step": series.step.name,
        "series_protocol": series.protocol,
        "series_n_points": n_points,
    }


def _table(
    rows: Sequence[Mapping[str, Any]],
    meta: Sequence[Mapping[str, Any]],
    point_vars: Mapping[str, tuple[str, str]],
    series_vars: Mapping[str, tuple[str, str]],
    point_meta: Mapping[str, tuple[str, str]],
) -> xr.Dataset:
    """Stack per-series point arrays (dimension ``point``) and series metadata (``series``)."""
    data: dict[str, Any] = {}
    for name, (units, long_name) in {**point_meta, **point_vars}.items():
        parts = [np.asarray(r[name]) for r in rows]
        values = np.concatenate(parts) if parts else np.array([], dtype=float)
        if name in ("series_id", "source_line"):
            values = values.astype(np.int64)
        attrs = {"units": units, "long_name": long_name}
        if name in DERIVED_FROM:
            attrs["derived_from"] = DERIVED_FROM[name]
        data[name] = ("point", values, attrs)
    for name, (units, long_name) in series_vars.items():
        values = np.array([m[name] for m in meta])
        if not len(meta):
            values = np.array([], dtype=str if name in _TEXT_SERIES else float)
        data[name] = ("series", values, {"units": units, "long_name": long_name})
    coords = {
        "point": ("point", np.arange(sum(len(r["source_line"]) for r in rows)), _coord("point")),
        "series": ("series", np.arange(len(meta)), _coord("series")),
    }
    return xr.Dataset(data, coords=coords)


#: The export columns (TRIOS names) behind each derived point variable, kept in its attributes.
DERIVED_FROM = {
    "step_time": "'Step time' (or 'Time')",
    "omega": "'Angular frequency' (or 2 pi 'Frequency')",
    "gamma0": "'Oscillation strain'",
    "strain_rate_amplitude": "'Oscillation strain' x 'Angular frequency'",
    "eta_prime": "'Loss modulus' / 'Angular frequency'",
    "eta_double_prime": "'Storage modulus' / 'Angular frequency'",
    "eta_star": "hypot('Storage modulus', 'Loss modulus') / 'Angular frequency'",
    "eta_prime_R": "'Loss modulus' / 'Angular frequency' / manifest eta0",
    "eta_double_prime_R": "'Storage modulus' / 'Angular frequency' / manifest eta0",
    "eta_star_R": "hypot('Storage modulus', 'Loss modulus') / 'Angular frequency' / eta0",
    "shear_rate": "'Shear rate'",
    "viscosity": "'Viscosity' (or 'Stress' / 'Shear rate')",
    "eta_R": "'Viscosity' (or 'Stress' / 'Shear rate') / manifest eta0",
    "shear_stress": "'Stress' (or 'Viscosity' x 'Shear rate')",
    "N1": "'Normal stress difference N1' (aliases 'First normal stress difference', 'N1')",
    "temperature": "'Temperature'",
}

_TEXT_SERIES = {
    "series_sample",
    "series_file",
    "series_step",
    "series_protocol",
    "series_kind",
}


def _coord(name: str) -> dict[str, str]:
    return {"units": "1", "long_name": f"{name} index"}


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
                **_series_meta(s, n),
                "series_kind": info["kind"],
                "series_gamma0": info["gamma0_nominal"],
                "series_omega": info["omega_nominal"],
                "series_rate": info["gamma0_nominal"] * info["omega_nominal"],
            }
        )
    series_vars = {
        **_SERIES_VARS,
        "series_kind": ("1", "time_sweep, frequency_sweep, amplitude_sweep or other"),
        "series_gamma0": ("1", "nominal strain amplitude gamma0 (NaN if it varies)"),
        "series_omega": ("rad s-1", "nominal angular frequency omega (NaN if it varies)"),
        "series_rate": ("s-1", "nominal peak strain rate gamma0 omega"),
    }
    ds = _table(rows, meta, _OSC_POINT_VARS, series_vars, _POINT_META)
    ds.attrs.update({"cycle_rule": CYCLE_RULE, "time_sweep_rule": TIME_SWEEP_RULE})
    return ds


# --------------------------------------------------------------------------------------------
# master curve


def window_estimate(
    gamma_tot: np.ndarray, values: np.ndarray, last_fraction: float, min_points: int
) -> dict[str, float]:
    """Steady-state estimate of ``values`` by the last-cycles rule (module doc).

    Returns mean, uncertainty, relative drift across the window, number of window points and
    the window's gamma_tot bounds. Non-finite values are ignored.
    """
    ok = np.isfinite(gamma_tot) & np.isfinite(values)
    g, v = gamma_tot[ok], values[ok]
    order = np.argsort(g, kind="stable")
    g, v = g[order], v[order]
    nan = float("nan")
    if len(g) == 0:
        return {"mean": nan, "uncertainty": nan, "drift": nan, "n": 0, "start": nan, "end": nan}
    inside = g >= (1.0 - last_fraction) * g[-1]
    if inside.sum() < min_points:
        inside = np.zeros(len(g), dtype=bool)
        inside[-min_points:] = True
    gw, vw = g[inside], v[inside]
    n = len(vw)
    mean = float(np.mean(vw))
    if n >= 2:
        sem2 = float(np.var(vw, ddof=1)) / n
        span = float(gw[-1] - gw[0])
        slope = float(np.polyfit(gw, vw, 1)[0]) if n >= 3 and span > 0 else 0.0
        uncertainty = float(np.sqrt(sem2 + (abs(slope) * span / 2.0) ** 2))
        drift = slope * span / mean if mean else nan
    else:
        uncertainty, drift = nan, nan
    return {
        "mean": mean,
        "uncertainty": uncertainty,
        "drift": float(drift),
        "n": n,
        "start": float(gw[0]),
        "end": float(gw[-1]),
    }


def master_curve_dataset(
    oscillatory: xr.Dataset,
    *,
    last_fraction: float = DEFAULT_LAST_FRACTION,
    min_points: int = DEFAULT_MIN_POINTS,
) -> xr.Dataset:
    """Steady-state eta*_R (and eta'_R, eta''_R) of every time sweep against gamma0 omega.

    Rows are sorted by phi, then gamma0 omega, then gamma0.
    """
    if not 0.0 < last_fraction <= 1.0:
        raise ValueError(f"last_fraction must be in (0, 1], got {last_fraction}")
    if min_points < 1:
        raise ValueError(f"min_points must be >= 1, got {min_points}")
    kinds = oscillatory["series_kind"].values
    ids = [int(i) for i in oscillatory["series"].values if kinds[i] == "time_sweep"]
    ids.sort(
        key=lambda i: (
            float(oscillatory["series_phi"][i]),
            float(oscillatory["series_rate"][i]),
            float(oscillatory["series_gamma0"][i]),
        )
    )
    sid = oscillatory["series_id"].values
    g_all = oscillatory["gamma_tot"].values
    cols: dict[str, list[Any]] = {}
    for i in ids:
        sel = sid == i
        row: dict[str, Any] = {
            "phi": float(oscillatory["series_phi"][i]),
            "gamma0": float(oscillatory["series_gamma0"][i]),
            "omega": float(oscillatory["series_omega"][i]),
            "rate": float(oscillatory["series_rate"][i]),
            "source_series": i,
        }
        for q in ("eta_star_R", "eta_prime_R", "eta_double_prime_R"):
            est = window_estimate(g_all[sel], oscillatory[q].values[sel], last_fraction, min_points)
            row[q] = est["mean"]
            row[f"{q}_uncertainty"] = est["uncertainty"]
            if q == "eta_star_R":
                row["relative_drift"] = est["drift"]
                row["n_window"] = est["n"]
                row["window_start"] = est["start"]
                row["window_end"] = est["end"]
                row["gamma_tot_max"] = float(np.nanmax(g_all[sel])) if sel.any() else np.nan
        for name in _MASTER_COPY:
            row[name] = oscillatory[f"series_{name}"].values[i]
        for key, value in row.items():
            cols.setdefault(key, []).append(value)
    data = {}
    for name, (units, long_name) in _MASTER_VARS.items():
        values = cols.get(name, [])
        if not values:
            values = np.array([], dtype=str if name in _MASTER_TEXT else float)
        data[name] = ("series", np.asarray(values), {"units": units, "long_name": long_name})
    ds = xr.Dataset(data, coords={"series": ("series", np.arange(len(ids)), _coord("series"))})
    ds = ds.set_coords(["phi", "gamma0", "omega", "rate"])
    ds.attrs.update(
        {
            "steady_state_rule": steady_state_rule(last_fraction, min_points),
            "uncertainty_rule": UNCERTAINTY_RULE,
            "last_fraction": float(last_fraction),
            "min_points": int(min_points),
            "cycle_rule": CYCLE_RULE,
            "time_sweep_rule": TIME_SWEEP_RULE,
        }
    )
    return ds


_MASTER_COPY = ("sample", "eta0", "temperature", "particle_radius", "synthetic", "file", "step")
_MASTER_TEXT = {"sample", "file", "step"}
_MASTER_VARS = {
    "phi": ("1", "particle volume fraction phi"),
    "gamma0": ("1", "nominal strain amplitude gamma0"),
    "omega": ("rad s-1", "nominal angular frequency omega"),
    "rate": ("s-1", "peak strain rate gamma0 omega"),
    "eta_star_R": ("1", "steady-state relative complex viscosity |eta*|_R"),
    "eta_star_R_uncertainty": ("1", "uncertainty of eta_star_R (uncertainty_rule)"),
    "eta_prime_R": ("1", "steady-state relative dynamic viscosity eta'_R"),
    "eta_prime_R_uncertainty": ("1", "uncertainty of eta_prime_R (uncertainty_rule)"),
    "eta_double_prime_R": ("1", "steady-state relative out-of-phase viscosity eta''_R"),
    "eta_double_prime_R_uncertainty": ("1", "uncertainty of eta_double_prime_R"),
    "relative_drift": ("1", "change of eta_star_R across the window (slope x span / mean)"),
    "n_window": ("1", "number of points in the steady-state window"),
    "window_start": ("1", "accumulated strain gamma_tot at the window's first point"),
    "window_end": ("1", "accumulated strain gamma_tot at the window's last point"),
    "gamma_tot_max": ("1", "largest accumulated strain of the series"),
    "source_series": ("1", "index of the series in the oscillatory product"),
    "sample": ("1", "sample name (manifest)"),
    "eta0": ("Pa s", "suspending-fluid viscosity eta0 (manifest)"),
    "temperature": ("degC", "nominal test temperature (manifest)"),
    "particle_radius": ("m", "mean particle radius a (manifest)"),
    "synthetic": ("1", "1 for synthetic demonstration data, 0 for measurements"),
    "file": ("1", "export file (relative to the manifest)"),
    "step": ("1", "step name in the export"),
}


# --------------------------------------------------------------------------------------------
# steady shear

_STEADY_POINT_VARS = {
    "shear_rate": ("s-1", "shear rate"),
    "viscosity": ("Pa s", "steady-shear viscosity eta"),
    "eta_R": ("1", "relative viscosity eta_R = eta/eta0"),
    "shear_stress": ("Pa", "shear stress"),
    "N1": ("Pa", "first normal stress difference N1 (NaN if not exported)"),
    "step_time": ("s", "time since the start of the step"),
    "temperature": ("degC", "measured sample temperature"),
    "source_line": ("1", "line of the data row in its export"),
}


def _steady_series(series: Series) -> dict[str, Any]:
    step = series.step
    rate = step.values("shear_rate")
    assert rate is not None
    stress, visc = step.values("shear_stress"), step.values("viscosity")
    with np.errstate(divide="ignore", invalid="ignore"):
        if visc is None:
            visc = stress / rate
        if stress is None:
            stress = visc * rate
    keep = _usable_rows(series, {"shear_rate": rate, "viscosity": visc})
    n = int(keep.sum())

    def pick(variable: str) -> np.ndarray:
        values = step.values(variable)
        return np.full(n, np.nan) if values is None else values[keep]

    rate, visc, stress = rate[keep], visc[keep], stress[keep]
    n1 = pick("first_normal_stress_difference")
    eta_r = visc / series.entry.eta0
    ok = np.isfinite(n1) & np.isfinite(rate)
    if ok.sum() >= 2:
        x, y = rate[ok], n1[ok]
        slope = float(np.dot(x, y) / np.dot(x, x))
        resid = y - slope * x
        slope_err = float(np.sqrt(np.dot(resid, resid) / (ok.sum() - 1) / np.dot(x, x)))
    else:
        slope = slope_err = np.nan
    return {
        "point": {
            "shear_rate": rate,
            "viscosity": visc,
            "eta_R": eta_r,
            "shear_stress": stress,
            "N1": n1,
            "step_time": pick("step_time"),
            "temperature": pick("temperature"),
            "source_line": step.row_lines[keep],
        },
        "eta_R_mean": float(np.nanmean(eta_r)) if n else np.nan,
        "eta_R_std": float(np.nanstd(eta_r, ddof=1)) if n > 1 else np.nan,
        "n1_slope": slope,
        "n1_slope_uncertainty": slope_err,
    }


def steady_dataset(series: Sequence[Series]) -> xr.Dataset:
    """Tidy dataset of every steady-shear point (see module doc), without global attributes."""
    rows, meta = [], []
    for s in (s for s in series if s.protocol == "steady_shear"):
        info = _steady_series(s)
        n = len(info["point"]["shear_rate"])
        rows.append(
            {**info["point"], "series_id": np.full(n, len(meta)), "phi": np.full(n, s.entry.phi)}
        )
        meta.append(
            {
                **_series_meta(s, n),
                "series_eta_R_mean": info["eta_R_mean"],
                "series_eta_R_std": info["eta_R_std"],
                "series_n1_slope": info["n1_slope"],
                "series_n1_slope_uncertainty": info["n1_slope_uncertainty"],
            }
        )
    series_vars = {
        **_SERIES_VARS,
        "series_eta_R_mean": ("1", "mean relative viscosity of the series"),
        "series_eta_R_std": ("1", "standard deviation of eta_R over the series"),
        "series_n1_slope": ("Pa s", "least-squares slope c of N1 = c * shear rate (through 0)"),
        "series_n1_slope_uncertainty": ("Pa s", "standard error of series_n1_slope"),
    }
    point_meta = {k: _POINT_META[k] for k in ("series_id", "phi")}
    return _table(rows, meta, _STEADY_POINT_VARS, series_vars, point_meta)


# --------------------------------------------------------------------------------------------
# onset of rate dependence (a check of the pipeline on the master curve)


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


# --------------------------------------------------------------------------------------------
# the whole ingestion


def ingest(
    manifest_path: str | os.PathLike[str],
    output_dir: str | os.PathLike[str],
    *,
    last_fraction: float = DEFAULT_LAST_FRACTION,
    min_points: int = DEFAULT_MIN_POINTS,
    rtol: float = DEFAULT_RTOL,
) -> IngestResult:
    """Read the manifest's exports and write ``oscillatory.nc``, ``master_curve.nc`` and
    ``steady.nc`` into ``output_dir`` (atomically, with provenance attributes)."""
    from sheared.netcdf import write_dataset
    from sheared.provenance import global_attributes

    manifest = load_manifest(manifest_path)
    exports = read_exports(manifest, rtol=rtol)
    series = select_series(manifest, exports)
    osc = oscillatory_dataset(series)
    datasets = {
        "oscillatory": osc,
        "master_curve": master_curve_dataset(
            osc, last_fraction=last_fraction, min_points=min_points
        ),
        "steady": steady_dataset(series),
    }
    titles = {
        "oscillatory": "oscillatory rheometry: eta'_R, eta''_R, eta*_R against gamma_tot",
        "master_curve": "steady-state relative complex viscosity against gamma0 omega",
        "steady": "steady-shear relative viscosity and N1 against the shear rate",
    }
    config = {
        "manifest": manifest.data,
        "last_fraction": last_fraction,
        "min_points": min_points,
        "identity_rtol": rtol,
    }
    sources = {e.file: exports[e.index].sha256 for e in manifest.entries}
    layouts = {e.file: exports[e.index].layout for e in manifest.entries}
    out = Path(output_dir)
    paths = {}
    for name, ds in datasets.items():
        flags = ds["series_synthetic" if "series_synthetic" in ds else "synthetic"].values
        synthetic = "true" if flags.size and flags.all() else ("partly" if flags.any() else "false")
        extra = {
            "product": name,
            "data_label": manifest.data_label if flags.any() else "",
            "synthetic": synthetic,
            "manifest_file": os.path.normpath(str(manifest.path)),
            "manifest_sha256": manifest.sha256,
            "source_files": list(sources),
            "source_sha256": sources,
            "source_layouts": layouts,
            **{k: v for k, v in ds.attrs.items()},
        }
        ds.attrs = global_attributes(config, titles[name], extra=extra)
        paths[name] = write_dataset(ds, out / f"{name}.nc")
    return IngestResult(paths, datasets, series)
