"""Sweeps: run ids round-trip exactly and expand to valid run configs."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from sheared.config import load_yaml, validate
from sheared.simulation import load_run_config
from sheared.sweeps import (
    budget_run_ids,
    check_selection,
    microstructure_run_ids,
    packing_id,
    packing_parameters,
    parse_run_id,
    records_microstructure,
    run_config,
    run_id,
    run_ids,
    snapshot_run_id,
    sweep_integrator,
)

finite = st.floats(min_value=1e-9, max_value=1e9, allow_nan=False, allow_infinity=False)


@given(phi=finite, gamma0=finite, sr=finite, seed=st.integers(0, 2**32 - 1))
def test_oscillatory_run_id_round_trips_exactly(phi, gamma0, sr, seed):
    rid = run_id("oscillatory", phi=phi, gamma0=gamma0, Sr=sr, seed=seed)
    back = parse_run_id(rid)
    assert back == {"protocol": "oscillatory", "phi": phi, "gamma0": gamma0, "Sr": sr, "seed": seed}


@given(phi=finite, sr=st.one_of(finite, st.just("inf")), seed=st.integers(0, 2**32 - 1))
def test_steady_run_id_round_trips_exactly(phi, sr, seed):
    back = parse_run_id(run_id("steady", phi=phi, Sr=sr, seed=seed))
    assert back == {"protocol": "steady", "phi": phi, "Sr": sr, "seed": seed}


def test_bad_run_id_is_explained():
    with pytest.raises(ValueError, match="not a run id"):
        parse_run_id("osc/phi0.4_Sr10")


@pytest.fixture(scope="module")
def workflow_config(repo_root):
    schema = load_yaml(repo_root / "workflow" / "schemas" / "config.schema.yaml")
    return validate(load_yaml(repo_root / "config.yaml"), schema)


def test_every_sweep_point_gives_a_valid_run_config(workflow_config):
    ids = run_ids(workflow_config)
    osc = workflow_config["sweeps"]["oscillatory"]
    steady = workflow_config["sweeps"]["steady"]
    expected = len(osc["phi"]) * len(osc["gamma0"]) * len(osc["Sr"]) * len(osc["seeds"])
    expected += len(steady["phi"]) * len(steady["Sr"]) * len(steady["seeds"])
    assert len(ids) == len(set(ids)) == expected
    for rid in ids:
        run = load_run_config(run_config(workflow_config, rid, packing_file="p.dat"))
        assert run["initial"]["file"] == "p.dat"
        assert run["record"]["stroboscopic"] == records_microstructure(workflow_config, rid)
        params = packing_parameters(workflow_config, packing_id(workflow_config, rid))
        assert params["phi"] == run["phi"] and params["seed"] == run["seed"]
        # the packing's gap is part of the run's config (and so of its hash and provenance)
        assert params["min_gap"] == run["initial"]["min_gap"]
        assert params["min_gap"] == workflow_config["run_defaults"]["packing_min_gap"]


def test_microstructure_selection_decides_stroboscopic_recording(workflow_config):
    config = {**workflow_config, "analysis": {**workflow_config["analysis"]}}
    config["analysis"]["microstructure_phi"] = [0.5]
    ids = run_ids(config, "oscillatory")
    chosen = microstructure_run_ids(config)
    assert chosen and all(parse_run_id(r)["phi"] == 0.5 for r in chosen)
    for rid in run_ids(config):
        assert run_config(config, rid)["record"]["stroboscopic"] == (rid in chosen)
    assert set(ids) - set(chosen)  # the phi = 0.4 runs store stresses only
    # without the key (older configs) every oscillatory run records, as before
    legacy = {k: v for k, v in config.items() if k != "analysis"}
    assert microstructure_run_ids(legacy) == ids


def test_budget_and_snapshot_runs(workflow_config):
    budget = budget_run_ids(workflow_config)
    assert budget and all(parse_run_id(r)["phi"] == 0.4 for r in budget)
    assert {parse_run_id(r)["protocol"] for r in budget} == {"oscillatory", "steady"}
    snap = parse_run_id(snapshot_run_id(workflow_config))
    assert snap["phi"] == 0.4 and snap["Sr"] == min(workflow_config["sweeps"]["oscillatory"]["Sr"])


def test_selections_outside_the_sweeps_are_reported(workflow_config):
    config = {**workflow_config, "analysis": {**workflow_config["analysis"]}}
    assert check_selection(config) == []
    config["analysis"]["microstructure_phi"] = [0.3]
    config["analysis"]["budget_phi"] = 0.45
    problems = check_selection(config)
    assert len(problems) == 2
    assert "0.3 is not in sweeps.oscillatory.phi" in problems[0]
    assert "no oscillatory or steady run at phi = 0.45" in problems[1]


def test_a_sweeps_integrator_overrides_run_defaults_for_its_runs_only(repo_root):
    """sweeps.<protocol>.integrator: its keys win for that protocol's runs, every other key
    (and the other protocol) keeps run_defaults.integrator; the override is not filled with
    the run schema's defaults, which would silently undo a run_defaults setting."""
    schema = load_yaml(repo_root / "workflow" / "schemas" / "config.schema.yaml")
    config = validate(
        {
            "run_defaults": {"integrator": {"cg_tolerance": 1e-7, "dt_max": 0.002}},
            "sweeps": {
                "oscillatory": {"Sr": [10.0], "integrator": {"stepper": "trapezoidal"}},
                "steady": {"Sr": [1.0]},
            },
        },
        schema,
    )
    assert config["sweeps"]["oscillatory"]["integrator"] == {"stepper": "trapezoidal"}
    assert "integrator" not in config["sweeps"]["steady"]
    osc = next(r for r in run_ids(config) if r.startswith("osc/"))
    steady = next(r for r in run_ids(config) if r.startswith("steady/"))
    assert sweep_integrator(config, "oscillatory") == {
        **config["run_defaults"]["integrator"],
        "stepper": "trapezoidal",
    }
    run_osc = run_config(config, osc)["integrator"]
    run_steady = run_config(config, steady)["integrator"]
    assert run_osc["stepper"] == "trapezoidal" and run_steady["stepper"] == "heun"
    assert run_osc["cg_tolerance"] == run_steady["cg_tolerance"] == 1e-7
    assert run_osc["dt_max"] == run_steady["dt_max"] == 0.002
