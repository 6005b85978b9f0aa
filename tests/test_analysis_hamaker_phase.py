"""Hamaker estimate (SI units) and the phase diagram: the paper's numbers as known answers."""

from __future__ import annotations

import numpy as np
import pytest

from sheared.analysis import (
    PAPER_SUSPENSION,
    AnalysisError,
    Suspension,
    critical_amplitude_attraction,
    critical_amplitude_collisions,
    hamaker_constant,
    hamaker_from_fits,
    omega_tau_a,
    phase_diagram,
    shear_rate_number,
    tau_a,
    two_regime_fit,
)
from sheared.analysis.phase_diagram import (
    ATTRACTION_IRREVERSIBLE,
    COLLISION_IRREVERSIBLE,
    REVERSIBLE,
)

# The paper's parameters written out in SI, independently of sheared.analysis.parameters.
A_M, ETA0, EPS2 = 7.7e-6, 15.8, 1e-5 * (7.7e-6) ** 2


def test_paper_parameters_and_viscous_scale():
    assert PAPER_SUSPENSION.radius_m == 7.7e-6
    assert PAPER_SUSPENSION.eta0_pa_s == 15.8
    assert PAPER_SUSPENSION.viscous_scale_j_s == pytest.approx(6 * ETA0 * EPS2 * A_M, rel=1e-14)
    assert PAPER_SUSPENSION.viscous_scale_j_s == pytest.approx(4.33e-19, rel=2e-3)


def test_hamaker_example_of_the_paper():
    res = hamaker_constant(94.0, 100.0)
    hamaker = float(res["hamaker_constant"])
    assert hamaker == pytest.approx(6 * ETA0 * EPS2 * A_M * 94.0 / 100.0, rel=1e-14)
    assert 3.9e-19 < hamaker < 4.2e-19  # "about 4e-19 J"
    assert hamaker == pytest.approx(4.07e-19, rel=2e-3)
    assert res["hamaker_constant"].attrs["units"] == "J"
    assert res["tau_a"].attrs["units"] == "s"
    assert res["onset_rate"].attrs["units"] == "1/s"
    assert res["eta0"].attrs["units"] == "Pa s"
    assert res["radius"].attrs["units"] == "m"
    assert float(res["tau_a"]) == pytest.approx(6 * ETA0 * EPS2 * A_M / hamaker, rel=1e-14)


def test_hamaker_uncertainty_propagation():
    res = hamaker_constant(90.0, 100.0, onset_rate_se=9.0, sr_c_se=20.0)
    rel = float(res["hamaker_constant_se"]) / float(res["hamaker_constant"])
    assert rel == pytest.approx(np.hypot(0.1, 0.2), rel=1e-12)
    assert float(res["tau_a_se"]) / float(res["tau_a"]) == pytest.approx(rel, rel=1e-12)


def test_hamaker_from_two_fits():
    rate = np.logspace(0.5, 3.5, 13)
    eta_exp = np.where(rate < 94.0, 30 * (rate / 94.0) ** -0.2, 30.0)
    sr = np.logspace(0, 4, 13)
    eta_sim = np.where(sr < 100.0, 5 * (sr / 100.0) ** -0.3, 5.0)
    exp_fit = two_regime_fit(rate, eta_exp, n_boot=50, x_name="gamma0_omega")
    sim_fit = two_regime_fit(sr, eta_sim, n_boot=50, x_name="Sr")
    res = hamaker_from_fits(exp_fit, sim_fit)
    assert float(res["hamaker_constant"]) == pytest.approx(4.068e-19, rel=1e-3)


def test_tau_a_and_sr_definitions():
    assert tau_a(4e-19) == pytest.approx(1.08, abs=0.005)  # docs/claims.md
    # Sr = gamma0 omega tau_a (oscillatory), 2 pi gdot tau_a in steady shear
    assert shear_rate_number(10.0, 4e-19) == pytest.approx(10 * tau_a(4e-19))
    assert shear_rate_number(10.0, 4e-19, protocol="steady") == pytest.approx(
        12 * np.pi * ETA0 * EPS2 * A_M * 10.0 / 4e-19
    )
    other = Suspension(radius_m=1e-6, eta0_pa_s=1.0, eps2_over_a2=1e-4)
    assert tau_a(1e-20, other) == pytest.approx(6 * 1.0 * 1e-4 * 1e-12 * 1e-6 / 1e-20)
    with pytest.raises(AnalysisError, match="positive"):
        hamaker_constant(0.0, 100.0)


def test_collision_threshold_of_pine():
    g = critical_amplitude_collisions([0.2, 0.4, 0.5])
    assert float(g.sel(phi=0.4)) == pytest.approx(0.82, abs=1e-12)
    assert float(g.sel(phi=0.2)) / float(g.sel(phi=0.4)) == pytest.approx(2**1.93, rel=1e-12)
    assert g.attrs["C"] == pytest.approx(0.82 * 0.4**1.93)


def test_attraction_threshold_example_of_the_paper():
    w = omega_tau_a(5.0, 4.07e-19)
    g = critical_amplitude_attraction(w, sr_c=100.0)
    assert float(g[0]) == pytest.approx(18.8, abs=0.05)
    # docs/claims.md: A = 4e-19 J gives 18.5
    assert float(critical_amplitude_attraction(omega_tau_a(5.0, 4e-19))[0]) == pytest.approx(
        18.5, abs=0.05
    )


def test_phase_diagram_classification_and_window():
    w_paper = float(omega_tau_a(5.0, 4.07e-19))
    ds = phase_diagram(
        [0.3, 0.4, 0.5], [w_paper, 1000.0], [0.05, 0.5, 0.9, 30.0], sr_c=100.0, sr_c_se=20.0
    )
    at = ds.sel(phi=0.4)
    # 40 % at 5 rad/s: attraction-irreversible up to 0.82, collisions above; no window
    assert at["regime"].sel(omega_tau_a=w_paper).values.tolist() == [
        ATTRACTION_IRREVERSIBLE,
        ATTRACTION_IRREVERSIBLE,
        COLLISION_IRREVERSIBLE,
        COLLISION_IRREVERSIBLE,
    ]
    assert float(at["window"].sel(omega_tau_a=w_paper)) == 0.0
    # fast oscillation: gamma0_omega^c = 0.1, window 0.72 at phi = 0.4
    fast = at.sel(omega_tau_a=1000.0)
    assert fast["regime"].values.tolist() == [
        ATTRACTION_IRREVERSIBLE,
        REVERSIBLE,
        COLLISION_IRREVERSIBLE,
        COLLISION_IRREVERSIBLE,
    ]
    assert float(fast["window"]) == pytest.approx(0.72, abs=1e-12)
    assert int(fast["has_reversible_window"]) == 1
    assert float(ds["Sr"].sel(omega_tau_a=1000.0, gamma0=0.5)) == pytest.approx(500.0)
    assert ds["regime"].dims == ("phi", "omega_tau_a", "gamma0")
    assert ds["regime"].attrs["flag_meanings"].split()[0] == "reversible"
    assert float(ds["gamma0_omega_c_se"].sel(omega_tau_a=1000.0)) == pytest.approx(0.02)
    for name, var in ds.variables.items():
        assert {"units", "long_name"} <= set(var.attrs), name
    # the window shrinks as phi grows (Fig. 5c)
    assert np.all(np.diff(ds["window"].sel(omega_tau_a=1000.0).values) < 0)


def test_phase_diagram_rejects_bad_grids():
    with pytest.raises(AnalysisError, match="positive"):
        phase_diagram([0.0, 0.4], [1.0], [0.1])
