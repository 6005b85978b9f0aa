"""Provenance attributes: content, encoding of awkward values, and a netCDF round trip."""

from __future__ import annotations

import hashlib
import json

import numpy as np
import pytest
import xarray as xr

from sheared import provenance
from sheared.netcdf import SchemaError, write_dataset

CONFIG = {
    "phi": 0.4,
    "flags": {"friction": True, "attraction": False},
    "seed": None,
    "Sr": [1.0, 10.0],
    "name": "case-α",
}


def test_required_attributes_present_and_typed():
    attrs = provenance.global_attributes(CONFIG, "test product", action="pytest")
    for key in (
        "Conventions",
        "title",
        "source",
        "history",
        "references",
        "config_json",
        "config_sha256",
        "library_versions",
        "platform",
    ):
        assert isinstance(attrs[key], str) and attrs[key], key
    assert provenance.PAPER_DOI in attrs["references"]
    assert attrs["source"].startswith("sheared ")
    assert "pytest" in attrs["history"]
    versions = json.loads(attrs["library_versions"])
    assert {"numpy", "xarray", "netCDF4", "python"} <= set(versions)
    assert versions["numpy"] == np.__version__


def test_config_hash_is_sha256_of_canonical_json_and_order_independent():
    attrs = provenance.global_attributes(CONFIG, "t")
    expected = hashlib.sha256(attrs["config_json"].encode()).hexdigest()
    assert attrs["config_sha256"] == expected
    reordered = dict(reversed(list(CONFIG.items())))
    assert provenance.config_sha256(reordered) == expected
    changed = {**CONFIG, "phi": 0.41}
    assert provenance.config_sha256(changed) != expected


@pytest.mark.parametrize(
    ("value", "encoded"),
    [
        (None, "null"),
        (True, "true"),
        (np.bool_(False), "false"),
        ({"b": 1, "a": [1, 2]}, '{"a":[1,2],"b":1}'),
        (["x", 1], '["x",1]'),
        ([True, False], "[true,false]"),
        (3, 3),
        (2.5, 2.5),
        ("text", "text"),
    ],
)
def test_encode_attribute(value, encoded):
    assert provenance.encode_attribute(value) == encoded


def test_numeric_lists_become_arrays_and_unknown_types_fail():
    np.testing.assert_array_equal(provenance.encode_attribute([1, 2, 3]), [1, 2, 3])
    with pytest.raises(TypeError, match="cannot store a object"):
        provenance.encode_attribute(object())


def test_extra_attributes_cannot_overwrite_standard_ones():
    with pytest.raises(ValueError, match="config_sha256"):
        provenance.global_attributes(CONFIG, "t", extra={"config_sha256": "x"})


def test_round_trip_through_netcdf(tmp_path):
    extra = {"seeds": [1, 2], "wall_time_s": 1.5, "converged": True, "note": None, "meta": {"k": 1}}
    attrs = provenance.global_attributes(CONFIG, "round trip", extra=extra)
    ds = xr.Dataset(
        {"x": ("t", np.arange(3.0), {"units": "1", "long_name": "x", "flag": True})},
        coords={"t": ("t", np.arange(3), {"units": "s", "long_name": "time"})},
        attrs=attrs,
    )
    path = write_dataset(ds, tmp_path / "out.nc")
    with xr.open_dataset(path) as back:
        for key, value in attrs.items():
            if isinstance(value, np.ndarray):
                np.testing.assert_array_equal(back.attrs[key], value)
            else:
                assert back.attrs[key] == value, key
        assert json.loads(back.attrs["config_json"]) == CONFIG
        assert provenance.decode_attribute(back.attrs["converged"]) is True
        assert provenance.decode_attribute(back.attrs["note"]) is None
        assert provenance.decode_attribute(back.attrs["meta"]) == {"k": 1}
        assert back["x"].attrs["flag"] == "true"
        np.testing.assert_array_equal(back.attrs["seeds"], [1, 2])
    assert not list(tmp_path.glob(".*part")), "temporary file left behind"


def test_write_refuses_variables_without_units(tmp_path):
    ds = xr.Dataset({"y": ("t", np.zeros(2), {"long_name": "y"})})
    with pytest.raises(SchemaError, match=r"y \(missing units"):
        write_dataset(ds, tmp_path / "bad.nc")
    assert not (tmp_path / "bad.nc").exists()


def test_failed_write_leaves_no_file(tmp_path, monkeypatch):
    ds = xr.Dataset({"y": ("t", np.zeros(2), {"long_name": "y", "units": "1"})})

    def boom(self, path, **kwargs):
        with open(path, "wb") as handle:
            handle.write(b"partial")
        raise RuntimeError("killed")

    monkeypatch.setattr(xr.Dataset, "to_netcdf", boom)
    with pytest.raises(RuntimeError, match="killed"):
        write_dataset(ds, tmp_path / "out.nc")
    assert list(tmp_path.iterdir()) == []


def test_written_file_has_the_usual_permissions(tmp_path):
    import os
    import stat

    ds = xr.Dataset({"y": ("t", np.zeros(2), {"long_name": "y", "units": "1"})})
    path = write_dataset(ds, tmp_path / "out.nc")
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~umask
