"""Transient detection and batch-means error bars for series of per-period values.

The two rules, used by every quantity of the analysis:

**Transient rule (MSER, White 1997).** For a series ``x_1..x_n`` (one value per period, or per
strain bin in steady shear) the number of leading values discarded is the ``d`` minimising the
marginal standard error

    MSER(d) = sum_{i>d} (x_i - mean(x_{d+1..n}))^2 / (n - d)^2,

over ``0 <= d <= n // 2`` with at least ``min_keep`` values kept. Ties (a series without noise)
resolve to the smallest ``d``. If the minimum sits at the upper limit ``n // 2`` the series may
not have reached a steady state; results then carry ``transient_at_limit = 1``.

**Block-averaging rule (batch means with about ten batches, Schmeiser 1982).** The ``n`` kept
values are grouped into ``B`` consecutive blocks of ``b = max(1, n // 10)`` values
(``B = n // b``, so 10 to 19 blocks, or ``n`` blocks of one value when ``n < 20``); the
``n - B b`` oldest values are dropped. The estimate is the mean of the block means, its standard
error ``sd(block means) / sqrt(B)`` and the 95 % interval uses Student's t with ``B - 1``
degrees of freedom. At least ``min_blocks = 4`` blocks are required.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats as _stats

from sheared.analysis._common import AnalysisError

#: Target number of batches of the batch-means rule.
TARGET_BLOCKS = 10
#: Fewest blocks (and so kept values) for an error bar.
MIN_BLOCKS = 4


def mser_truncation(values: np.ndarray, *, min_keep: int = MIN_BLOCKS) -> int:
    """Number of leading values to discard, by the MSER rule (see module docstring).

    Parameters
    ----------
    values:
        1-D series, oldest first. Must be finite.
    min_keep:
        Fewest values that must remain after the truncation.

    Returns
    -------
    int
        ``d`` in ``[0, min(n // 2, n - min_keep)]``.
    """
    x = np.asarray(values, dtype=float)
    n = x.size
    if x.ndim != 1 or n < min_keep:
        raise ValueError(f"MSER needs a 1-D series of at least {min_keep} values, got {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError("MSER needs finite values")
    d_max = min(n // 2, n - min_keep)
    # Suffix sums give every candidate truncation in one pass; centring on the mean of the
    # second half first keeps the variance free of cancellation.
    rev = (x - x[n // 2 :].mean())[::-1]
    count = np.arange(1, n + 1)
    mean_suffix = (np.cumsum(rev) / count)[::-1]
    sq_suffix = (np.cumsum(rev**2) / count)[::-1]
    var_suffix = np.maximum(sq_suffix - mean_suffix**2, 0.0)
    kept = n - np.arange(n)
    mser = var_suffix * kept / kept**2
    candidates = mser[: d_max + 1]
    # A noise-free series gives MSER values that differ only by round-off; treat values within
    # a tiny fraction of the series' scale as ties so the rule returns 0 for it.
    scale = float(np.mean(x**2)) + np.finfo(float).tiny
    tie = candidates.min() + 1e-20 * scale
    return int(np.flatnonzero(candidates <= tie)[0])


@dataclass(frozen=True)
class BlockEstimate:
    """Batch-means estimate of the mean of a series."""

    mean: float
    se: float
    ci95: float
    n_values: int
    n_blocks: int
    block_size: int

    @property
    def ci_low(self) -> float:
        return self.mean - self.ci95

    @property
    def ci_high(self) -> float:
        return self.mean + self.ci95


def batch_means(
    values: np.ndarray,
    *,
    target_blocks: int = TARGET_BLOCKS,
    min_blocks: int = MIN_BLOCKS,
    what: str = "series",
) -> BlockEstimate:
    """Mean, standard error and 95 % half-width by batch means (see module docstring).

    Raises
    ------
    AnalysisError
        If there are fewer than ``min_blocks`` values, or non-finite values.
    """
    x = np.asarray(values, dtype=float)
    if x.ndim != 1:
        raise ValueError(f"batch means need a 1-D series, got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise AnalysisError(f"{what}: non-finite values in the series")
    n = x.size
    if n < min_blocks:
        raise AnalysisError(
            f"{what}: {n} value(s) after the transient, at least {min_blocks} are needed for "
            "a block-average error bar (run more periods)"
        )
    b = max(1, n // target_blocks)
    n_blocks = n // b
    kept = x[n - n_blocks * b :]
    blocks = kept.reshape(n_blocks, b).mean(axis=1)
    mean = float(blocks.mean())
    se = float(blocks.std(ddof=1) / np.sqrt(n_blocks))
    t = float(_stats.t.ppf(0.975, n_blocks - 1))
    return BlockEstimate(mean, se, t * se, n, n_blocks, b)


@dataclass(frozen=True)
class SteadyStateEstimate:
    """A transient cut by MSER followed by a batch-means estimate."""

    discarded: int
    at_limit: bool
    estimate: BlockEstimate


def steady_state_mean(
    values: np.ndarray,
    *,
    discard: int | None = None,
    what: str = "series",
) -> SteadyStateEstimate:
    """Discard the transient (MSER unless ``discard`` is given) and batch-average the rest."""
    x = np.asarray(values, dtype=float)
    if not np.all(np.isfinite(x)):
        raise AnalysisError(f"{what}: non-finite values in the series")
    if x.size < MIN_BLOCKS:
        raise AnalysisError(
            f"{what}: only {x.size} value(s), at least {MIN_BLOCKS} are needed (run more periods)"
        )
    if discard is None:
        d = mser_truncation(x)
        at_limit = d > 0 and d == min(x.size // 2, x.size - MIN_BLOCKS)
    else:
        if discard < 0 or discard > x.size - MIN_BLOCKS:
            raise AnalysisError(
                f"{what}: cannot discard {discard} of {x.size} values and keep {MIN_BLOCKS}"
            )
        d, at_limit = int(discard), False
    return SteadyStateEstimate(d, at_limit, batch_means(x[d:], what=what))
