"""Ingestion of experimental data (``sheared ingest``): three tidy products from a manifest.

Three tidy products are made from the exports of a manifest (every variable carries ``units``
and ``long_name``; relative viscosities are divided by the manifest's eta0):

``oscillatory`` (:mod:`sheared.experiments.oscillatory`)
    Every oscillation data point with eta'_R, eta''_R and |eta*|_R against the accumulated
    strain gamma_tot, plus one row per step.

``master_curve`` (:mod:`sheared.experiments.master_curve`)
    One row per oscillatory time sweep: the steady-state |eta*|_R, eta'_R and eta''_R (with
    uncertainties) against the peak strain rate gamma0*omega, by the last-cycles rule.

``steady`` (:mod:`sheared.experiments.steady`)
    Every steady-shear point: eta_R = eta/eta0 and N1 against the shear rate, with per-step
    means and the slope of N1 against the rate.

The steps used are chosen by :mod:`sheared.experiments.series`; the rules are stated in each
product's module and attributes.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import xarray as xr

from sheared.experiments import DEFAULT_LAST_FRACTION, DEFAULT_MIN_POINTS, DEFAULT_RTOL
from sheared.experiments.manifest import load_manifest
from sheared.experiments.master_curve import master_curve_dataset
from sheared.experiments.oscillatory import oscillatory_dataset
from sheared.experiments.series import Series, read_exports, select_series
from sheared.experiments.steady import steady_dataset


@dataclass
class IngestResult:
    """What :func:`ingest` made."""

    paths: dict[str, Path]
    datasets: dict[str, xr.Dataset]
    series: list[Series] = field(default_factory=list)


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
