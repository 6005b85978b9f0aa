"""Active fraction per period and <f_a^inf>, contact and displacement definitions."""

from __future__ import annotations

import numpy as np
import pytest
from synthetic_runs import oscillatory_run

from sheared.analysis import AnalysisError, active_fraction

N = 50


def _flags(fractions):
    flags = np.zeros((len(fractions), N), dtype=np.int8)
    for k, f in enumerate(fractions):
        flags[k, : round(f * N)] = 1
    return flags


def test_contact_fraction_known_answer():
    run = oscillatory_run(n_periods=12, n_particles=N, active=_flags([0.3] * 12))
    res = active_fraction(run)
    np.testing.assert_allclose(res["f_a"].values, 0.3)
    assert float(res["f_a_inf"]) == pytest.approx(0.3, abs=1e-15)
    assert float(res["f_a_inf_se"]) == pytest.approx(0.0, abs=1e-15)
    assert res.attrs["definition"] == "contact"


def test_transient_of_the_active_fraction_is_cut():
    fractions = [0.9, 0.8, 0.7, 0.6, 0.5] + [0.2, 0.22, 0.18, 0.2, 0.24, 0.16] * 3
    res = active_fraction(oscillatory_run(n_periods=23, n_particles=N, active=_flags(fractions)))
    assert int(res["transient_periods"]) == 5
    assert float(res["f_a_inf"]) == pytest.approx(0.2, abs=1e-12)
    assert 0 < float(res["f_a_inf_se"]) < 0.01


def test_displacement_definition_with_threshold():
    pos = np.zeros((11, N, 3)) + 5.0
    for k in range(1, 11):
        pos[k] = pos[k - 1]
        pos[k, : N // 2, 0] += 0.15 * (-1) ** k  # half move 0.15 a_1 every period
        pos[k, N // 2 :, 1] += 0.05  # the others only 0.05 a_1
    run = oscillatory_run(n_periods=10, n_particles=N, positions=pos, box_length=20.0)
    res = active_fraction(run, definition="displacement", threshold=0.1)
    np.testing.assert_allclose(res["f_a"].values, 0.5)
    assert float(res["f_a_inf"]) == pytest.approx(0.5)
    assert res.attrs["threshold"] == 0.1
    low = active_fraction(run, definition="displacement", threshold=0.01)
    assert float(low["f_a_inf"]) == pytest.approx(1.0)


def test_missing_activity_flags_is_a_clear_error():
    run = oscillatory_run(stroboscopic=False)
    with pytest.raises(AnalysisError, match=r"missing variable\(s\) active"):
        active_fraction(run)


def test_gap_definition_counts_near_contacts_by_threshold():
    run = oscillatory_run(n_periods=10, n_particles=N, active=_flags([0.2] * 10))
    closest = np.full((10, N), np.inf, dtype=np.float32)
    closest[:, :10] = -1e-4  # the contacts (h < 0): the run's active flags
    closest[:, 10:20] = 5e-4  # within h_inner = 1e-3
    closest[:, 20:30] = 3e-3  # within eps = 3.16e-3 only
    closest[:, 30:40] = 0.05  # a neighbour inside the range, far from contact
    run["closest_gap"] = (("period", "particle"), closest)
    expected = {None: 0.2, 0.0: 0.2, 1e-3: 0.4, 10**-2.5: 0.6, 0.1: 0.8}
    for threshold, fraction in expected.items():
        res = active_fraction(run, definition="gap", threshold=threshold)
        np.testing.assert_allclose(res["f_a"].values, fraction)
    assert res.attrs["threshold"] == 0.1
    contact = active_fraction(run)
    np.testing.assert_array_equal(contact["f_a"].values, 0.2)


def test_gap_definition_without_closest_gap_is_a_clear_error():
    run = oscillatory_run(n_periods=4, n_particles=N, active=_flags([0.2] * 4))
    with pytest.raises(AnalysisError, match=r"missing variable\(s\) closest_gap"):
        active_fraction(run, definition="gap", threshold=1e-3)
