"""Tables from per-run products, the fits, the Hamaker constant and the phase-diagram product."""

from __future__ import annotations

import json

import numpy as np
import pytest
import xarray as xr
from synthetic_runs import oscillatory_run, write_run

from sheared.analysis import PAPER_SR_C, AnalysisError, analyse_run, hamaker_constant
from sheared.analysis.hamaker_product import hamaker_product
from sheared.analysis.microstructure_fits import microstructure_fits
from sheared.analysis.phase_diagram_product import phase_diagram_product
from sheared.analysis.rheology_fits import loglog_slope, rheology_fits
from sheared.analysis.tables import (
    microstructure_table,
    oscillatory_viscosity_table,
    run_identity,
    steady_viscosity_table,
)


def test_a_product_without_run_identity_is_named(tmp_path, products):
    ds = xr.load_dataset(products["analyses_dir"] / "osc_0.4_1.0.nc")
    ds.attrs.pop("run_phi")
    ds.encoding["source"] = "old_product.nc"
    with pytest.raises(AnalysisError, match=r"old_product\.nc: no attribute 'run_phi'"):
        run_identity(ds)


def test_microstructure_table_needs_stroboscopic_runs(tmp_path):
    run = write_run(oscillatory_run(stroboscopic=False, n_periods=8), tmp_path / "r.nc")
    product = analyse_run(run)
    product.encoding["source"] = "r_analysis.nc"
    with pytest.raises(AnalysisError, match=r"r_analysis.nc: .*stroboscopic"):
        microstructure_table([product])


def test_protocols_are_not_mixed(products):
    with pytest.raises(AnalysisError, match="steady product given to the oscillatory table"):
        oscillatory_viscosity_table([products["analyses_dir"] / "steady_1.0.nc"])
    table = steady_viscosity_table([products["analyses_dir"] / "steady_1.0.nc"])
    assert table.sizes["case"] == 1 and table["Sr"].values.tolist() == [1.0]


def _table(sr, phi, eta):
    """A minimal oscillatory table: eta_abs (case, contribution) with the total only used."""
    n = len(sr)
    values = np.repeat(np.asarray(eta, float)[:, None], 5, axis=1)
    return xr.Dataset(
        {"eta_abs": (("case", "contribution"), values)},
        coords={
            "case": np.arange(n),
            "Sr": ("case", np.asarray(sr, float)),
            "phi": ("case", np.asarray(phi, float)),
            "contribution": ["stk", "lub", "ctt", "vdw", "total"],
        },
    )


def test_rheology_fits_recover_sr_c_and_alpha():
    sr = np.array([0.1, 0.3, 1.0, 3.0, 10.0, 30.0, 100.0, 300.0])
    rows_sr, rows_phi, rows_eta = [], [], []
    for phi, alpha, level in ((0.4, 0.3, 7.0), (0.5, 0.1, 17.0)):
        rows_sr += list(sr)
        rows_phi += [phi] * sr.size
        rows_eta += list(level * (np.minimum(sr, 10.0) / 10.0) ** -alpha)
    fits = rheology_fits(_table(rows_sr, rows_phi, rows_eta), n_boot=50)
    assert int(fits["Sr_c_fitted"]) == 1
    assert float(fits["Sr_c"]) == pytest.approx(10.0, rel=1e-6)
    assert float(fits["Sr_c_used"]) == float(fits["Sr_c"])
    np.testing.assert_allclose(fits["alpha"].values, [0.3, 0.1], rtol=1e-9)
    assert fits.attrs["Sr_c_origin"] == "fitted"


def test_rheology_fits_fall_back_to_the_paper_sr_c_with_a_note():
    fits = rheology_fits(_table([1.0, 10.0, 100.0], [0.4] * 3, [7.0, 6.0, 6.0]), n_boot=20)
    assert int(fits["Sr_c_fitted"]) == 0 and np.isnan(float(fits["Sr_c"]))
    assert float(fits["Sr_c_used"]) == PAPER_SR_C
    assert "too few distinct Sr" in fits.attrs["Sr_c_note"]
    assert fits.attrs["Sr_c_origin"].startswith("assumed")
    # alpha is then fitted below the paper's Sr < 100, as in its Fig. 2
    assert int(fits["alpha_fitted"].values[0]) == 1


def test_loglog_slope_from_two_points_propagates_their_errors():
    res = loglog_slope(np.array([1.0, 100.0]), np.array([2.0, 2.0]), np.array([0.2, 0.2]))
    assert res["slope"] == pytest.approx(0.0, abs=1e-15)
    # se(log10 y) = 0.1 / ln 10 per point, slope over 2 decades: sqrt(2) * that / 2
    assert res["slope_se"] == pytest.approx(np.sqrt(2) * 0.1 / np.log(10) / 2, rel=1e-12)
    with pytest.raises(AnalysisError, match="two distinct x"):
        loglog_slope(np.array([1.0, 1.0]), np.array([2.0, 3.0]))


def test_microstructure_fits_on_the_synthetic_sweep(products):
    fits = xr.load_dataset(products["micro_fits"])
    # the sweep's f_a grows as Sr^-0.4 below its Sr_c = 10 (heavy-tailed clusters on top)
    assert int(fits["beta_fitted"]) == 1
    assert float(fits["beta"]) == pytest.approx(-0.4, abs=0.1)
    assert float(fits["dnorm_slope"]) < -0.3
    assert int(fits["pn_fitted"]) == 1 and float(fits["pn_exponent"]) < -2
    np.testing.assert_allclose(fits["P"].sum(), 1.0)


def test_zero_activity_is_left_out_of_the_log_fit_and_counted(products):
    micro = xr.load_dataset(products["microstructure"])
    rheology = xr.load_dataset(products["rheology"])
    micro["f_a_inf"].values[:] = 0.0
    fits = microstructure_fits(micro, rheology)
    assert int(fits["beta_fitted"]) == 0 and np.isnan(float(fits["beta"]))
    assert int(fits["beta_n_excluded"]) > 0
    assert "at least 3 points" in fits.attrs["beta_note"]


def test_hamaker_product_uses_the_onset_and_sr_c_used(products):
    ham = xr.load_dataset(products["hamaker"])
    rheology = xr.load_dataset(products["rheology"])
    assert int(ham["hamaker_ok"]) == 1 and int(ham["experiment_synthetic"]) == 1
    expected = hamaker_constant(float(ham["onset_rate"]), float(rheology["Sr_c_used"]))
    assert float(ham["hamaker_constant"]) == pytest.approx(
        float(expected["hamaker_constant"]), rel=1e-12
    )
    # the synthetic set's model onset is 92.5 1/s
    assert 60 < float(ham["onset_rate"]) < 130
    assert "synthetic" in ham.attrs["data_label"]


def test_hamaker_without_an_onset_is_flagged(products):
    master = xr.load_dataset(products["master_curve"])
    master["eta_star_R"].values[:] = np.nan
    ham = hamaker_product(master, xr.load_dataset(products["rheology"]), n_boot=10)
    assert int(ham["hamaker_ok"]) == 0 and np.isnan(float(ham["hamaker_constant"]))
    assert "no usable point" in ham.attrs["onset_note"]
    pd = phase_diagram_product(ham)
    assert np.isnan(float(pd["gamma0_omega_c_reference"]))
    assert "no Hamaker constant" in pd.attrs["reference_note"]


def test_phase_diagram_reference_numbers(products):
    pd = xr.load_dataset(products["phase_diagram"])
    ham = xr.load_dataset(products["hamaker"])
    # Sr_c cancels: gamma0_omega^c = (gamma0 omega)_c / omega
    assert float(pd["gamma0_omega_c_reference"]) == pytest.approx(
        float(ham["onset_rate"]) / 5.0, rel=1e-9
    )
    assert float(pd["gamma0_phi_c_reference"]) == pytest.approx(0.82, rel=1e-12)
    assert float(pd["window_volume"]) > 0
    assert json.loads(pd.attrs["config_json"])["inputs"] == [str(products["hamaker"])]


def test_contact_onset_is_the_first_contact_after_a_contact_free_period():
    from sheared.analysis.activity import contact_onset

    # the packing's contact closes in period 2; attraction makes a new one in period 4
    assert contact_onset(np.array([0.004, 0.0, 0.0, 0.004, 0.0])) == (2.0, 4.0, 5)
    free, onset, periods = contact_onset(np.zeros(5))
    assert free == 1.0 and np.isnan(onset) and periods == 5
    free, onset, _ = contact_onset(np.full(3, 0.01))  # never free of contacts
    assert np.isnan(free) and np.isnan(onset)
