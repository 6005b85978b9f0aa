"""The onset-period law and Sr_c(M) (sheared.analysis.run_length), on onsets of known law."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from sheared.analysis import AnalysisError
from sheared.analysis.run_length import (
    Onset,
    censored_consistency,
    fit_onset_law,
    load_onset_records,
    onsets_from_records,
    run_length_product,
)


def synthetic(c=240.0, p=1.0, q=1.0, noise=0.0, seed=3, gammas=(0.05, 0.2)):
    """Onsets M = c Sr^p (gamma0/0.05)^-q times a log-normal factor of width ``noise``."""
    rng = np.random.default_rng(seed)
    out = []
    for g in gammas:
        for sr in (0.3, 0.5, 1.0, 2.0, 4.0):
            m = c * sr**p * (g / 0.05) ** -q * 10 ** (noise * rng.standard_normal())
            out.append(Onset(sr=sr, gamma0=g, onset=m, cap=10**6, censored=False))
    return out


def test_exact_law_is_recovered_and_inverted():
    law = fit_onset_law(synthetic(c=240.0, p=1.3, q=0.7))
    assert law.fits_gamma0
    assert law.log10_c == pytest.approx(math.log10(240.0), abs=1e-10)
    assert law.p == pytest.approx(1.3, abs=1e-10)
    assert law.q == pytest.approx(0.7, abs=1e-10)
    # Sr_c(M): the Sr whose onset is M, here (M / 240)^(1/1.3) at gamma0 = 0.05
    value, se = law.log10_sr_c(5000, 0.05)
    assert 10**value == pytest.approx((5000 / 240) ** (1 / 1.3), rel=1e-9)
    assert se == pytest.approx(0.0, abs=1e-9)
    # at gamma0 = 0.2 the onset comes 4^0.7 times sooner: Sr_c is larger
    at_02, _ = law.log10_sr_c(5000, 0.2)
    assert 10**at_02 == pytest.approx((5000 * 4**0.7 / 240) ** (1 / 1.3), rel=1e-9)


def test_noisy_law_within_its_uncertainty():
    law = fit_onset_law(synthetic(noise=0.05, seed=11))
    assert abs(law.p - 1.0) < 4 * law.se(1)
    assert abs(law.q - 1.0) < 4 * law.se(2)
    assert law.se(1) > 0 and law.dof == 10 - 3
    value, se = law.log10_sr_c(5000, 0.05)
    assert abs(value - math.log10(5000 / 240)) < 4 * se
    # the interval widens away from the data (extrapolation)
    assert law.log10_sr_c(1e5, 0.05)[1] > law.log10_sr_c(300, 0.05)[1]


def test_single_gamma0_fits_two_parameters_and_refuses_other_amplitudes():
    law = fit_onset_law(synthetic(gammas=(0.05,), noise=0.02))
    assert not law.fits_gamma0 and math.isnan(law.q)
    with pytest.raises(AnalysisError, match="single gamma0"):
        law.log10_sr_c(5000, 0.2)


def test_censored_runs_are_excluded_and_checked():
    base = synthetic(gammas=(0.05,), noise=0.02)
    law = fit_onset_law(base)
    # a censored run stopped before the law's onset: consistent; far past it: not
    early = Onset(sr=10.0, gamma0=0.05, onset=math.nan, cap=500, censored=True)
    late = Onset(sr=10.0, gamma0=0.05, onset=math.nan, cap=200_000, censored=True)
    law2 = fit_onset_law([*base, early, late])
    np.testing.assert_allclose(law2.coef, law.coef)
    assert law2.n_used == len(base)
    assert censored_consistency(law2, [early, late]) == [True, False]


def test_bad_input():
    good = synthetic(gammas=(0.05,))
    with pytest.raises(AnalysisError, match="controls at Sr = inf"):
        fit_onset_law([*good, Onset(sr=math.inf, gamma0=0.05, onset=5, cap=9, censored=False)])
    with pytest.raises(AnalysisError, match="at least 3 uncensored"):
        fit_onset_law(good[:2])
    with pytest.raises(AnalysisError, match="onset period must be > 0"):
        fit_onset_law([*good, Onset(sr=1.0, gamma0=0.05, onset=0, cap=9, censored=False)])
    same = [Onset(sr=1.0, gamma0=0.05, onset=m, cap=9, censored=False) for m in (1, 2, 3)]
    with pytest.raises(AnalysisError, match="one Sr"):
        fit_onset_law(same)
    with pytest.raises(AnalysisError, match="missing key 'max_periods'"):
        onsets_from_records([{"Sr": 1.0, "gamma0": 0.05, "onset_period": 3, "censored": False}])
    law = fit_onset_law(good)
    with pytest.raises(AnalysisError, match="run length must be > 0"):
        law.log10_sr_c(0, 0.05)


def test_load_records_errors(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(AnalysisError, match=r"bad\.json: cannot read"):
        load_onset_records(bad)
    wrong = tmp_path / "wrong.json"
    wrong.write_text(json.dumps({"run": []}))
    with pytest.raises(AnalysisError, match="list 'runs'"):
        load_onset_records(wrong)


def _records(onsets, n=100):
    return [
        {
            "Sr": o.sr,
            "gamma0": o.gamma0,
            "onset_period": None if o.censored else o.onset,
            "max_periods": o.cap,
            "censored": o.censored,
            "N": n,
            "phi": 0.4,
        }
        for o in onsets
    ]


def test_product_metadata_and_values():
    onsets = synthetic(c=200.0, noise=0.03, seed=5)
    control = [
        {
            "Sr": "inf",
            "gamma0": 0.05,
            "onset_period": None,
            "max_periods": 100,
            "censored": True,
            "N": 100,
            "phi": 0.4,
        }
    ]
    records = [*_records(onsets), *control]
    compare = _records(synthetic(c=300.0, gammas=(0.05,), noise=0.03, seed=6), n=500)
    ds = run_length_product(records, compare=compare, default_periods=80, authors_periods=5000)
    for name, var in ds.variables.items():
        assert {"units", "long_name"} <= set(var.attrs), name
    assert int(ds.sizes["run"]) == 15  # 10 fitted + 5 compared; the control is no onset
    assert int(ds["in_fit"].sum()) == 10
    law = fit_onset_law(onsets)
    value, se = law.log10_sr_c(5000, 0.05)
    assert float(ds["Sr_c_authors"]) == pytest.approx(10**value)
    assert float(ds["Sr_c_authors_low"]) == pytest.approx(10 ** (value - law.t_factor * se))
    np.testing.assert_allclose(ds["gamma_tot"], 4 * 0.05 * ds["run_length"])
    # Sr_c grows with the run length, and the compare fit sees its own prefactor
    assert np.all(np.diff(ds["Sr_c"].values) > 0)
    assert float(ds["compare_log10_prefactor"]) == pytest.approx(math.log10(300), abs=0.05)


def test_product_without_a_law_says_why():
    records = _records(synthetic(gammas=(0.05,))[:2])
    ds = run_length_product(records)
    assert int(ds["law_fitted"]) == 0
    assert "at least 3 uncensored" in ds.attrs["law_note"]
    assert np.isnan(float(ds["Sr_c_authors"]))
    with pytest.raises(AnalysisError, match="no onset run"):
        run_length_product([])
