"""The transient (MSER) and block-averaging (batch means) rules."""

from __future__ import annotations

import numpy as np
import pytest

from sheared.analysis import AnalysisError, batch_means, mser_truncation


def test_mser_finds_a_step_and_leaves_a_flat_series_alone():
    rng = np.random.default_rng(0)
    x = np.concatenate([np.full(7, 5.0), np.zeros(30)]) + 0.1 * rng.normal(size=37)
    # MSER removes the whole step; it may also drop a few noise values (a known trait of the
    # rule), never more than half the series
    assert 7 <= mser_truncation(x) <= 18
    assert mser_truncation(np.concatenate([np.full(7, 5.0), np.zeros(30)])) == 7
    assert mser_truncation(np.full(20, 3.14159)) == 0
    assert mser_truncation(np.full(20, 3.0) + 1e-17 * np.arange(20)) == 0


def test_mser_never_cuts_more_than_half_or_below_min_keep():
    x = np.linspace(10.0, 0.0, 21)  # never settles: the cut hits its limit
    assert mser_truncation(x) == 10
    assert mser_truncation(np.arange(6.0), min_keep=4) <= 2


def test_batch_means_block_rule():
    x = np.arange(25.0)
    est = batch_means(x)
    # b = 25 // 10 = 2, 12 blocks, the oldest value dropped
    assert (est.block_size, est.n_blocks, est.n_values) == (2, 12, 25)
    blocks = x[1:].reshape(12, 2).mean(axis=1)
    assert est.mean == pytest.approx(blocks.mean())
    assert est.se == pytest.approx(blocks.std(ddof=1) / np.sqrt(12))
    small = batch_means(np.array([1.0, 2.0, 3.0, 4.0, 5.0]))
    assert (small.block_size, small.n_blocks) == (1, 5)
    assert small.ci95 == pytest.approx(2.776445 * small.se, rel=1e-6)


def test_batch_means_needs_four_values():
    with pytest.raises(AnalysisError, match=r"3 value.*at least 4"):
        batch_means(np.ones(3), what="demo")
    with pytest.raises(AnalysisError, match="non-finite"):
        batch_means(np.array([1.0, np.nan, 2.0, 3.0]))
