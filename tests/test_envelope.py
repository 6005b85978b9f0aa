"""Period skipping (sheared.envelope): the error-control pieces against known answers, the
controller on synthetic stroboscopic maps, and whole runs against brute force."""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr

from sheared.config import ConfigError
from sheared.envelope import (
    EXTRAPOLATE,
    REJECT,
    EnvelopeController,
    SkipSettings,
    curvature_skip,
    far_skip,
    gap_skip,
    near_skip,
    pair_gaps,
    periodic_increment,
)
from sheared.runinfo import mean_viscosity
from sheared.simulation import checkpoint_path, load_run_config, simulate

# -- the pieces --------------------------------------------------------------------------------


def test_curvature_skip_known_answers():
    # K (K + 1) / 2 * c <= tol: c = 1e-6, tol = 1e-6 -> K = 1; tol = 3e-6 -> K = 2 (3 <= 3);
    # tol = 5.9e-6 -> K = 2 (K = 3 needs 6e-6)
    assert curvature_skip(1e-6, 1e-6, 100) == 1
    assert curvature_skip(1e-6, 3e-6, 100) == 2
    assert curvature_skip(1e-6, 5.9e-6, 100) == 2
    assert curvature_skip(1e-6, 6e-6, 100) == 3
    assert curvature_skip(1e-6, 0.5e-6, 100) == 0
    assert curvature_skip(0.0, 1e-6, 17) == 17
    assert curvature_skip(1e-30, 1e-6, 17) == 17


def test_gap_skip_known_answers():
    closing = np.array([0.01, -0.5, 1e-4])
    h_min = np.array([0.1, 0.001, 0.0005])
    # pair 0: 0.1 * 0.1 / 0.01 = 1; pair 2: 0.1 * max(0.0005, 0.001) / 1e-4 = 1 -> K = 1
    assert gap_skip(closing, h_min, 0.1, 0.001, 50) == 1
    # without pair 0: pair 2 alone allows 1; opening pairs never limit
    assert gap_skip(closing[1:], h_min[1:], 0.1, 0.001, 50) == 1
    assert gap_skip(np.array([-1.0, 0.0]), np.array([0.1, 0.1]), 0.1, 0.001, 50) == 50
    assert gap_skip(np.array([2e-4]), np.array([0.1]), 0.1, 0.001, 500) == 50


def test_near_skip_known_answers():
    # 0.1 * 2e-5 / 1e-7 = 20; opening pairs never limit; an unmeasured closing allows nothing
    assert near_skip(np.array([1e-7, -1.0]), 2e-5, 0.1, 64) == 20
    assert near_skip(np.array([-1e-7, -np.inf]), 2e-5, 0.1, 64) == 64
    assert near_skip(np.array([1e-9, np.nan]), 2e-5, 0.1, 64) == 0
    assert near_skip(np.zeros(0), 2e-5, 0.1, 64) == 64


def test_far_skip_and_periodic_increment():
    delta = np.array([[3e-4, 0.0, 4e-4], [0.0, 1e-4, 0.0]])  # largest |Delta| = 5e-4
    assert far_skip(delta, 0.05, 1000) == 50
    assert far_skip(np.zeros((3, 3)), 0.05, 7) == 7
    box = 10.0
    new = np.array([[0.01, 5.0, 9.99]])
    old = np.array([[9.99, 5.0, 0.02]])
    np.testing.assert_allclose(periodic_increment(new, old, box), [[0.02, 0.0, -0.03]], atol=1e-12)


def test_pair_gaps_across_the_sheared_face():
    box, shift = 10.0, 2.5
    pos = np.array([[5.0, 9.5, 5.0], [2.5 + 0.1, 0.3, 5.0]])
    radius = np.ones(2)
    # j's image below the box: (x - shift, y - L) = (0.1, -9.7) -> r_ij = (-4.9, ...)?
    # its nearest image in y is y_j + L = 10.3, at x_j + shift = 5.1: r = (0.1, 0.8, 0)
    gaps, normal = pair_gaps(pos, radius, np.array([0]), np.array([1]), box, shift)
    np.testing.assert_allclose(gaps, [math.hypot(0.1, 0.8) - 2.0])
    np.testing.assert_allclose(normal[0], np.array([0.1, 0.8, 0.0]) / math.hypot(0.1, 0.8))


# -- the controller on synthetic maps ------------------------------------------------------


def far_apart(n=8, box=40.0, seed=3):
    """Spheres on a lattice with gaps > track_range: no pair is tracked."""
    side = 2
    grid = (np.arange(side) + 0.5) * box / side
    pos = np.array([[x, y, z] for x in grid for y in grid for z in grid])[:n]
    rng = np.random.default_rng(seed)
    return pos + rng.uniform(-0.1, 0.1, pos.shape), np.ones(len(pos)), box


def drive(controller, x0, period_map, n_periods, box):
    """A driver with the simulation's protocol: returns final positions and the actions."""
    x, n = x0.copy(), 0
    actions = []
    while n < n_periods:
        controller.start_period(x)
        x = period_map(x, n)
        n += 1
        controller.track_sample(x, 0.0)
        action = controller.end_of_period(n, x, n_periods - n)
        actions.append((n, action, dict(controller.last)))
        if action == EXTRAPOLATE:
            controller.take_snapshot({"x": x})
            x = controller.extrapolated_positions(x)
            n += controller.pending
        elif action == REJECT:
            x = controller.snapshot["x"].copy()
            n = controller.base
    return x, actions


def test_linear_drift_is_extrapolated_exactly():
    pos, radius, box = far_apart()
    velocity = np.random.default_rng(0).normal(0.0, 1e-5, pos.shape)  # a_1 per period

    def period_map(x, n):
        return (x + velocity) % box

    settings = SkipSettings(enabled=True, tolerance=1e-8, max_skip=32, settle_periods=2)
    ctl = EnvelopeController(settings, radius, box, 0.001)
    x, actions = drive(ctl, pos, period_map, 300, box)
    exact = (pos + 300 * velocity) % box
    np.testing.assert_allclose(periodic_increment(x, exact, box), 0.0, atol=1e-12)
    checked = [d["checked_k"] for _, _, d in actions if "checked_k" in d]
    assert ctl.n_rejected == 0
    # zero curvature: every jump is as long as max_skip (or the run's end) allows
    assert max(checked) == 32 and all(k == 32 for k in checked[:-1])
    assert ctl.n_extrapolated > 250


def test_jump_error_equals_its_estimate_for_a_quadratic_envelope():
    # x_{n+1} = x_n + eps (a + b n): a jump of K from x_p with Delta_p = eps (a + b (p - 1))
    # errs by eps b K (K + 1) / 2 exactly, which is the controller's estimate.
    pos, radius, box = far_apart()
    rng = np.random.default_rng(1)
    a = rng.normal(0.0, 1e-5, pos.shape)
    b = rng.normal(0.0, 1e-8, pos.shape)

    def period_map(x, n):
        return (x + a + b * n) % box

    tol = 1e-6
    settings = SkipSettings(enabled=True, tolerance=tol, max_skip=1000, settle_periods=2)
    ctl = EnvelopeController(settings, radius, box, 0.001)
    n_periods = 400
    x, actions = drive(ctl, pos, period_map, n_periods, box)
    exact = (pos + a * n_periods + b * n_periods * (n_periods - 1) / 2) % box
    err = float(np.max(np.linalg.norm(periodic_increment(x, exact, box), axis=1)))
    checked = [d for _, _, d in actions if "checked_k" in d]
    assert checked, "no jump was made"
    for d in checked:
        k = d["checked_k"]
        np.testing.assert_allclose(
            d["error"], np.max(np.linalg.norm(b, axis=1)) * k * (k + 1) / 2, rtol=1e-6
        )
        assert d["error"] <= tol
    assert ctl.n_rejected == 0
    # errors of successive jumps add up; each is within the tolerance
    assert err <= tol * len(checked)
    assert ctl.n_extrapolated > 0.8 * n_periods


def test_a_sudden_change_is_rejected_and_simulated():
    pos, radius, box = far_apart()
    a = np.full(pos.shape, 1e-6)

    def period_map(x, n):
        # the drift jumps 100-fold at period 40
        return (x + (a if n < 40 else 100 * a)) % box

    settings = SkipSettings(enabled=True, tolerance=1e-7, max_skip=64, settle_periods=2)
    ctl = EnvelopeController(settings, radius, box, 0.001)
    x, actions = drive(ctl, pos, period_map, 120, box)
    assert ctl.n_rejected >= 1
    rejected = [d for _, act, d in actions if act == REJECT]
    assert all(d["error"] > 1e-7 for d in rejected)
    exact = (pos + 40 * a + 80 * 100 * a) % box
    err = np.max(np.abs(periodic_increment(x, exact, box)))
    assert err < 1e-7 * (ctl.n_jumps + 1)


def test_rejections_for_error_back_off():
    """A map with a hidden state (each jump kicks the next period by 10 tolerances, as stale
    warm starts or contact history would): every jump is rejected, and each rejection doubles
    the simulated periods before the next attempt, so the wasted check periods grow only
    logarithmically with the run."""
    pos, radius, box = far_apart()
    a = np.full(pos.shape, 1e-6)
    tol = 1e-7
    last = {"n": -1}

    def period_map(x, n):
        kick = 10 * tol if last["n"] >= 0 and n != last["n"] + 1 else 0.0
        last["n"] = n
        return (x + a + kick) % box

    settings = SkipSettings(enabled=True, tolerance=tol, max_skip=64, settle_periods=3)
    ctl = EnvelopeController(settings, radius, box, 0.001)
    _, actions = drive(ctl, pos, period_map, 3000, box)
    rejected = [n for n, act, _ in actions if act == REJECT]
    assert ctl.n_extrapolated == 0 and len(rejected) >= 5
    # waits of 3, 6, 12, ... 256 (MAX_WAIT) periods: 7 doublings, then one try per 256
    assert len(rejected) <= 7 + 3000 // 256 + 1
    gaps = np.diff(rejected)
    assert np.all(gaps[1:] >= gaps[:-1] - 1), "the waits never shrink without an accepted jump"


def test_closing_pair_limits_the_jumps_and_stops_them_near_contact():
    box = 20.0
    pos = np.array([[5.0, 5.0, 5.0], [7.3, 5.0, 5.0], [15.0, 15.0, 15.0]])  # gap 0.3
    radius = np.ones(3)
    closing = 1e-4  # a_1 per period

    def period_map(x, n):
        y = x.copy()
        y[1, 0] -= closing
        return y

    settings = SkipSettings(
        enabled=True, tolerance=1.0, max_skip=10_000, settle_periods=2, contact_guard=0.002
    )
    ctl = EnvelopeController(settings, radius, box, 0.001)
    x, n, gaps = pos.copy(), 0, []
    while n < 4000:
        ctl.start_period(x)
        before = pair_gaps(x, radius, np.array([0]), np.array([1]), box, 0.0)[0][0]
        x = period_map(x, n)
        n += 1
        ctl.track_sample(x, 0.0)
        action = ctl.end_of_period(n, x, 4000 - n)
        if action == EXTRAPOLATE:
            after = pair_gaps(ctl.extrapolated_positions(x), radius, [0], [1], box, 0.0)[0][0]
            h_min = min(before, pair_gaps(x, radius, [0], [1], box, 0.0)[0][0])
            # a jump closes the gap by at most gap_fraction max(h_min, h_inner)
            assert before - after <= 0.1 * max(h_min, 0.001) + closing + 1e-12
            gaps.append(after)
            ctl.take_snapshot({"x": x})
            x = ctl.extrapolated_positions(x)
            n += ctl.pending
        assert action != REJECT
        gap = pair_gaps(x, radius, [0], [1], box, 0.0)[0][0]
        if gap < 0.0:
            break
    assert gaps and min(gaps) >= 0.002 * 0.9  # near the guard, K c <= 0.1 h allows K < 2
    assert gap < 0.0, "the pair should have been brought to contact by simulated periods"


def near_pair_run(closing, n_periods, drift=1e-7, gap0=2.6e-5, kernel_gap=False, near_fraction=0.1):
    """A pair at gap ``gap0`` (a_1) closing by ``closing`` per period beside drifting far
    spheres, driven like the simulation; returns the controller, the pair's gap before and
    after every jump (with the smallest gap of the period it jumped from) and the final gap.
    With ``kernel_gap`` the pair is not tracked (it is far at the stroboscopic instants) and
    only the kernels' smallest gap, passed to track_sample, shows the approach."""
    box = 40.0
    pos = np.array([[5.0, 5.0, 5.0], [7.0 + gap0, 5.0, 5.0], [25.0, 25.0, 25.0], [25.0, 5.0, 25.0]])
    radius = np.ones(len(pos))
    settings = SkipSettings(
        enabled=True, tolerance=1e-5, max_skip=64, settle_periods=2, near_fraction=near_fraction
    )
    ctl = EnvelopeController(settings, radius, box, 0.001)
    x, n, jumps = pos.copy(), 0, []

    def gap(y):
        return pair_gaps(y, radius, np.array([0]), np.array([1]), box, 0.0)[0][0]

    if kernel_gap:  # the pair is out of track_range at the stroboscopic instants
        x[1, 0] += 1.0
    while n < n_periods:
        ctl.start_period(x)
        x = x.copy()
        x[1, 0] -= closing
        x[2:, 1] += drift
        n += 1
        h_kernel = gap(x) - 1.0 if kernel_gap else math.inf
        ctl.track_sample(x, 0.0, int(min(gap(x), h_kernel) < 0.0), h_kernel)
        action = ctl.end_of_period(n, x, n_periods - n)
        assert action != REJECT
        if action == EXTRAPOLATE:
            before = gap(x) - (1.0 if kernel_gap else 0.0)
            ctl.take_snapshot({"x": x})
            x = ctl.extrapolated_positions(x)
            jumps.append((before, gap(x) - (1.0 if kernel_gap else 0.0), ctl.pending))
            n += ctl.pending
        if gap(x) - (1.0 if kernel_gap else 0.0) < 0.0:
            break
    return ctl, jumps, gap(x) - (1.0 if kernel_gap else 0.0)


def test_a_reversible_near_approach_is_skipped():
    # the authors' phi = 0.50 seed: one pair at 2.6e-5 a_1 in every period, far below
    # contact_guard, does not move; everything else drifts slowly
    ctl, jumps, final = near_pair_run(0.0, 2000)
    assert ctl.n_extrapolated > 0.9 * 2000
    assert max(k for _, _, k in jumps) == 64
    assert final == pytest.approx(2.6e-5, abs=1e-12)


def test_a_near_pair_closing_on_contact_is_brought_there_by_simulated_periods():
    closing = 2e-7  # a_1 per period: contact after 130 periods
    ctl, jumps, final = near_pair_run(closing, 2000)
    assert jumps, "the pair is far enough from contact at first to allow jumps"
    for before, after, _k in jumps:
        # no h_inner floor below the guard: a jump closes by at most 0.1 of the gap
        assert before - after <= 0.1 * before + 1e-15
    assert final < 0.0, "contact reached"
    assert ctl.n_rejected == 0
    # below 0.1 h / c = 2 periods of room (h < 4e-6) only simulated periods remain
    assert min(after for _, after, _ in jumps) > 0.9 * 2 * closing / 0.1


def test_near_fraction_sets_how_much_of_its_gap_a_jump_may_close():
    """A pair closing steadily on contact: each jump closes at most near_fraction of the gap,
    so the approach takes ~ln(h0/h1)/near_fraction jumps; a larger fraction simulates fewer
    periods and still reaches contact in a simulated period, at the same period."""
    closing, out = 2e-7, {}
    for fraction in (0.1, 0.5):
        ctl, jumps, final = near_pair_run(closing, 2000, near_fraction=fraction)
        for before, after, _k in jumps:
            assert before - after <= fraction * before + 1e-15
        # reached by a simulated period: the overlap is one period's closing, not a jump's
        assert -closing - 1e-15 <= final < 0.0 and ctl.n_rejected == 0
        out[fraction] = ctl
    assert out[0.5].last["period"] == out[0.1].last["period"], "same contact period"
    assert out[0.5].n_jumps < out[0.1].n_jumps
    assert out[0.5].n_extrapolated > out[0.1].n_extrapolated


def test_a_near_approach_seen_only_by_the_kernels_limits_the_jumps_too():
    closing = 2e-7
    ctl, jumps, final = near_pair_run(closing, 2000, kernel_gap=True)
    for before, after, _k in jumps:
        assert before - after <= 0.1 * before + 1e-15
    assert final < 0.0
    # the far spheres alone would jump 64 periods at a time from the start
    assert ctl.n_jumps > 0 and min(k for _, _, k in jumps[-3:]) < 64


def contact_pair_run(gap_of, n_periods, *, touched="kernels", drift=1e-7, **settings):
    """Spheres 0-1 and 2-3 in pairs whose gaps (a_1) at each period n are ``gap_of(n)`` (a
    pair of floats), beside a far sphere drifting by ``drift`` per period, driven like the
    simulation. ``touched``: "kernels" passes the spheres with a negative gap (what the
    kernels see), "extra" adds the far sphere to them (a contact nobody tracks), None passes
    nothing. Returns the controller and, per simulated period, (period, action, last)."""
    box = 40.0
    radius = np.ones(5)

    def positions(n):
        g01, g23 = gap_of(n)
        return np.array(
            [
                [5.0, 5.0, 5.0],
                [7.0 + g01, 5.0, 5.0],
                [5.0, 20.0, 5.0],
                [7.0 + g23, 20.0, 5.0],
                [25.0, 25.0 + drift * n, 25.0],
            ]
        )

    ctl = EnvelopeController(
        SkipSettings(enabled=True, max_skip=64, settle_periods=2, **settings), radius, box, 0.001
    )
    n, log = 0, []
    while n < n_periods:
        ctl.start_period(positions(n))
        n += 1
        x = positions(n)
        gaps = np.array(gap_of(n))
        contact = bool(np.any(gaps < 0.0))
        ctl.track_sample(x, 0.0, int(contact), float(gaps.min()))
        kernels = np.zeros(5, dtype=bool)
        kernels[:2], kernels[2:4] = gaps[0] < 0.0, gaps[1] < 0.0
        if touched == "extra":
            kernels[4] = contact
        action = ctl.end_of_period(n, x, n_periods - n, None if touched is None else kernels)
        log.append((n, action, dict(ctl.last)))
        if action == EXTRAPOLATE:
            n += ctl.pending
        elif action == REJECT:
            n = ctl.base
    return ctl, log


def steady_contact(n):
    # the authors' phi = 0.50 seed at Sr = 100: one pair touching at the same depth every
    # period once settled; the other pair far
    return -2.25e-7, 0.3


def test_a_steady_contact_pattern_is_skipped():
    ctl, log = contact_pair_run(steady_contact, 2000)
    assert ctl.n_rejected == 0
    assert ctl.n_extrapolated > 0.9 * 2000
    # every simulated period saw the contact, and the jumps' error was held to gap_fraction
    # of its depth
    assert all(d["contacts"] == 1 for _, _, d in log)
    assert all(d["depth"] == pytest.approx(2.25e-7) for _, _, d in log)
    assert all(d["error"] <= 0.1 * 2.25e-7 for _, _, d in log if "error" in d)


@pytest.mark.parametrize(
    "touched, settings",
    [("extra", {}), (None, {}), ("kernels", {"through_contacts": False})],
    ids=["a contact nobody tracks", "no kernel record", "through_contacts off"],
)
def test_a_contact_of_unknown_pattern_allows_no_jump(touched, settings):
    ctl, log = contact_pair_run(steady_contact, 200, touched=touched, **settings)
    assert ctl.n_jumps == 0 and len(log) == 200
    # the contact-free far sphere alone would allow jumps: the same run without the contact
    free, _ = contact_pair_run(lambda n: (0.3, 0.3), 200, touched=touched, **settings)
    assert free.n_extrapolated > 150


def first_period(log, key, test):
    """The first simulated period that passes ``test`` and stands (a rejected check period is
    simulated again, from the jump's base)."""
    return next(n for n, action, d in log if test(d[key]) and action != REJECT)


def test_a_new_contact_beside_a_steady_one_is_found_by_a_simulated_period():
    """Pair 2-3 closes at 2e-7 a_1 per period from 1e-4 (first negative gap at period 501)
    while pair 0-1 sits in steady contact: the jumps shrink as it nears contact and the
    period that first shows both contacts is the brute-force one."""

    def gaps(n):
        return -2.25e-7, max(1e-4 - 2e-7 * n, -1e-7)

    ctl, log = contact_pair_run(gaps, 1000)
    brute = next(n for n in range(1, 1000) if gaps(n)[1] < 0.0)
    assert brute == 501
    assert first_period(log, "contacts", lambda c: c == 2) == brute
    assert ctl.n_extrapolated > 0.5 * brute, "jumps before the approach"
    # after the new contact settles, the two-contact pattern is skipped too
    assert any(d.get("checked_k", 0) >= 2 and d["contacts"] == 2 for _, _, d in log)


def test_a_releasing_contact_is_released_in_a_simulated_period():
    """Pair 0-1's depth shrinks by 3e-10 a_1 per period from 1e-7 (a gap from period 334 on,
    so period 335, from 334 to 335, is the first without a contact): each jump changes the
    depth by at most near_fraction of it, and the first contact-free period is the
    brute-force one."""

    def gaps(n):
        return -1e-7 + 3e-10 * n, 0.3

    ctl, log = contact_pair_run(gaps, 800)
    brute = next(n for n in range(1, 800) if min(gaps(n - 1)[0], gaps(n)[0]) >= 0.0)
    assert brute == 335
    assert first_period(log, "contacts", lambda c: c == 0) == brute
    assert ctl.n_rejected == 0
    for _, _, d in log:
        if "limit_depth" in d and d["contacts"] == 1:
            assert d["limit_depth"] * 3e-10 <= 0.1 * d["depth"] + 1e-18


def test_a_contact_that_a_jump_would_skip_over_is_rejected():
    """A second contact that begins inside a jump (period 300) shows in the check period's
    pattern: the jump is rejected and its periods simulated, so the contact is found at the
    period brute force finds it."""

    def gaps(n):
        return -2.25e-7, (-1e-7 if n >= 300 else 0.3)

    ctl, log = contact_pair_run(gaps, 600)
    assert ctl.n_rejected >= 1
    assert first_period(log, "contacts", lambda c: c == 2) == 300


def test_controller_state_round_trips():
    pos, radius, box = far_apart()
    settings = SkipSettings(enabled=True, settle_periods=2)
    ctl = EnvelopeController(settings, radius, box, 0.001)
    ctl.start_period(pos, np.arange(5.0))
    ctl.track_sample(pos + 1e-6, 0.0)
    ctl.take_snapshot({"pos": pos})
    ctl.pending, ctl.base, ctl.n_jumps = 7, 12, 3
    other = EnvelopeController(settings, radius, box, 0.001)
    other.restore({k: np.array(v) for k, v in ctl.arrays().items()})
    for name, value in ctl.arrays().items():
        np.testing.assert_array_equal(value, other.arrays()[name], err_msg=name)


# -- the run config ------------------------------------------------------------------------


def test_period_skipping_is_off_by_default_and_validated():
    config = load_run_config({"phi": 0.3, "N": 20})
    assert config["integrator"]["period_skipping"]["enabled"] is False
    with pytest.raises(ConfigError, match="period_skipping"):
        load_run_config({"phi": 0.3, "N": 20, "integrator": {"period_skipping": {"max_skip": 0}}})
    with pytest.raises(ConfigError, match=r"period_skipping\.enabled"):
        load_run_config(
            {
                "phi": 0.3,
                "N": 20,
                "protocol": "steady",
                "integrator": {"period_skipping": {"enabled": True}},
            }
        )


# -- whole runs ----------------------------------------------------------------------------


def skipping_run(periods, sr, enabled, **skip):
    return {
        "phi": 0.3,
        "N": 40,
        "seed": 5,
        "gamma0": 0.05,
        "Sr": sr,
        "progress": False,
        "lubrication_taper": 0.02,
        "length": {"periods": periods},
        "sampling": {"per_period": 16},
        "integrator": {
            "stepper": "trapezoidal",
            "tolerance": 1.0,
            "dt_max": 1.0001 * 2 * math.pi * 0.05 / 16,
            "cg_tolerance": 1e-9,
            "period_skipping": {"enabled": enabled, "settle_periods": 2, **skip},
        },
    }


def eta_prime_per_period(ds, per_period=16):
    sxy = ds.stress.sel(component="xy").values.sum(axis=1)
    phase = ds.attrs["omega"] * ds.time.values
    return 2.0 * np.mean((sxy * np.cos(phase)).reshape(-1, per_period), axis=1)


def test_skipping_run_marks_extrapolated_periods_and_resumes_identically(tmp_path):
    config = skipping_run(24, 10.0, True)
    whole = tmp_path / "whole.nc"
    simulate(config, whole)
    split = tmp_path / "split.nc"
    # stop inside the first jump's check period, with a snapshot pending
    ckpt = simulate(config, split, stop_after_samples=3 * 16 + 5)
    assert ckpt == checkpoint_path(split)
    while ckpt.suffix == ".npz":
        ckpt = simulate(config, split, stop_after_samples=37)
    with xr.open_dataset(whole) as a, xr.open_dataset(split) as b:
        flags = a.period_extrapolated.values
        assert flags.sum() > 0 and flags[-1] == 0 and flags[:2].sum() == 0
        assert a.period_extrapolated.attrs["units"] == "1"
        assert "extrapolated" in a.period_extrapolated.attrs["long_name"]
        assert a.attrs["skip_n_extrapolated"] == flags.sum()
        assert np.isnan(a.stress.values[np.repeat(flags, 16).astype(bool)]).all()
        for name in a.data_vars:
            np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
        # `sheared info` averages the simulated periods; an extrapolated one is not zero stress
        simulated = ~np.repeat(flags, 16).astype(bool)
        sxy = a.stress.sel(component="xy").values.sum(axis=1)[simulated]
        phase = a.attrs["omega"] * a.time.values[simulated]
        expected = 2 * np.mean(sxy * np.cos(phase))
        assert mean_viscosity(a)["eta'_total"] == pytest.approx(expected, rel=1e-12)


def test_skipping_reproduces_brute_force_eta_prime_and_onset(tmp_path):
    """N = 40, Sr = 0.3: strong attraction, a first contact after some tens of periods."""
    periods = 90
    out = {}
    for enabled in (False, True):
        path = tmp_path / f"run_{enabled}.nc"
        simulate(skipping_run(periods, 0.3, enabled), path)
        out[enabled] = xr.load_dataset(path)
    brute, fast = out[False], out[True]
    from sheared.analysis.activity import active_fraction
    from sheared.analysis.rheology import oscillatory_periods

    skipped = fast.period_extrapolated.values.astype(bool)
    assert skipped.sum() >= 10, "the test needs a run that skips periods"
    e_b, e_f = eta_prime_per_period(brute), eta_prime_per_period(fast)
    assert np.all(np.isnan(e_f[skipped]))
    rel = np.abs(e_f[~skipped] - e_b[~skipped]) / np.abs(e_b[~skipped])
    assert rel.max() <= 1e-3
    # the analysis sees the extrapolated periods as such
    series = oscillatory_periods(fast)
    np.testing.assert_array_equal(series["extrapolated"].values, skipped)
    onset = {}
    for name, ds in (("brute", brute), ("fast", fast)):
        from sheared.analysis.activity import contact_onset

        onset[name] = contact_onset(active_fraction(ds)["f_a"].values)[1]
    assert not math.isnan(onset["brute"]), "brute force should make a contact in this run"
    assert abs(onset["fast"] - onset["brute"]) <= 0.1 * onset["brute"]


def doublet_run(tmp_path, periods, enabled, through_contacts=True):
    """Two spheres (a_1 and 1.4 a_1) in contact, held there by strong attraction (Sr = 1,
    frictionless), and four far spheres: the doublet settles into a steady contact state
    within a few periods (its stroboscopic positions then move ~7e-8 a_1 per period)."""
    from sheared.packing import Packing, write_seed_file

    box = 12.0
    radius = np.array([1.0, 1.4, 1.0, 1.4, 1.0, 1.0])
    pos = np.array(
        [[3.0, 3.0, 3.0], [0, 0, 0], [9.0, 9.0, 9.0], [9.0, 3.0, 9.0], [3.0, 9.0, 6.0],
         [7.5, 6.0, 1.5]]
    )  # fmt: skip
    axis = np.array([1.0, 0.3, 0.0]) / math.hypot(1.0, 0.3)
    pos[1] = pos[0] + axis * (radius[0] + radius[1] - 2e-5)
    packing = Packing(pos, radius, box)
    seed = tmp_path / "doublet.dat"
    write_seed_file(packing, seed)
    config = skipping_run(periods, 1.0, enabled, through_contacts=through_contacts)
    config.update(
        phi=float(packing.volume_fraction), N=6, mu_c=0.0,
        initial={"packing": "file", "file": str(seed)},
    )  # fmt: skip
    config.pop("seed")
    path = tmp_path / f"doublet_{enabled}_{through_contacts}.nc"
    simulate(config, path)
    return xr.load_dataset(path)


def test_a_doublet_in_steady_contact_is_skipped_as_brute_force_runs_it(tmp_path):
    periods = 120
    brute = doublet_run(tmp_path, periods, False)
    fast = doublet_run(tmp_path, periods, True)
    off = doublet_run(tmp_path, periods, True, through_contacts=False)
    from sheared.analysis.activity import active_fraction

    assert np.all(np.nan_to_num(active_fraction(brute)["f_a"].values) > 0), "always in contact"
    assert off.period_extrapolated.values.sum() == 0, "without through_contacts: no jump"
    skipped = fast.period_extrapolated.values.astype(bool)
    assert skipped.sum() > 0.6 * periods
    f_a = active_fraction(fast)["f_a"].values
    assert np.all(f_a[~skipped] > 0), "every simulated period has the contact"
    e_b, e_f = eta_prime_per_period(brute), eta_prime_per_period(fast)
    rel = np.abs(e_f[~skipped] - e_b[~skipped]) / np.abs(e_b[~skipped])
    assert rel.max() <= 1e-6  # measured 6.6e-8
    box = float(brute.attrs["box_length"])
    final = periodic_increment(fast.positions.values[-1], brute.positions.values[-1], box)
    assert np.max(np.abs(final)) <= 1e-6  # measured 1.6e-8 a_1
