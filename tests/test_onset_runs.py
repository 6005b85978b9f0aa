"""Onset runs (sheared.onset_runs): stopped by simulate's stop condition after the first
contact, the same trajectory as one plain run; the config's ladder; bad input."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import xarray as xr

from sheared.analysis.activity import contact_onset
from sheared.config import ConfigError
from sheared.onset_runs import (
    CREEP_FREE_SAMPLES,
    creep_free_integrator,
    ladder_runs,
    ladder_samples,
    onset_config,
    run_until_contact,
    write_onset_record,
)
from sheared.simulation import simulate


def small(sr: float, periods: int) -> dict:
    # strong attraction in a small packing: the first contact after about 8 periods
    return onset_config(phi=0.4, n_particles=30, gamma0=0.05, sr=sr, max_periods=periods, seed=1)


def test_stops_after_the_onset_and_matches_a_plain_run(tmp_path):
    config = small(0.03, 30)
    run = run_until_contact(config, extra_periods=1)
    assert run.onset_period is not None and not run.censored
    assert run.periods_simulated == run.onset_period + 1  # stopped extra_periods after it
    assert run.periods_simulated < 30  # it stopped early
    # the same run in one piece, as long as the stopped one went: the same onset (the run
    # length changes no step of the trajectory)
    simulate(small(0.03, run.periods_simulated), tmp_path / "plain.nc")
    ds = xr.load_dataset(tmp_path / "plain.nc")
    fraction = ds["active"].values.astype(bool).mean(axis=1)
    _, onset, _ = contact_onset(fraction)
    assert onset == run.onset_period
    assert run.f_a_last == pytest.approx(fraction[run.periods_simulated - 1])
    record = write_onset_record(run, config, tmp_path / "r.json")
    data = json.loads(record.read_text())
    assert data["runs"][0]["onset_period"] == run.onset_period
    assert data["runs"][0]["gamma_tot_onset"] == pytest.approx(0.2 * run.onset_period)


def test_period_skipping_finds_the_brute_force_onset():
    # Sr = 0.3: the first contact near period 75; about a fifth of the periods before it are
    # extrapolated
    runs = {}
    for skip in (False, True):
        config = onset_config(
            phi=0.4, n_particles=30, gamma0=0.05, sr=0.3, max_periods=200, seed=1,
            period_skipping=skip,
        )  # fmt: skip
        runs[skip] = run_until_contact(config, extra_periods=1)
    brute, fast = runs[False], runs[True]
    assert brute.periods_extrapolated == 0 and brute.onset_period is not None
    assert fast.periods_extrapolated > 5
    assert abs(fast.onset_period - brute.onset_period) <= 0.1 * brute.onset_period
    assert fast.onset_period + 1 <= fast.periods_simulated


def test_the_stop_condition_scans_new_periods_and_starts_afresh_after_a_rollback():
    from sheared.onset_runs import _OnsetStop

    # periods 1-2 in contact (the packing's start), 3-6 free, 7 extrapolated, 8 the onset
    active = np.zeros((10, 4), dtype=np.int8)
    active[0:2, 0] = 1
    active[7, 1] = 1
    extrapolated = np.zeros(10, dtype=np.int8)
    extrapolated[6] = 1
    stop = _OnsetStop(extra=2)
    assert not stop(5, active[:5], extrapolated[:5])
    assert stop.free == 3 and stop.onset is None
    assert not stop(8, active[:8], extrapolated[:8])
    assert stop.onset == 8 and stop.extrapolated == 1
    assert stop(10, active, extrapolated)
    # a rejected jump took the run back to period 6: scanned afresh, no onset yet
    assert not stop(6, active[:6], extrapolated[:6])
    assert stop.onset is None and stop.free == 3 and stop.extrapolated == 0


def test_a_run_without_contact_is_censored():
    run = run_until_contact(small(math.inf, 4), extra_periods=1)
    assert run.censored and run.onset_period is None
    assert run.periods_simulated == 4 and run.as_dict()["Sr"] == "inf"
    assert np.isfinite(run.msd_total)


def test_ladder_of_the_config_section():
    section = {
        "phi": 0.4,
        "N": 100,
        "seed": 1,
        "gamma0": [0.05, 0.2],
        "Sr": [1.0, 0.3],
        "amplitude_Sr": [1.0],
        "cap_periods_per_Sr": 600,
        "min_periods": 40,
        "control_periods": 100,
        "seed_file": "",
    }
    runs = ladder_runs(section)
    assert sorted(runs) == ["g0.05_Sr0.3", "g0.05_Sr1", "g0.05_Srinf", "g0.2_Sr1", "g0.2_Srinf"]
    assert runs["g0.05_Sr0.3"]["max_periods"] == 180
    # equal caps in periods at both amplitudes: equal periods and equal gamma_tot both fit
    assert runs["g0.2_Sr1"]["max_periods"] == runs["g0.05_Sr1"]["max_periods"] == 600
    assert runs["g0.2_Srinf"] == {**runs["g0.2_Srinf"], "Sr": "inf", "max_periods": 100}
    assert not any(spec["period_skipping"] for spec in runs.values())
    assert {spec["steps_per_period"] for spec in runs.values()} == {CREEP_FREE_SAMPLES}
    assert {
        s["steps_per_period"] for s in ladder_runs({**section, "steps_per_period": 80}).values()
    } == {80}
    skipping = ladder_runs({**section, "period_skipping": True})
    assert all(spec["period_skipping"] for spec in skipping.values())


def test_ladder_samples_keep_the_strain_per_step():
    assert ladder_samples(0.05, 200) == 200
    assert ladder_samples(0.02, 200) == 200  # never fewer than steps_per_period
    assert ladder_samples(0.1, 200) == 400 and ladder_samples(0.2, 50) == 200
    config = onset_config(phi=0.4, n_particles=30, gamma0=0.1, sr=1.0, max_periods=3)
    assert config["sampling"]["per_period"] == ladder_samples(0.1)
    # one step per sample: dt_max just above the sample spacing 2 pi gamma0 / samples
    assert config["integrator"]["dt_max"] == pytest.approx(
        2 * math.pi * 0.1 / ladder_samples(0.1), rel=2e-4
    )


def test_bad_input():
    with pytest.raises(ConfigError, match="gamma0 > 0"):
        creep_free_integrator(0.0)
    with pytest.raises(ConfigError, match="steps_per_period must be >= 1"):
        ladder_samples(0.05, 0)
    with pytest.raises(ConfigError, match="max_periods must be >= 1"):
        small(1.0, 0)
    with pytest.raises(ConfigError, match="extra_periods >= 0"):
        run_until_contact(small(1.0, 2), extra_periods=-1)
    steady = {**small(1.0, 2), "protocol": "steady", "length": {"strain": 1.0}}
    steady.pop("gamma0")
    with pytest.raises(ConfigError, match="oscillatory"):
        run_until_contact(steady)
    unrecorded = {**small(1.0, 2), "record": {"stroboscopic": False}}
    with pytest.raises(ConfigError, match="stop_when needs"):
        simulate(unrecorded, "never-written.nc", stop_when=lambda *args: True)


def test_runtime_limit_follows_steps_and_skipping():
    from sheared.onset_runs import runtime_minutes

    spec = {"gamma0": 0.05, "steps_per_period": 50, "max_periods": 6000, "period_skipping": False}
    assert runtime_minutes(spec) == 300  # 0.05 minutes a period at 50 steps
    assert runtime_minutes({**spec, "steps_per_period": 200}) == 1200
    assert runtime_minutes({**spec, "gamma0": 0.1, "steps_per_period": 200}) == 2400
    assert runtime_minutes({**spec, "steps_per_period": 200, "period_skipping": True}) == 240
    assert runtime_minutes({**spec, "max_periods": 40}) == 60  # at least an hour


def test_the_workflow_default_ladder_is_the_package_constant(repo_root):
    from sheared.config import load_schema

    schema = load_schema(repo_root / "workflow" / "schemas" / "config.schema.yaml")
    section = schema["properties"]["run_length"]["properties"]
    assert section["steps_per_period"]["default"] == CREEP_FREE_SAMPLES
