"""The cluster-snapshot product of Fig. 4d (sheared cluster-snapshot)."""

from __future__ import annotations

import numpy as np
import xarray as xr

from sheared.analysis.snapshot import CLUSTERED, INACTIVE, LOOSE
from sheared.cli import main


def test_snapshot_product_categories_and_provenance(products, tmp_path):
    out = tmp_path / "snapshot.nc"
    assert main(["cluster-snapshot", str(products["snapshot"]), "-o", str(out)]) == 0
    snap = xr.load_dataset(out)
    label, active, category = (snap[v].values for v in ("label", "active", "category"))
    assert np.array_equal(category == CLUSTERED, label >= 0)
    assert np.array_equal(category == LOOSE, (label < 0) & (active == 1))
    assert np.array_equal(category == INACTIVE, (label < 0) & (active == 0))
    assert int(snap["n_clusters"]) == (int(label.max()) + 1 if (label >= 0).any() else 0)
    with xr.open_dataset(products["snapshot"]) as run:
        assert float(snap["phi"]) == float(run.attrs["phi"])
        assert float(snap["Sr"]) == float(run.attrs["Sr"])
    for name, var in snap.variables.items():
        assert {"units", "long_name"} <= set(var.attrs), name
    assert "config_sha256" in snap.attrs and str(products["snapshot"]) in snap.attrs["config_json"]


def test_snapshot_of_a_missing_run_fails_with_its_name(tmp_path, capsys):
    missing = tmp_path / "absent.nc"
    assert main(["cluster-snapshot", str(missing), "-o", str(tmp_path / "s.nc")]) == 2
    assert str(missing) in capsys.readouterr().err
