"""Derived datasets: the synthetic demonstration set end to end, known answers of the rules,
and real exports run through the same ingestion with no code change."""

from __future__ import annotations

import hashlib
import json
import shutil
import warnings

import numpy as np
import pytest
import xarray as xr
from experiments_helpers import ARES, TRIOS4, manifest_text, osc_step, trios5_text

from sheared.experiments import SYNTHETIC_LABEL
from sheared.experiments.errors import IngestWarning, ManifestError, MissingColumnError
from sheared.experiments.exports import read_export
from sheared.experiments.ingest import ingest
from sheared.experiments.manifest import load_manifest
from sheared.experiments.master_curve import master_curve_dataset, window_estimate
from sheared.experiments.onset import fit_onset
from sheared.experiments.oscillatory import nominal_value, oscillatory_dataset
from sheared.experiments.series import select_series
from sheared.experiments.trios_writer import StepTable
from sheared.netcdf import check_metadata
from sheared.provenance import decode_attribute


@pytest.fixture(scope="module")
def synthetic(repo_root, tmp_path_factory):
    """The shipped demonstration set, ingested once."""
    out = tmp_path_factory.mktemp("synthetic")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        result = ingest(repo_root / "data" / "experiments" / "manifest.yaml", out)
    return result


def reopen(path):
    with xr.open_dataset(path) as ds:
        return ds.load()


# ------------------------------------------------------------------------ synthetic end to end


def test_products_written_with_metadata_and_provenance(synthetic, repo_root):
    assert set(synthetic.paths) == {"oscillatory", "master_curve", "steady"}
    for name, path in synthetic.paths.items():
        ds = reopen(path)
        check_metadata(ds, source=name)
        assert ds.attrs["product"] == name
        assert ds.attrs["data_label"] == SYNTHETIC_LABEL
        assert ds.attrs["synthetic"] == "true"
        assert "config_sha256" in ds.attrs and "library_versions" in ds.attrs
        shas = decode_attribute(ds.attrs["source_sha256"])
        assert decode_attribute(ds.attrs["source_files"]) == list(shas)
        for file, sha in shas.items():
            data = (repo_root / "data" / "experiments" / file).read_bytes()
            assert sha == hashlib.sha256(data).hexdigest()
        config = json.loads(ds.attrs["config_json"])
        assert config["manifest"]["exports"][0]["phi"] == 0.2


def test_oscillatory_layout(synthetic):
    osc = reopen(synthetic.paths["oscillatory"])
    assert osc.sizes == {"point": 81 * 16, "series": 81}
    assert set(osc["series_kind"].values) == {"time_sweep"}
    assert sorted(set(osc["series_gamma0"].values)) == [
        0.005,
        0.01,
        0.02,
        0.05,
        0.1,
        0.2,
        0.5,
        1.0,
        2.0,
    ]
    assert sorted(set(osc["series_omega"].values)) == [5.0, 50.0, 200.0]
    assert sorted(set(osc["series_phi"].values)) == [0.2, 0.3, 0.4]
    for var, units in [("gamma_tot", "1"), ("eta_prime_R", "1"), ("omega", "rad s-1")]:
        assert osc[var].dims == ("point",) and osc[var].attrs["units"] == units
    assert "'Loss modulus' / 'Angular frequency'" in osc["eta_prime_R"].attrs["derived_from"]
    # gamma_tot = 4 gamma0 n_cyc with n_cyc = omega t / (2 pi) at constant omega
    first = osc["series_id"].values == 0
    t, g0, w = osc["step_time"].values[first], osc["series_gamma0"].values[0], 5.0
    np.testing.assert_allclose(osc["n_cyc"].values[first], w * t / (2 * np.pi), rtol=1e-6)
    np.testing.assert_allclose(
        osc["gamma_tot"].values[first], 4 * g0 * w * t / (2 * np.pi), rtol=1e-6
    )


def test_synthetic_model_features(synthetic):
    osc = reopen(synthetic.paths["oscillatory"])
    ratio = osc["eta_prime_R"] / osc["eta_double_prime_R"]
    assert float(ratio.median()) == pytest.approx(100.0, rel=0.05)  # eta'_R ~ 100 eta''_R
    master = reopen(synthetic.paths["master_curve"])
    assert master.sizes["series"] == 81
    for phi in (0.2, 0.3, 0.4):
        sel = master.phi.values == phi
        rate, eta = master.rate.values[sel], master.eta_star_R.values[sel]  # sorted by rate
        # decreasing below the onset (up to the noise), a plateau above it
        assert np.all(np.diff(eta[rate < 30]) < 0.02 * eta[0])
        assert eta[rate < 1].min() > 1.5 * eta[rate > 150].mean()
        plateau = eta[rate > 150]
        assert plateau.std() / plateau.mean() < 0.02
    steady = reopen(synthetic.paths["steady"])
    assert steady.sizes["series"] == 3
    assert np.all(steady.series_eta_R_std / steady.series_eta_R_mean < 0.02)  # constant eta_R
    assert np.all(steady.series_n1_slope < 0)  # N1 negative and linear in the rate
    resid = steady.N1 - steady.series_n1_slope.values[steady.series_id.values] * steady.shear_rate
    assert float(np.abs(resid).max()) < 5.0  # Pa, the model's N1 noise is 1 Pa


def test_onset_recovered_from_synthetic_master_curve(synthetic):
    """The model's onset (92.5 1/s, A = 4e-19 J) comes back: a check of the pipeline only."""
    onset = fit_onset(reopen(synthetic.paths["master_curve"]))
    assert onset["rate_c"] == pytest.approx(92.5, rel=0.1)
    assert onset["hamaker"] == pytest.approx(4.0e-19, rel=0.1)
    assert onset["rate_c_low"] <= onset["rate_c"] <= onset["rate_c_high"]
    assert onset["alpha"][0.4] == pytest.approx(0.25, abs=0.03)
    assert onset["alpha"][0.2] < onset["alpha"][0.3] < onset["alpha"][0.4]


# ------------------------------------------------------------------------ rules, known answers


def test_window_estimate_known_answer():
    g = np.arange(1.0, 11.0)  # 10 points, gamma_tot 1..10
    v = np.where(g >= 8.0, [0, 0, 0, 0, 0, 0, 0, 1.0, 1.2, 0.8], 5.0)
    est = window_estimate(g, v, last_fraction=0.2, min_points=3)
    # window: gamma_tot >= 0.8 * 10 -> the last three points
    assert est["n"] == 3 and (est["start"], est["end"]) == (8.0, 10.0)
    assert est["mean"] == pytest.approx(1.0)
    slope = -0.1  # least squares through (8, 1.0), (9, 1.2), (10, 0.8)
    expected = np.sqrt(np.var([1.0, 1.2, 0.8], ddof=1) / 3 + (abs(slope) * 2.0 / 2) ** 2)
    assert est["uncertainty"] == pytest.approx(expected)
    assert est["drift"] == pytest.approx(slope * 2.0 / 1.0)
    # too few points in the fraction: the last min_points are used
    assert window_estimate(g, v, last_fraction=0.05, min_points=4)["n"] == 4


def test_window_of_a_flat_series_has_zero_drift():
    est = window_estimate(np.linspace(0, 100, 11), np.full(11, 3.0), 0.3, 3)
    assert est["mean"] == 3.0
    assert est["uncertainty"] == pytest.approx(0.0, abs=1e-12)
    assert est["drift"] == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize(
    ("median", "nominal"),
    [(0.09994, 0.1), (0.010007, 0.01), (0.0333, 0.0333), (0.02493, 0.025), (1.996, 2.0)],
)
def test_nominal_values(median, nominal):
    assert nominal_value(median) == pytest.approx(nominal, rel=1e-12)


def test_master_curve_rejects_bad_rule_parameters(synthetic):
    osc = synthetic.datasets["oscillatory"]
    with pytest.raises(ValueError, match="last_fraction"):
        master_curve_dataset(osc, last_fraction=0.0)


def test_master_curve_rule_stated_in_attributes(synthetic):
    master = reopen(synthetic.paths["master_curve"])
    assert "gamma_tot >= (1 - 0.2) * max(gamma_tot)" in master.attrs["steady_state_rule"]
    assert "sqrt(s^2/n + (|b| w/2)^2)" in master.attrs["uncertainty_rule"]
    assert master.attrs["last_fraction"] == 0.2 and master.attrs["min_points"] == 3
    assert np.all(master.n_window >= 3)
    assert np.all(master.eta_star_R_uncertainty > 0)


# ------------------------------------------------------------------------ real files, bad input


def test_real_fixture_through_the_ingestion_without_code_change(tmp_path):
    data = tmp_path / "data"
    data.mkdir()
    shutil.copy(ARES, data / "ares.txt")
    shutil.copy(TRIOS4, data / "old.txt")
    (data / "manifest.yaml").write_text(
        manifest_text(
            {"file": "ares.txt", "sample": "TTS polymer", "phi": 0.1, "eta0": 1.0},
            {"file": "old.txt", "layout": "trios4", "phi": 0.2, "eta0": 2.0},
        )
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        result = ingest(data / "manifest.yaml", tmp_path / "out")
    osc = reopen(result.paths["oscillatory"])
    assert osc.sizes["series"] == 22 and osc.sizes["point"] == 20 * 17 + 2 * 29
    assert "frequency_sweep" in set(osc["series_kind"].values)
    assert osc.attrs["synthetic"] == "false" and osc.attrs["data_label"] == ""
    first = osc["series_id"].values == 0
    assert osc["eta_star_R"].values[first][0] == pytest.approx(16819.5, rel=1e-5)  # eta0 = 1
    steady = reopen(result.paths["steady"])
    assert steady.sizes == {"point": 223, "series": 1}
    assert steady["eta_R"].values[0] == pytest.approx(5869.568359375 / 2.0)
    assert reopen(result.paths["master_curve"]).sizes["series"] == 0


def write_export(tmp_path, text, name="run.txt"):
    (tmp_path / name).write_text(text, encoding="utf-8")
    return tmp_path / name


def test_missing_required_column(tmp_path):
    step = osc_step()
    k = step.names.index("Storage modulus")
    names = [n for i, n in enumerate(step.names) if i != k]
    units = [u for i, u in enumerate(step.units) if i != k]
    rows = [[c for i, c in enumerate(r) if i != k] for r in step.rows]
    text = trios5_text(StepTable(step.name, names, units, rows))
    path = write_export(tmp_path, text)
    (tmp_path / "m.yaml").write_text(manifest_text({"file": "run.txt", "protocol": "oscillation"}))
    manifest = load_manifest(tmp_path / "m.yaml")
    exports = {0: read_export(path, check_identities=False)}
    line = text.split("\n").index("Variables\t" + "\t".join(names)) + 1
    with pytest.raises(
        MissingColumnError,
        match=rf"^{path}:{line}: column 'Storage modulus': required column missing: step "
        r"'Oscillation time' has no 'Storage modulus' column",
    ):
        select_series(manifest, exports)


def test_missing_column_for_steady_protocol(tmp_path):
    write_export(tmp_path, trios5_text(osc_step()))
    (tmp_path / "m.yaml").write_text(manifest_text({"file": "run.txt", "protocol": "steady_shear"}))
    manifest = load_manifest(tmp_path / "m.yaml")
    with pytest.raises(MissingColumnError, match=r"column 'Shear rate'.*steady-shear"):
        select_series(manifest, {0: read_export(tmp_path / "run.txt")})


def test_unknown_step_in_manifest(tmp_path):
    write_export(tmp_path, trios5_text(osc_step()))
    (tmp_path / "m.yaml").write_text(manifest_text({"file": "run.txt", "steps": "[Nope]"}))
    manifest = load_manifest(tmp_path / "m.yaml")
    with pytest.raises(ManifestError, match=r"column 'exports\[0\]\.steps\[0\]': step 'Nope'"):
        select_series(manifest, {0: read_export(tmp_path / "run.txt")})


def test_unclassifiable_step_is_reported_not_dropped_silently(tmp_path):
    other = StepTable("Peak hold", ["Step time", "Gap"], ["s", "mm"], [["1", "1.0"]])
    write_export(tmp_path, trios5_text(osc_step(), other))
    (tmp_path / "m.yaml").write_text(manifest_text({"file": "run.txt"}))
    manifest = load_manifest(tmp_path / "m.yaml")
    with pytest.warns(IngestWarning, match=r"step 'Peak hold' not used"):
        series = select_series(manifest, {0: read_export(tmp_path / "run.txt")})
    assert [s.step.name for s in series] == ["Oscillation time"]


def test_empty_cells_in_needed_columns_warn_with_lines(tmp_path):
    step = osc_step(n=4)
    step.rows[1][0] = ""  # no step time
    text = trios5_text(step)
    write_export(tmp_path, text)
    (tmp_path / "m.yaml").write_text(manifest_text({"file": "run.txt"}))
    manifest = load_manifest(tmp_path / "m.yaml")
    series = select_series(manifest, {0: read_export(tmp_path / "run.txt")})
    line = text.split("\n").index("Data point\t" + "\t".join(step.rows[1])) + 1
    with pytest.warns(IngestWarning, match=rf":{line}: column 'Step time': 1 empty"):
        osc = oscillatory_dataset(series)
    assert osc.sizes["point"] == 3


def test_header_label_disagreeing_with_manifest_warns(tmp_path, repo_root):
    shutil.copy(repo_root / "data" / "experiments" / "synthetic_phi20.txt", tmp_path / "s.txt")
    (tmp_path / "m.yaml").write_text(manifest_text({"file": "s.txt", "phi": 0.2}))
    with pytest.warns(IngestWarning, match="says it is synthetic demonstration data"):
        ingest(tmp_path / "m.yaml", tmp_path / "out")
