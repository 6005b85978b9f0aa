"""The onset-period law and Sr_c(M) (sheared.analysis.run_length), on onsets of known law."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from sheared.analysis import AnalysisError
from sheared.analysis.run_length import (
    Onset,
    censored_consistency,
    compare_groups,
    fit_onset_law,
    group_labels,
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


def _records(onsets, n=100, phi=0.4):
    return [
        {
            "Sr": o.sr,
            "gamma0": o.gamma0,
            "onset_period": None if o.censored else o.onset,
            "max_periods": o.cap,
            "censored": o.censored,
            "N": n,
            "phi": phi,
        }
        for o in onsets
    ]


def _control(n=500, phi=0.4, periods=5000, msd=1e-11):
    return {
        "Sr": "inf",
        "gamma0": 0.05,
        "onset_period": None,
        "max_periods": periods,
        "periods_simulated": periods,
        "censored": True,
        "N": n,
        "phi": phi,
        "msd_total": msd,
    }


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
    assert ds.sizes["compare_group"] == 1  # one plain list of records: one group
    assert ds["compare_log10_prefactor"].values[0] == pytest.approx(math.log10(300), abs=0.05)
    assert str(ds["compare_source"].values[0]) == ""


def test_product_without_a_law_says_why():
    records = _records(synthetic(gammas=(0.05,))[:2])
    ds = run_length_product(records)
    assert int(ds["law_fitted"]) == 0
    assert "at least 3 uncensored" in ds.attrs["law_note"]
    assert np.isnan(float(ds["Sr_c_authors"]))
    with pytest.raises(AnalysisError, match="no onset run"):
        run_length_product([])


def _exact(c, p, srs=(30.0, 100.0, 300.0)):
    """Onsets of the exact law M = c Sr^p at gamma0 = 0.05."""
    return [Onset(sr=sr, gamma0=0.05, onset=c * sr**p, cap=10**6, censored=False) for sr in srs]


def test_each_comparison_file_gets_its_own_law_sr_c_and_controls():
    records = _records(synthetic(c=200.0, noise=0.03, seed=5))
    compare = {
        "data/a.json": [*_records(_exact(240.0, 1.0), n=500), _control(msd=2e-11)],
        "data/b.json": _records(_exact(3.0, 1.2), n=500, phi=0.5),
    }
    ds = run_length_product(records, compare=compare, authors_periods=5000)
    assert ds.sizes["compare_group"] == 2
    np.testing.assert_allclose(ds["compare_exponent_sr"], [1.0, 1.2], atol=1e-9)
    np.testing.assert_allclose(
        ds["compare_log10_prefactor"], [math.log10(240), math.log10(3)], atol=1e-9
    )
    # Sr_c(5000) = (5000 / c)^(1/p), each from its own law
    np.testing.assert_allclose(
        ds["compare_Sr_c_authors"], [5000 / 240, (5000 / 3) ** (1 / 1.2)], rtol=1e-9
    )
    # exact laws: the interval closes on the value
    np.testing.assert_allclose(ds["compare_Sr_c_authors_low"], ds["compare_Sr_c_authors"])
    # the group's Sr_c(M) curve passes through its value at the authors' run length
    b = ds.isel(compare_group=1)
    at = np.interp(math.log10(5000), np.log10(ds["run_length"]), np.log10(b["compare_Sr_c"]))
    assert 10**at == pytest.approx(float(b["compare_Sr_c_authors"]), rel=1e-9)
    assert ds["compare_phi"].values.tolist() == [0.4, 0.5]
    assert ds["compare_N"].values.tolist() == [500, 500]
    assert ds["compare_source"].values.tolist() == ["a.json", "b.json"]
    assert ds["compare_label"].values.tolist() == ["phi = 0.40, N = 500", "phi = 0.50, N = 500"]
    # the controls stay with their file
    assert ds["compare_control_runs"].values.tolist() == [1.0, 0.0]
    assert float(ds["compare_control_msd_total"][0]) == 2e-11
    assert math.isnan(float(ds["compare_control_msd_total"][1]))
    assert ds["compare_law_fitted"].values.tolist() == [1, 1]
    # runs: the fitted ones first (group -1), then each group's onsets in order
    assert ds["run_group"].values.tolist() == [-1] * 10 + [0] * 3 + [1] * 3
    assert int(ds["in_fit"].sum()) == 10
    # the workflow's own law does not see the comparison runs
    alone = run_length_product(records, authors_periods=5000)
    assert float(ds["exponent_sr"]) == float(alone["exponent_sr"])
    assert alone.sizes["compare_group"] == 0


def test_a_file_that_mixes_phi_splits_into_groups():
    mixed = [
        *_records(_exact(240.0, 1.0), n=500, phi=0.4),
        *_records(_exact(3.0, 1.0), n=500, phi=0.5),
        _control(phi=0.5),
    ]
    ds = run_length_product(_records(synthetic(gammas=(0.05,))), compare={"mixed.json": mixed})
    assert ds["compare_phi"].values.tolist() == [0.4, 0.5]
    assert ds["compare_source"].values.tolist() == ["mixed.json", "mixed.json"]
    np.testing.assert_allclose(
        ds["compare_log10_prefactor"], [math.log10(240), math.log10(3)], atol=1e-9
    )
    # the phi = 0.50 control belongs to the phi = 0.50 group only
    assert ds["compare_control_runs"].values.tolist() == [0.0, 1.0]


def test_groups_split_by_packing_and_duplicate_labels_name_their_file():
    seeded = [{**r, "seed_file": "seed.dat"} for r in _records(_exact(240.0, 1.0), n=500)]
    fresh = [{**r, "seed_file": ""} for r in _records(_exact(250.0, 1.0), n=500)]
    groups = compare_groups({"one.json": seeded + fresh, "two.json": fresh})
    assert [g.label for g in groups] == [
        "phi = 0.40, N = 500, authors' seed",
        "phi = 0.40, N = 500, random packing",
        "phi = 0.40, N = 500, random packing",
    ]
    assert group_labels(groups)[1:] == [
        "phi = 0.40, N = 500, random packing (one.json)",
        "phi = 0.40, N = 500, random packing (two.json)",
    ]


def test_a_group_that_cannot_be_fitted_is_nan_with_a_note():
    compare = {
        "short.json": _records(_exact(240.0, 1.0, srs=(1.0, 2.0)), n=500),
        "controls.json": [_control()],
        "good.json": _records(_exact(3.0, 1.0), n=500, phi=0.5),
    }
    ds = run_length_product(_records(synthetic(gammas=(0.05,))), compare=compare)
    assert ds["compare_law_fitted"].values.tolist() == [0, 0, 1]
    assert "at least 3 uncensored" in str(ds["compare_note"].values[0])
    assert "controls only" in str(ds["compare_note"].values[1])
    assert str(ds["compare_note"].values[2]) == ""
    for name in ("compare_exponent_sr", "compare_Sr_c_authors", "compare_Sr_c_authors_high"):
        assert np.isnan(ds[name].values[:2]).all(), name
        assert np.isfinite(ds[name].values[2]), name
    assert np.isnan(ds["compare_Sr_c"].values[:2]).all()
    assert float(ds["compare_control_runs"][1]) == 1.0


def test_the_cli_reads_each_compare_file_as_a_group(tmp_path):
    from sheared.analysis.workflow_cli import _cmd_run_length  # noqa: F401 (the command)
    from sheared.cli import main
    from sheared.report.results import extract_run_length

    onsets = tmp_path / "onsets.json"
    onsets.write_text(json.dumps({"runs": _records(synthetic(gammas=(0.05,)))}))
    files = []
    for name, c, phi in (("a.json", 240.0, 0.4), ("b.json", 3.0, 0.5)):
        path = tmp_path / name
        path.write_text(json.dumps({"runs": _records(_exact(c, 1.0), n=500, phi=phi)}))
        files.append(str(path))
    out = tmp_path / "rl.nc"
    # repeated --compare (as the rule writes it) and several files after one --compare
    for argv in (
        ["--compare", files[0], "--compare", files[1]],
        ["--compare", *files],
    ):
        assert main(["run-length", str(onsets), *argv, "-o", str(out)]) == 0
        rl = extract_run_length(xr.load_dataset(out))
        assert [g.source for g in rl.compare] == ["a.json", "b.json"]
        assert [round(10**g.log10_prefactor, 6) for g in rl.compare] == [240.0, 3.0]
        assert rl.compare_group(0.5, 500).sr_c_authors == pytest.approx(5000 / 3)
        assert rl.compare_group(0.5, 100) is None


def test_the_committed_comparison_files_give_their_laws():
    """The three files of config.yaml's run_length.compare (data/simulations/README.md)."""
    from sheared.config import path_list

    root = Path(__file__).resolve().parents[1]
    files = path_list(
        [
            "data/simulations/run_length_N500.json",
            "data/simulations/run_length_phi05_N500.json",
            "data/simulations/run_length_phi05_N100.json",
        ],
        root,
    )
    ds = run_length_product(
        _records(synthetic(gammas=(0.05,))),
        compare={f: load_onset_records(f) for f in files},
    )
    assert ds["compare_label"].values.tolist() == [
        "phi = 0.40, N = 500, authors' seed",
        "phi = 0.50, N = 500, authors' seed",
        "phi = 0.50, N = 100, random packing",
    ]
    # the phi = 0.50 files at 200 steps per period (2026-12-24; at 50: 3.11 Sr^0.995, Sr_c
    # 1664 [1570, 1763], and 253 Sr^0.999, 19.8), the phi = 0.40 seed's at 50
    np.testing.assert_allclose(ds["compare_exponent_sr"], [1.000, 0.999, 0.999], atol=1e-3)
    np.testing.assert_allclose(
        10 ** ds["compare_log10_prefactor"].values, [238.0, 5.35, 255.0], rtol=5e-3
    )
    np.testing.assert_allclose(ds["compare_Sr_c_authors"], [21.0, 941, 19.7], rtol=5e-3)
    np.testing.assert_allclose(ds["compare_Sr_c_authors_low"][1], 924, rtol=5e-3)
    np.testing.assert_allclose(ds["compare_Sr_c_authors_high"][1], 959, rtol=5e-3)
    assert ds["compare_control_contacts"].values.tolist() == [0.0, 0.0, 0.0]


@pytest.mark.parametrize(
    ("setting", "expected"),
    [
        ("", []),
        ([], []),
        (None, []),
        ("a.json", ["base/a.json"]),
        (["a.json", "b/c.json"], ["base/a.json", "base/b/c.json"]),
    ],
)
def test_compare_setting_is_one_file_or_a_list(setting, expected):
    from sheared.config import path_list

    assert path_list(setting, "base") == expected
    assert path_list(setting) == [e.removeprefix("base/") for e in expected]


def test_product_with_groups_round_trips_through_netcdf(tmp_path):
    from sheared.netcdf import write_dataset
    from sheared.report.results import extract_run_length

    records = _records(synthetic(gammas=(0.05,)))
    for compare in ({}, {"a.json": _records(_exact(240.0, 1.0), n=500)}):
        path = write_dataset(run_length_product(records, compare=compare), tmp_path / "rl.nc")
        rl = extract_run_length(xr.load_dataset(path))
        assert len(rl.compare) == len(compare)
    assert rl.compare[0].label == "phi = 0.40, N = 500"
    assert rl.compare[0].fitted and rl.compare[0].note == ""
