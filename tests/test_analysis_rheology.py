"""Oscillatory and steady rheology: known answers, conventions, transient and error bars."""

from __future__ import annotations

import numpy as np
import pytest
from synthetic_runs import oscillatory_run, steady_run

from sheared.analysis import (
    AnalysisError,
    oscillatory_periods,
    oscillatory_rheology,
    steady_rheology,
)

ETA_P = {"stk": 2.0, "lub": 3.7, "ctt": 0.25, "vdw": 0.002}
ETA_PP = {"stk": 0.0, "lub": 0.04, "ctt": -0.01, "vdw": 0.003}


def _expected(table):
    values = np.array([table[c] for c in ("stk", "lub", "ctt", "vdw")])
    return np.append(values, values.sum())


@pytest.mark.parametrize("include_t0", [True, False])
def test_sinusoid_recovered_to_1e_10_with_harmonic_and_offsets(include_t0):
    run = oscillatory_run(
        eta_prime=ETA_P,
        eta_double_prime=ETA_PP,
        third_harmonic=0.7,
        samples_per_period=32,
        n_periods=8,
        include_t0=include_t0,
        stroboscopic=False,
    )
    res = oscillatory_rheology(run)
    assert int(res["transient_periods"]) == 0
    np.testing.assert_allclose(res["eta_prime_mean"].values, _expected(ETA_P), rtol=0, atol=1e-10)
    np.testing.assert_allclose(
        res["eta_double_prime_mean"].values, _expected(ETA_PP), rtol=0, atol=1e-10
    )
    np.testing.assert_allclose(
        res["eta_abs_mean"].values,
        np.hypot(_expected(ETA_P), _expected(ETA_PP)),
        rtol=0,
        atol=1e-10,
    )
    # every period, not only the mean
    np.testing.assert_allclose(
        res["eta_prime"].sel(contribution="lub").values, ETA_P["lub"], rtol=0, atol=1e-10
    )
    assert res.sizes["period"] == 8
    np.testing.assert_allclose(res["gamma_tot"].values, 4 * 0.05 * np.arange(1, 9))


def test_sign_conventions_from_strain_and_rate_of_the_run_file():
    """An elastic solid Sigma = G gamma gives eta'' = G/omega > 0; a fluid Sigma = eta gdot
    gives eta' = eta. Built from the run's own strain and gamma_dot, not from the generator."""
    run = oscillatory_run(samples_per_period=40, n_periods=5, stroboscopic=False)
    G, eta = 3.0, 1.5
    omega = run.attrs["omega"]
    stress = run["stress"].values.copy()
    stress[:, :, 3] = 0.0
    stress[:, 1, 3] = G * run["strain"].values  # lub: elastic
    stress[:, 2, 3] = eta * run["gamma_dot"].values  # ctt: viscous (gdot_ref = 1)
    run["stress"].values = stress
    res = oscillatory_rheology(run)
    lub, ctt = res.sel(contribution="lub"), res.sel(contribution="ctt")
    assert float(lub["eta_double_prime_mean"]) == pytest.approx(G / omega, abs=1e-12)
    assert float(lub["eta_double_prime_mean"]) > 0
    assert float(lub["eta_prime_mean"]) == pytest.approx(0.0, abs=1e-12)
    assert float(ctt["eta_prime_mean"]) == pytest.approx(eta, abs=1e-12)
    assert float(ctt["eta_double_prime_mean"]) == pytest.approx(0.0, abs=1e-12)


def test_partial_last_period_is_dropped_and_t0_belongs_to_no_period():
    run = oscillatory_run(n_periods=6, samples_per_period=16, stroboscopic=False)
    cut = run.isel(sample=slice(0, 16 * 5 + 9))  # t = 0 plus 5 periods plus half a period
    res = oscillatory_periods(cut)
    assert res["period"].values.tolist() == [1, 2, 3, 4, 5]
    full = oscillatory_periods(run)
    np.testing.assert_allclose(res["eta_prime"].values, full["eta_prime"].values[:5])


def test_non_uniform_sampling_is_an_error():
    run = oscillatory_run(n_periods=5, samples_per_period=16, stroboscopic=False)
    t = run["time"].values.copy()
    t[20] += 0.3 * (t[21] - t[20])
    run = run.assign_coords(time=("sample", t))
    run = run.assign_coords(strain=("sample", 0.05 * np.sin(t / 0.05)))
    with pytest.raises(AnalysisError, match=r"period\(s\) \[2\] are not sampled uniformly"):
        oscillatory_periods(run)


def test_time_origin_is_checked_against_the_strain():
    run = oscillatory_run(n_periods=5, samples_per_period=16, stroboscopic=False)
    run = run.assign_coords(strain=("sample", 0.05 * np.cos(run["time"].values / 0.05)))
    with pytest.raises(AnalysisError, match="strain deviates from gamma0 sin"):
        oscillatory_periods(run)


def test_noise_within_error_bar_single_run():
    run = oscillatory_run(noise=0.2, n_periods=30, samples_per_period=32, seed=7)
    res = oscillatory_rheology(run)
    truths = {
        "eta_prime_mean": _expected({"stk": 2.0, "lub": 3.0, "ctt": 0.5, "vdw": 0.01}),
        "eta_double_prime_mean": _expected({"stk": 0.0, "lub": 0.03, "ctt": 0.02, "vdw": -0.005}),
    }
    for name, truth in truths.items():
        est = res[name].values
        assert np.all(np.abs(est - truth) <= res[f"{name}_ci95"].values), name
        assert np.all(res[f"{name}_se"].values > 0)


def test_batch_means_error_bars_have_nominal_coverage():
    """Over 120 noisy runs the 95 % interval must hold the true value about 95 % of the time;
    a standard error off by a factor 1.5 either way would fail this."""
    truth = 3.0
    hits, z = 0, []
    base = oscillatory_run(n_periods=20, samples_per_period=16, stroboscopic=False)
    rng = np.random.default_rng(2024)
    clean = base["stress"].values
    for _ in range(120):
        noisy = clean.copy()
        noisy[:, 1, 3] += rng.normal(scale=0.5, size=noisy.shape[0])
        run = base.copy()
        run["stress"] = run["stress"].copy(data=noisy)
        res = oscillatory_rheology(run, discard_periods=0).sel(contribution="lub")
        err = float(res["eta_prime_mean"]) - truth
        hits += abs(err) <= float(res["eta_prime_mean_ci95"])
        z.append(err / float(res["eta_prime_mean_se"]))
    assert 0.89 <= hits / 120 <= 0.99
    assert 0.8 <= np.std(z) <= 1.25


def test_transient_is_detected_and_discarded():
    run = oscillatory_run(
        transient_amplitude=2.0, transient_periods=3.0, n_periods=40, noise=0.05, seed=3
    )
    res = oscillatory_rheology(run)
    d = int(res["transient_periods"])
    assert 8 <= d <= 20
    assert int(res["n_periods_used"]) == 40 - d
    lub = res.sel(contribution="lub")
    assert abs(float(lub["eta_prime_mean"]) - 3.0) <= float(lub["eta_prime_mean_ci95"])
    forced = oscillatory_rheology(run, discard_periods=0).sel(contribution="lub")
    assert float(forced["eta_prime_mean"]) - 3.0 > 0.3  # keeping the transient biases it


def test_too_few_periods_is_a_clear_error():
    run = oscillatory_run(n_periods=3, samples_per_period=16, stroboscopic=False)
    with pytest.raises(AnalysisError, match=r"only 3 value.*at least 4"):
        oscillatory_rheology(run)


def test_steady_rheology_known_answers():
    normal = {
        "stk": (0.0, 0.0, 0.0),
        "lub": (-0.5, -1.0, -0.8),
        "ctt": (-0.2, -0.4, -0.3),
        "vdw": (0.01, 0.02, 0.01),
    }
    run = steady_run(strain=6.0, eta={"lub": 3.3}, normal=normal)
    res = steady_rheology(run)
    n = np.array([normal[c] for c in ("stk", "lub", "ctt", "vdw")])
    n = np.vstack([n, n.sum(axis=0)])
    np.testing.assert_allclose(
        res["eta_r_mean"].values, [2.0, 3.3, 0.5, 0.01, 5.81], rtol=0, atol=1e-12
    )
    np.testing.assert_allclose(res["N1_mean"].values, n[:, 0] - n[:, 1], atol=1e-12)
    np.testing.assert_allclose(res["N2_mean"].values, n[:, 1] - n[:, 2], atol=1e-12)
    np.testing.assert_allclose(res["Pi_mean"].values, -n.sum(axis=1) / 3, atol=1e-12)
    assert int(res["transient_bins"]) == 0
    assert res["eta_r_mean"].attrs["units"] == "mu"
    assert res["N1_mean"].attrs["units"] == "mu*gdot_ref"


def test_steady_startup_transient_is_cut():
    run = steady_run(strain=8.0, transient_amplitude=1.0, transient_strain=0.4, noise=0.02)
    res = steady_rheology(run, bin_strain=0.25)
    assert int(res["transient_bins"]) >= 4
    tot = res.sel(contribution="total")
    assert abs(float(tot["eta_r_mean"]) - 5.51) <= float(tot["eta_r_mean_ci95"])


def test_protocol_mismatch_is_an_error():
    with pytest.raises(AnalysisError, match="needs a oscillatory run, this one is steady"):
        oscillatory_rheology(steady_run())
    with pytest.raises(AnalysisError, match="needs a steady run"):
        steady_rheology(oscillatory_run(stroboscopic=False))


def test_missing_attribute_names_the_run_file(tmp_path):
    from synthetic_runs import write_run

    run = oscillatory_run(n_periods=5, stroboscopic=False)
    del run.attrs["gamma0"]
    path = write_run(run, tmp_path / "nogamma.nc")
    with pytest.raises(AnalysisError, match=r"nogamma\.nc: cannot compute .*'gamma0'"):
        oscillatory_rheology(path)


def test_recorded_schedule_splits_the_periods_as_the_time_stamps_do():
    """A run file that records samples_per_period is split by it, with the same result as the
    time stamps give; a sample off the recorded schedule is an error naming it."""
    run = oscillatory_run(
        eta_prime=ETA_P, samples_per_period=16, n_periods=5, include_t0=False, stroboscopic=False
    )
    inferred = oscillatory_periods(run)
    recorded = run.copy()
    recorded.attrs["samples_per_period"] = 16
    by_schedule = oscillatory_periods(recorded)
    assert by_schedule["period"].values.tolist() == [1, 2, 3, 4, 5]
    np.testing.assert_array_equal(by_schedule["eta_prime"].values, inferred["eta_prime"].values)
    wrong = run.copy()
    wrong.attrs["samples_per_period"] = 8
    with pytest.raises(AnalysisError, match=r"sample 0 is not at the instant of the recorded"):
        oscillatory_periods(wrong)
