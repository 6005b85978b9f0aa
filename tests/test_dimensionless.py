"""Dimensionless groups to code units, and the Sr convention of each protocol."""

from __future__ import annotations

import math

import pytest

from sheared.dimensionless import (
    code_parameters,
    hamaker_from_sr,
    implicit_strain_per_step,
    sr_from_hamaker,
)
from sheared.simulation import load_run_config


def test_authors_released_case_maps_to_their_sr():
    # k_n = 1e4, gamma0 = 0.05, omega = 0.1, A = 7e-8 with mu = a = 1 (model.md §5): Sr = 4.29
    sr = 6 * 1e-5 * 0.05 * 0.1 / 7e-8
    assert sr == pytest.approx(4.2857, rel=1e-4)
    run = load_run_config({"protocol": "oscillatory", "gamma0": 0.05, "Sr": sr})
    params = code_parameters(run)
    # code units use gdot_ref = gamma0 omega = 1: A scales with 1/gdot_ref
    assert params.hamaker == pytest.approx(7e-8 / (0.05 * 0.1), rel=1e-12)
    assert params.k_n == pytest.approx(1e4 / (0.05 * 0.1), rel=1e-6)
    assert params.omega == pytest.approx(20.0)
    assert params.period == pytest.approx(2 * math.pi * 0.05)


def test_steady_and_oscillatory_sr_differ_by_two_pi_at_equal_a():
    a_osc = hamaker_from_sr(10.0, "oscillatory", 1e-5)
    a_steady = hamaker_from_sr(10.0, "steady", 1e-5)
    assert a_steady / a_osc == pytest.approx(2 * math.pi)
    assert sr_from_hamaker(a_osc, "oscillatory", 1e-5) == pytest.approx(10.0)
    assert sr_from_hamaker(a_steady, "steady", 1e-5) == pytest.approx(10.0)


def test_infinite_sr_switches_attraction_off():
    assert hamaker_from_sr("inf", "oscillatory", 1e-5) == 0.0
    assert math.isinf(sr_from_hamaker(0.0, "steady", 1e-5))
    with pytest.raises(ValueError, match="positive"):
        hamaker_from_sr(-1.0, "steady", 1e-5)


def test_steady_rate_and_density():
    run = load_run_config({"protocol": "steady", "integrator": {"St": 0.01}})
    params = code_parameters(run)
    assert params.rate == 1.0 and params.omega == 0.0
    assert params.density == 0.01


@pytest.mark.parametrize(
    "gamma0,samples,dt_max,expected",
    [
        (0.05, 200, 0.0035, 2 * math.pi * 0.05 / 200),  # one step per sample: 0.157%
        (0.05, 50, 0.0035, math.pi * 0.05 / 50),  # 0.628% intervals in two equal steps
        (0.2, 200, 0.0016, 2 * math.pi * 0.2 / 200 / 4),  # 0.628% in four steps of 0.157%
        (0.1, 200, 2 * math.pi * 0.1 / 200, 2 * math.pi * 0.1 / 200),  # cap met exactly
    ],
)
def test_implicit_strain_per_step(gamma0, samples, dt_max, expected):
    assert implicit_strain_per_step(gamma0, samples, dt_max) == pytest.approx(expected, rel=1e-12)


def _doc_examples(repo_root):
    """The YAML run configs of docs/parameters.md's worked examples."""
    import yaml

    text = (repo_root / "docs" / "parameters.md").read_text()
    blocks = text.split("```yaml\n")[1:]
    return [yaml.safe_load(block.split("```", 1)[0]) for block in blocks]


def test_documented_verlet_examples_match_the_authors_code_units(repo_root):
    """docs/parameters.md: the authors' rho = mu = a = 1, dt = 2e-4, k_n = 1e4, A = 7e-8 at
    gdot_ref = 0.005 (oscillatory) and 0.01 (steady), in units of gdot_ref."""
    examples = {ex["protocol"]: ex for ex in _doc_examples(repo_root)}
    for protocol, gdot_ref in (("oscillatory", 0.005), ("steady", 0.01)):
        params = code_parameters(load_run_config(examples[protocol]))
        assert params.density == pytest.approx(1.0 * gdot_ref)  # St = rho gdot a^2 / mu
        assert params.dt_max == pytest.approx(2e-4 * gdot_ref)
        assert params.k_n * gdot_ref == pytest.approx(1e4, rel=1e-6)
        assert params.hamaker * gdot_ref == pytest.approx(7e-8, rel=1e-3)
