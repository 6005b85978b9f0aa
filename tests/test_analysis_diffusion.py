"""Stroboscopic MSD and diffusivities: random walks with known D, unwrapping, bad input."""

from __future__ import annotations

import numpy as np
import pytest
from synthetic_runs import oscillatory_run, random_walk

from sheared.analysis import AnalysisError, diffusivity, minimum_image, unwrap
from sheared.analysis.diffusion import fit_range

GAMMA0 = 0.05
D_TRUE = np.array([0.3, 0.05, 0.1])  # a_1^2 per unit accumulated strain


def _walk_run(n_periods, n_particles, seed, box=12.0, d=D_TRUE, radius=None):
    rng = np.random.default_rng(seed)
    pos = random_walk(n_periods + 1, n_particles, box, 2 * d * 4 * GAMMA0, rng=rng)
    return oscillatory_run(
        gamma0=GAMMA0,
        n_periods=n_periods,
        samples_per_period=8,
        positions=pos,
        n_particles=n_particles,
        box_length=box,
        radius=radius,
        seed=seed,
    )


def test_random_walk_recovers_known_anisotropic_D():
    res = diffusivity(_walk_run(40, 500, seed=1), discard_periods=0)
    err = np.abs(res["D"].values - D_TRUE)
    assert np.all(err <= 2.5 * res["D_se"].values), (res["D"].values, res["D_se"].values)
    assert np.all(res["D_ci_low"].values < D_TRUE) and np.all(res["D_ci_high"].values > D_TRUE)
    # the MSD curve itself: <Delta^2> = 2 D gamma_tot at every lag
    msd = res["msd"].sel(lag=5).values
    np.testing.assert_allclose(msd, 2 * D_TRUE * 4 * GAMMA0 * 5, rtol=0.1)
    assert res["D"].attrs["units"] == "a_1^2"


def test_bootstrap_error_is_calibrated_over_replicates():
    z = []
    for seed in range(30):
        res = diffusivity(_walk_run(20, 150, seed=100 + seed), discard_periods=0, n_boot=100)
        z.append((res["D"].values - D_TRUE) / res["D_se"].values)
    z = np.asarray(z)
    assert abs(z.mean()) < 0.35
    assert 0.7 < z.std() < 1.4


def test_fit_range_rule():
    assert fit_range(20) == (2, 10)
    assert fit_range(6) == (1, 3)
    assert fit_range(100) == (10, 50)
    res = diffusivity(_walk_run(20, 50, seed=2), discard_periods=0)
    assert (int(res["fit_lag_min"]), int(res["fit_lag_max"])) == (2, 10)
    assert res.sizes["lag"] == 20
    np.testing.assert_allclose(res["lag_gamma_tot"].values, 4 * GAMMA0 * np.arange(1, 21))


def test_unwrapping_across_periodic_faces():
    box = 10.0
    true = np.zeros((30, 2, 3))
    true[:, 0, 0] = 0.5 + 3.3 * np.arange(30)  # crosses the x face many times
    true[:, 1, 1] = 9.0 - 4.1 * np.arange(30)  # and the y face, downwards
    true[:, :, 2] = 5.0
    path, steps = unwrap(np.mod(true, box), box)
    np.testing.assert_allclose(path, true, atol=1e-9)
    np.testing.assert_allclose(steps[:, 0, 0], 3.3, atol=1e-9)


def test_minimum_image_obeys_lees_edwards_against_brute_force():
    """Whenever some sheared image lies within L/2 (every contact does), the rule finds the
    nearest one: checked against all images."""
    rng = np.random.default_rng(5)
    box = 8.0
    for shift in (0.0, 1.7, 5.9):
        xi, xj = rng.uniform(0, box, (400, 3)), rng.uniform(0, box, (400, 3))
        fast = minimum_image(xj - xi, box, shift)
        best = np.full(400, np.inf)
        for a in (-1, 0, 1):
            for b in (-1, 0, 1):  # y image index; its x is displaced by b * shift
                for c in (-1, 0, 1):
                    for extra in (-1, 0, 1):  # shifted images may need one more x cell
                        img = xj + np.array([(a + extra) * box + b * shift, b * box, c * box])
                        best = np.minimum(best, np.linalg.norm(img - xi, axis=1))
        near = best < box / 2
        assert near.sum() > 100
        np.testing.assert_allclose(np.linalg.norm(fast, axis=1)[near], best[near], atol=1e-12)


def test_each_radius_scaling():
    radius = np.where(np.arange(100) < 50, 1.0, 1.4)
    run = _walk_run(20, 100, seed=3, d=np.array([0.2, 0.2, 0.2]), radius=radius)
    a1 = diffusivity(run, discard_periods=0)
    ai = diffusivity(run, discard_periods=0, length="a_i")
    assert ai["D"].attrs["units"] == "a_i^2"
    assert np.all(ai["D"].values < a1["D"].values)
    small_only = np.mean(1 / radius**2)
    np.testing.assert_allclose(ai["D"].values / a1["D"].values, small_only, rtol=0.15)


def test_run_without_stroboscopic_data_is_a_clear_error(tmp_path):
    from synthetic_runs import write_run

    path = write_run(oscillatory_run(stroboscopic=False), tmp_path / "nostrobe.nc")
    with pytest.raises(AnalysisError, match=r"nostrobe\.nc.*missing variable\(s\) positions"):
        diffusivity(path)


def test_too_few_periods_for_a_fit_is_a_clear_error():
    with pytest.raises(AnalysisError, match=r"at least 6 periods after the transient.*has 5"):
        diffusivity(_walk_run(5, 20, seed=4))


def test_a_step_longer_than_the_unwrapping_allows_is_an_error():
    pos = np.zeros((7, 1, 3)) + 1.0
    pos[4:, 0, 0] += 4.7  # 0.47 L in one period
    run = oscillatory_run(n_periods=6, positions=pos, n_particles=1, box_length=10.0)
    with pytest.raises(AnalysisError, match="unwrapping is ambiguous"):
        diffusivity(run)


def test_fft_msd_equals_the_direct_average_over_time_origins():
    from sheared.analysis.diffusion import _msd_per_particle

    rng = np.random.default_rng(9)
    path = np.cumsum(rng.normal(size=(17, 4, 3)), axis=0) + 100.0
    direct = np.array([np.mean((path[m:] - path[:-m]) ** 2, axis=0) for m in range(1, 17)])
    np.testing.assert_allclose(_msd_per_particle(path), direct, rtol=1e-10, atol=1e-10)
