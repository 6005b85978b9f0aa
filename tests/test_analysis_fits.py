"""Discrete power-law MLE, log-log fits and the two-regime Sr_c fit: known answers."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.special import zeta

from sheared.analysis import AnalysisError, fit_discrete_power_law, power_law_fit, two_regime_fit
from sheared.analysis.powerlaw import sample_discrete_power_law


def test_discrete_power_law_exponent_within_two_sigma():
    rng = np.random.default_rng(11)
    sizes = sample_discrete_power_law(3.33, 2, 3000, rng=rng)
    fit = fit_discrete_power_law(sizes)
    s, se = float(fit["exponent"]), float(fit["exponent_se"])
    assert abs(s - 3.33) < 2 * se
    assert 0.02 < se < 0.08
    assert int(fit["n_min"]) == 2 and int(fit["n_tail"]) == 3000
    assert float(fit["exponent_ci_low"]) < 3.33 < float(fit["exponent_ci_high"])


def test_likelihood_is_maximal_at_the_estimate_and_se_matches_scatter():
    rng = np.random.default_rng(12)
    sizes = sample_discrete_power_law(2.5, 3, 500, rng=rng)
    fit = fit_discrete_power_law(sizes, n_min=3)
    s = float(fit["exponent"])

    def loglik(t):
        return -t * np.log(sizes).sum() - sizes.size * np.log(zeta(t, 3))

    assert loglik(s) >= max(loglik(s - 1e-3), loglik(s + 1e-3))
    assert float(fit["log_likelihood"]) == pytest.approx(loglik(s), rel=1e-12)
    estimates, errors = [], []
    for _ in range(60):
        f = fit_discrete_power_law(sample_discrete_power_law(2.5, 3, 400, rng=rng), n_min=3)
        estimates.append(float(f["exponent"]))
        errors.append(float(f["exponent_se"]))
    assert np.std(estimates) == pytest.approx(np.mean(errors), rel=0.25)


def test_ks_choice_of_n_min_skips_a_non_power_law_head():
    rng = np.random.default_rng(13)
    tail = sample_discrete_power_law(3.0, 6, 2000, rng=rng)
    head = rng.integers(1, 6, size=3000)  # flat below 6
    fit = fit_discrete_power_law(np.concatenate([head, tail]), n_min="ks", min_tail=200)
    assert 5 <= int(fit["n_min"]) <= 8
    assert abs(float(fit["exponent"]) - 3.0) < 3 * float(fit["exponent_se"])
    naive = fit_discrete_power_law(np.concatenate([head, tail]), n_min=1)
    assert abs(float(naive["exponent"]) - 3.0) > 0.5


def test_power_law_fit_bad_input():
    with pytest.raises(AnalysisError, match="at least 10"):
        fit_discrete_power_law(np.array([2, 3, 2, 4]))
    with pytest.raises(AnalysisError, match="integers"):
        fit_discrete_power_law(np.array([2.5] * 20))


def test_log_log_fit_exact_and_noisy():
    x = np.logspace(0, 2, 9)
    fit = power_law_fit(x, 3.0 * x**-0.4)
    assert float(fit["exponent"]) == pytest.approx(-0.4, abs=1e-12)
    assert float(fit["log10_prefactor"]) == pytest.approx(np.log10(3.0), abs=1e-12)
    assert float(fit["exponent_se"]) < 1e-12
    rng = np.random.default_rng(4)
    hits = 0
    for _ in range(200):
        y = 3.0 * x**-0.4 * 10 ** (0.05 * rng.normal(size=x.size))
        f = power_law_fit(x, y)
        hits += abs(float(f["exponent"]) + 0.4) <= 2.365 * float(f["exponent_se"])  # t(7)
    assert 0.91 <= hits / 200 <= 0.99


def test_log_log_fit_range_and_errors():
    x = np.array([1.0, 10.0, 100.0, 1000.0])
    y = np.array([10.0, 5.0, 2.5, 2.5])
    fit = power_law_fit(x, y, x_max=100.0)
    assert int(fit["n_points"]) == 3
    assert float(fit["exponent"]) == pytest.approx(np.log10(0.5), abs=1e-12)
    with pytest.raises(AnalysisError, match="at least 3 points"):
        power_law_fit(x, y, x_max=10.0)
    with pytest.raises(AnalysisError, match="positive finite"):
        power_law_fit(x, np.array([1.0, -1.0, 2.0, 3.0]))


@pytest.mark.parametrize("n_points", [13, 14])  # Sr_c on a data point, and between two
def test_two_regime_fit_recovers_exact_plateau_and_power_law(n_points):
    sr = np.logspace(0, 4, n_points)
    alpha, sr_c, plateau = 0.35, 100.0, 2.5
    eta = np.where(sr < sr_c, plateau * (sr / sr_c) ** -alpha, plateau)
    fit = two_regime_fit(sr, eta, n_boot=200, seed=1, x_name="Sr")
    assert float(fit["x_c"]) == pytest.approx(sr_c, rel=1e-9)
    assert float(fit["exponent"][0]) == pytest.approx(-alpha, abs=1e-9)
    assert float(fit["plateau"][0]) == pytest.approx(plateau, rel=1e-9)
    assert float(fit["x_c_ci_low"]) <= sr_c <= float(fit["x_c_ci_high"])
    assert "Sr_c" in fit["x_c"].attrs["long_name"]


def test_two_regime_joint_fit_and_bootstrap_determinism():
    rng = np.random.default_rng(8)
    sr1 = np.logspace(0, 3.5, 12)
    sr2 = np.logspace(0.2, 3.7, 11)
    y1 = np.where(sr1 < 80, 4.0 * (sr1 / 80) ** -0.3, 4.0) * 10 ** (0.02 * rng.normal(size=12))
    y2 = np.where(sr2 < 80, 9.0 * (sr2 / 80) ** -0.6, 9.0) * 10 ** (0.02 * rng.normal(size=11))
    a = two_regime_fit(None, {"eta[phi=0.4]": (sr1, y1), "D_x": (sr2, y2)}, n_boot=300, seed=5)
    b = two_regime_fit(None, {"eta[phi=0.4]": (sr1, y1), "D_x": (sr2, y2)}, n_boot=300, seed=5)
    assert float(a["x_c"]) == float(b["x_c"]) and float(a["log10_x_c_se"]) == float(
        b["log10_x_c_se"]
    )
    assert a["quantity"].values.tolist() == ["eta[phi=0.4]", "D_x"]
    assert abs(float(a["log10_x_c"]) - np.log10(80)) < 3 * float(a["log10_x_c_se"])
    assert 0 < float(a["log10_x_c_se"]) < 0.3
    np.testing.assert_allclose(a["exponent"].values, [-0.3, -0.6], atol=0.08)


def test_two_regime_fit_needs_enough_points():
    with pytest.raises(AnalysisError, match="too few distinct"):
        two_regime_fit(np.array([1.0, 10.0, 100.0, 1000.0]), np.array([3.0, 2.0, 1.0, 1.0]))
