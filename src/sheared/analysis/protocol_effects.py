"""What inertia and pre-shear change in the attraction onset (issue 13, experiments 3 and 4).

The workflow does not run these measurements (hours of CPU at N = 500): it reads committed
copies of the benchmark result files named by the config section ``protocol_effects``
(``data/simulations/``, provenance in its README.md) and writes one product,
``fits/protocol_effects.nc``, from which the report's numbers are made.

Inputs (JSON):

* **inertia** (``benchmarks/inertia_onset.py``): top level ``phi``, ``N`` (absent in older
  files: 500, the authors' seed), ``packing``, ``gamma0``, ``St``,
  ``inertial_steps_per_period``, ``inertial_lubrication_taper``, ``samples_per_period`` and
  ``runs``; each run ``name`` (the scheme: ``inertial`` or ``overdamped``), ``Sr`` (``"inf"`` or
  a number as a string), ``periods``, ``first_contact_period`` (int or null),
  ``active_fraction_late``, ``diffusivity_late``, ``eta_prime_late``,
  ``eta_double_prime_late``, optionally ``active_fraction`` (per period, null where period
  skipping extrapolated the period) and ``diffusivity_ratio`` /
  ``active_fraction_ratio`` (vs the same scheme's Sr = inf run; null where that is zero).
* **pre-shear** (``benchmarks/pre_shear.py``): top level ``phi``, ``N``, ``packing``,
  ``gamma0``, ``pre_shear_strain`` and ``runs`` with the per-run fields above plus
  ``pre_shear_strain`` (0 = fresh) and ``name`` ``fresh`` or ``pre-sheared``. The older
  hand-made partial file (``pre_shear_partial.json``: objects ``fresh`` and ``pre_sheared``,
  the run configs as ``config_json_fresh`` / ``config_json_pre_shear_stage``) is read too: its
  late f_a is the mean over the second half of the periods simulated (as the benchmark's) and
  the quantities it does not record (D, eta', eta'') are NaN; the product's attribute
  ``pre_shear_format`` says which format was read.

A ratio missing from a file is computed as the benchmark does: the run's value over the
value of the Sr = inf run of the same scheme (or pre-shear state), NaN when there is no such
run or its value is not > 0. D/D^inf is NaN whenever that Sr = inf run made no contact: an
absorbing control's D is the integrator's numerical floor, not a diffusivity.

Units: periods are counts; f_a is a fraction; D is a_1^2 per period (stroboscopic MSD per
period / 6); eta', eta'' are in units of the solvent viscosity; Sr, St, gamma0 are
dimensionless. Sr = inf is stored as ``inf``.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from sheared.analysis._common import AnalysisError, coordinate, finish, variable
from sheared.analysis._products import scalar
from sheared.analysis.stats import MIN_BLOCKS, batch_means

#: N of the authors' seed (inertia files written before the benchmark recorded N)
DEFAULT_N = 500

#: per-run quantities: (product name, JSON key, units, long name)
RUN_FIELDS = (
    ("periods", "periods", "1", "periods simulated"),
    (
        "first_contact_period",
        "first_contact_period",
        "1",
        "first period with a contact (h < 0), counted from 1 (NaN: none in the run)",
    ),
    (
        "active_fraction_late",
        "active_fraction_late",
        "1",
        "active fraction f_a (particles with a contact in the period), mean over the second half",
    ),
    (
        "diffusivity_late",
        "diffusivity_late",
        "a_1^2 / period",
        "diffusivity D = stroboscopic MSD per period / 6, mean over the second half",
    ),
    (
        "eta_prime_late",
        "eta_prime_late",
        "eta_0",
        "storage-phase viscosity eta' over the second half",
    ),
    (
        "eta_double_prime_late",
        "eta_double_prime_late",
        "eta_0",
        "loss-phase viscosity eta'' over the second half",
    ),
)
REQUIRED_RUN_KEYS = (
    "name",
    "Sr",
    "periods",
    "first_contact_period",
    "active_fraction_late",
    "diffusivity_late",
    "eta_prime_late",
    "eta_double_prime_late",
)
#: what the hand-made partial pre-shear file gives per run
PARTIAL_RUN_KEYS = REQUIRED_RUN_KEYS[:5]


def file_sha256(path: str | Path) -> str:
    """Hex sha256 of a file's bytes."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def load_json(path: str | Path, what: str) -> dict[str, Any]:
    """The JSON object of ``path``, or :class:`AnalysisError` naming the file."""
    try:
        data = json.loads(Path(path).read_text())
    except (OSError, json.JSONDecodeError) as err:
        raise AnalysisError(f"{path}: cannot read the {what} results ({err})") from err
    if not isinstance(data, dict):
        raise AnalysisError(f"{path}: the {what} results must be a JSON object")
    return data


def _number(value: Any, source: str, key: str, *, allow_none: bool = False) -> float:
    """``value`` as a float (``"inf"`` is infinity; None is NaN where allowed)."""
    if value is None:
        if allow_none:
            return math.nan
        raise AnalysisError(f"{source}: key {key!r} is null")
    if isinstance(value, bool):
        raise AnalysisError(f"{source}: key {key!r} = {value!r} is not a number")
    try:
        out = float(value)
    except (TypeError, ValueError) as err:
        raise AnalysisError(f"{source}: key {key!r} = {value!r} is not a number") from err
    if math.isnan(out) and not allow_none:
        raise AnalysisError(f"{source}: key {key!r} is NaN")
    return out


def _top(data: Mapping[str, Any], source: str, key: str, default: Any = None) -> float:
    if key not in data:
        if default is None:
            raise AnalysisError(f"{source}: missing key {key!r}")
        return float(default)
    return _number(data[key], source, key)


def _runs(
    data: Mapping[str, Any],
    source: str,
    names: Sequence[str],
    required: Sequence[str] = REQUIRED_RUN_KEYS,
) -> list[dict[str, Any]]:
    """The normalised runs of a benchmark file: name, Sr (float) and the RUN_FIELDS (those
    not ``required`` and absent are NaN)."""
    runs = data.get("runs")
    if not isinstance(runs, list) or not runs:
        raise AnalysisError(f"{source}: missing key 'runs' (a non-empty list of runs)")
    out = []
    for i, run in enumerate(runs):
        where = f"{source}: runs[{i}]"
        if not isinstance(run, Mapping):
            raise AnalysisError(f"{where} is not a JSON object")
        for key in required:
            if key not in run:
                raise AnalysisError(f"{where}: missing key {key!r}")
        name = run["name"]
        if name not in names:
            raise AnalysisError(f"{where}: key 'name' = {name!r}, expected one of {list(names)}")
        sr = _number(run["Sr"], where, "Sr")
        if not sr > 0:
            raise AnalysisError(f"{where}: key 'Sr' = {run['Sr']!r} must be > 0 or 'inf'")
        row: dict[str, Any] = {"name": name, "Sr": sr}
        for field, key, _, _ in RUN_FIELDS:
            row[field] = _number(
                run.get(key), where, key, allow_none=key not in ("periods", "active_fraction_late")
            )
        if not (row["periods"] >= 1 and float(row["periods"]).is_integer()):
            raise AnalysisError(f"{where}: key 'periods' = {run['periods']!r} is not a count >= 1")
        for key in ("diffusivity_ratio", "active_fraction_ratio"):
            row[key] = _number(run[key], where, key, allow_none=True) if key in run else None
        row["active_fraction_late_se"] = _late_standard_error(run.get("active_fraction"), where)
        row["pre_shear_strain"] = (
            _number(run["pre_shear_strain"], where, "pre_shear_strain")
            if "pre_shear_strain" in run
            else math.nan
        )
        out.append(row)
    seen = set()
    for row in out:
        key = (row["name"], row["Sr"])
        if key in seen:
            raise AnalysisError(f"{source}: two runs named {row['name']!r} at Sr = {row['Sr']:g}")
        seen.add(key)
    _fill_ratios(out)
    return out


def _late_standard_error(series: Any, where: str) -> float:
    """Batch-means standard error of the mean of a per-period f_a series over its second half
    (the benchmark's "late" window); NaN without a series or when that half has fewer than
    stats.MIN_BLOCKS simulated periods. A null entry is a period that period skipping
    extrapolated (no f_a): left out, as the benchmark's late mean leaves it out."""
    if series is None:
        return math.nan
    if not isinstance(series, list) or not all(
        v is None or (isinstance(v, (int, float)) and not isinstance(v, bool)) for v in series
    ):
        raise AnalysisError(
            f"{where}: key 'active_fraction' must be a list of numbers (null: extrapolated)"
        )
    values = np.array([math.nan if v is None else float(v) for v in series], dtype=float)
    if np.any(np.isinf(values)):
        raise AnalysisError(f"{where}: key 'active_fraction' must be a list of finite numbers")
    late = values[values.size // 2 :]
    late = late[np.isfinite(late)]
    if late.size < MIN_BLOCKS:
        return math.nan
    return batch_means(late, what=f"{where}: active_fraction").se


def _fill_ratios(rows: list[dict[str, Any]]) -> None:
    """Ratios a file does not give: over the Sr = inf run of the same name (NaN without one
    or where its value is not > 0)."""
    for row in rows:
        control = next((r for r in rows if r["name"] == row["name"] and math.isinf(r["Sr"])), None)
        for ratio, field in (
            ("diffusivity_ratio", "diffusivity_late"),
            ("active_fraction_ratio", "active_fraction_late"),
        ):
            if row[ratio] is None:
                base = math.nan if control is None else control[field]
                row[ratio] = row[field] / base if base > 0 else math.nan
        # A control that never touched is absorbing: its D is the integrator's floor (the
        # overdamped model's creep), not a diffusivity, and D/D^inf would only measure that
        # floor (issue 13). Such ratios are NaN, whatever the file computed.
        if control is not None and math.isnan(control["first_contact_period"]):
            row["diffusivity_ratio"] = math.nan
        # the ratio's error from both runs' errors (independent runs)
        row["active_fraction_ratio_se"] = math.nan
        if control is not None and row is not control:
            f, f_c = row["active_fraction_late"], control["active_fraction_late"]
            se, se_c = row["active_fraction_late_se"], control["active_fraction_late_se"]
            ratio = row["active_fraction_ratio"]
            if f > 0 and f_c > 0 and math.isfinite(ratio):
                row["active_fraction_ratio_se"] = ratio * math.hypot(se / f, se_c / f_c)


def _runs_dataset(rows: Sequence[Mapping[str, Any]], dim: str, what: str) -> xr.Dataset:
    """The per-run variables over dimension ``dim`` (``inertia_run`` or ``pre_shear_run``)."""
    p = "" if dim == "inertia_run" else "pre_shear_"
    label = "scheme" if dim == "inertia_run" else "pre_shear_state"
    ds = xr.Dataset(
        coords={
            dim: coordinate(np.arange(len(rows)), dim, units="1", long_name=f"{what} run index")
        }
    )
    ds[label] = variable(
        np.array([r["name"] for r in rows], dtype=str),
        dim,
        units="1",
        long_name="scheme (inertial or overdamped)"
        if not p
        else "start: fresh packing or pre-sheared",
    )
    ds[f"{p}Sr"] = variable(
        np.array([r["Sr"] for r in rows], dtype=float),
        dim,
        units="1",
        long_name=f"Sr of the {what} run (inf: no attraction)",
    )
    for field, _, units, long_name in RUN_FIELDS:
        ds[f"{p}{field}"] = variable(
            np.array([r[field] for r in rows], dtype=float), dim, units=units, long_name=long_name
        )
    reference = "scheme" if not p else "start"
    for field, quantity, base in (
        ("diffusivity_ratio", "D / D^inf", "D^inf"),
        ("active_fraction_ratio", "f_a / f_a^inf", "f_a^inf"),
    ):
        ds[f"{p}{field}"] = variable(
            np.array([r[field] for r in rows], dtype=float),
            dim,
            units="1",
            long_name=f"{quantity} (the Sr = inf run of the same {reference}; NaN: none, or "
            f"{base} not > 0)",
        )
    for field, long_name in (
        (
            "active_fraction_late_se",
            "batch-means standard error of the late f_a (NaN: no per-period f_a in the file, "
            "or its second half is too short)",
        ),
        (
            "active_fraction_ratio_se",
            "standard error of f_a / f_a^inf from both runs' errors (NaN: either unknown, or "
            "the control run itself)",
        ),
    ):
        ds[f"{p}{field}"] = variable(
            np.array([r[field] for r in rows], dtype=float), dim, units="1", long_name=long_name
        )
    if p:
        ds["pre_shear_run_strain"] = variable(
            np.array([r["pre_shear_strain"] for r in rows], dtype=float),
            dim,
            units="1",
            long_name="steady strain applied before the run (0: fresh start)",
        )
    return ds


def inertia_dataset(data: Mapping[str, Any], source: str) -> xr.Dataset:
    """The inertia part of the product from a ``benchmarks/inertia_onset.py`` result."""
    rows = _runs(data, source, ("inertial", "overdamped"))
    ds = _runs_dataset(rows, "inertia_run", "inertia")
    for name, key, default, long_name in (
        ("inertia_St", "St", None, "Stokes number of the inertial runs"),
        ("inertia_N", "N", DEFAULT_N, "particles"),
        ("inertia_phi", "phi", None, "volume fraction"),
        ("inertia_gamma0", "gamma0", None, "strain amplitude"),
        (
            "inertia_steps_per_period",
            "inertial_steps_per_period",
            math.nan,
            "time steps per period of the inertial runs",
        ),
        (
            "inertia_lubrication_taper",
            "inertial_lubrication_taper",
            math.nan,
            "lubrication taper of the inertial runs (0: the authors' cutoff)",
        ),
    ):
        ds[name] = scalar(_top(data, source, key, default), "1", long_name)
    return ds


def _partial_pre_shear(data: Mapping[str, Any], source: str) -> dict[str, Any]:
    """The hand-made partial pre-shear file as a pre_shear.py-like result (module docstring)."""

    def config(key: str) -> dict[str, Any]:
        if key not in data:
            raise AnalysisError(f"{source}: missing key {key!r}")
        try:
            return json.loads(data[key])
        except (TypeError, json.JSONDecodeError) as err:
            raise AnalysisError(f"{source}: key {key!r} is not a JSON run config ({err})") from err

    try:
        fresh_cfg, stage_cfg = config("config_json_fresh"), config("config_json_pre_shear_stage")
        fresh, pre = data["fresh"], data["pre_sheared"]
        strain = _number(stage_cfg["length"]["strain"], source, "config_json_pre_shear_stage")
        f_fresh = _number(
            fresh["active_fraction_per_period_max"], source, "fresh.active_fraction_per_period_max"
        )
        if f_fresh != 0:
            raise AnalysisError(
                f"{source}: key 'fresh.active_fraction_per_period_max' = {f_fresh!r}: the "
                "partial format records no per-period f_a of a fresh run with contacts"
            )
        fraction = np.asarray(pre["active_fraction_per_period"], dtype=float)
        periods = int(pre["periods_simulated"])
        runs = [
            {
                "name": "fresh",
                "Sr": fresh_cfg["Sr"],
                "periods": int(fresh["periods"]),
                "first_contact_period": fresh["first_contact_period"],
                "active_fraction_late": 0.0,
                "pre_shear_strain": 0.0,
            }
        ]
    except KeyError as err:
        raise AnalysisError(f"{source}: missing key {err} (partial pre-shear format)") from err
    except (TypeError, ValueError) as err:
        raise AnalysisError(f"{source}: malformed partial pre-shear record ({err})") from err
    if fraction.ndim != 1 or fraction.size != periods or periods < 1:
        raise AnalysisError(
            f"{source}: key 'pre_sheared.active_fraction_per_period' has {fraction.size} "
            f"values, 'periods_simulated' is {periods}"
        )
    contact = np.flatnonzero(fraction > 0)
    runs.append(
        {
            "name": "pre-sheared",
            "Sr": stage_cfg.get("Sr", fresh_cfg["Sr"]),
            "periods": periods,
            "first_contact_period": int(contact[0] + 1) if contact.size else None,
            "active_fraction_late": float(np.mean(fraction[periods // 2 :])),
            "pre_shear_strain": strain,
        }
    )
    return {
        "phi": fresh_cfg.get("phi"),
        "N": fresh_cfg.get("N"),
        "gamma0": fresh_cfg.get("gamma0"),
        "pre_shear_strain": strain,
        "runs": runs,
    }


def pre_shear_dataset(data: Mapping[str, Any], source: str) -> tuple[xr.Dataset, str]:
    """(the pre-shear part of the product, the format read: ``pre_shear.py`` or
    ``partial``)."""
    fmt = "pre_shear.py"
    if "runs" not in data and ("fresh" in data or "pre_sheared" in data):
        data, fmt = _partial_pre_shear(data, source), "partial"
    rows = _runs(
        data,
        source,
        ("fresh", "pre-sheared"),
        PARTIAL_RUN_KEYS if fmt == "partial" else REQUIRED_RUN_KEYS,
    )
    for i, row in enumerate(rows):
        if math.isnan(row["pre_shear_strain"]):
            raise AnalysisError(f"{source}: runs[{i}]: missing key 'pre_shear_strain'")
        if (row["pre_shear_strain"] == 0) != (row["name"] == "fresh"):
            raise AnalysisError(
                f"{source}: runs[{i}]: name {row['name']!r} with pre_shear_strain = "
                f"{row['pre_shear_strain']:g} (fresh runs have 0, pre-sheared ones > 0)"
            )
    ds = _runs_dataset(rows, "pre_shear_run", "pre-shear")
    for name, key, default, long_name in (
        ("pre_shear_strain", "pre_shear_strain", None, "steady pre-shear strain"),
        ("pre_shear_N", "N", DEFAULT_N, "particles"),
        ("pre_shear_phi", "phi", None, "volume fraction"),
        ("pre_shear_gamma0", "gamma0", None, "strain amplitude"),
    ):
        ds[name] = scalar(_top(data, source, key, default), "1", long_name)
    return ds, fmt


def protocol_effects_product(
    inertia: str | Path | None = None, pre_shear: str | Path | None = None
) -> xr.Dataset:
    """The product (module docstring) from the two result files; either may be None (or ""),
    then its variables are absent and the attribute ``<part>_file`` is "" (not measured)."""
    parts = []
    attrs: dict[str, Any] = {}
    for tag, path in (("inertia", inertia), ("pre_shear", pre_shear)):
        attrs[f"{tag}_file"] = str(path) if path else ""
        attrs[f"{tag}_file_sha256"] = ""
        if not path:
            continue
        source = str(path)
        data = load_json(path, tag.replace("_", "-"))
        attrs[f"{tag}_file_sha256"] = file_sha256(path)
        if tag == "inertia":
            parts.append(inertia_dataset(data, source))
        else:
            ds, attrs["pre_shear_format"] = pre_shear_dataset(data, source)
            parts.append(ds)
        # what was run on (the benchmark's words; absent in older files)
        attrs[f"{tag}_packing"] = str(data.get("packing", "")) or None
    ds = xr.merge(parts, combine_attrs="override") if parts else xr.Dataset()
    return finish(
        ds,
        title="protocol effects: what inertia and pre-shear change in the attraction onset",
        ratio_rule="ratios are over the Sr = inf run of the same scheme (or start)",
        **attrs,
    )
