"""Period skipping: envelope following of the stroboscopic map in contact-free states.

In the overdamped model a contact-free oscillatory state without attraction is reversible: the
stroboscopic map (positions at t = kT to positions at t = (k+1)T) is the identity. Attraction
adds a slow drift of order 1/Sr per period, so the stroboscopic positions x_k follow a smooth
envelope x(s) of the period count s. Envelope following (Petzold, SIAM J. Numer. Anal. 18, 455,
1981) and projective integration (Gear & Kevrekidis, SIAM J. Sci. Comput. 24, 1091, 2003)
integrate that envelope with steps of many periods, each step fed by one simulated period:

    Delta_p = x_p - x_{p-1}          (one simulated period, periodic minimum image)
    x_{p+K} = x_p + K Delta_p        (K periods extrapolated: forward Euler on the envelope)

after which period p+K+1 is simulated in full from the extrapolated state.

Error control (all lengths in a_1, counts in periods):

* **Curvature.** Forward Euler on the envelope errs by K (K + 1) / 2 |x''| (Delta_p is the
  slope at p - 1/2). |x''| per sphere is the change of Delta between two simulated periods
  divided by the periods between them. K is the largest with K (K + 1) / 2 max|x''| <=
  ``tolerance`` (:func:`curvature_skip`).
* **A posteriori check.** The simulated period after a jump gives Delta_{p+K+1}; the error
  estimate K (K + 1) / 2 max|Delta_{p+K+1} - Delta_p| / (K + 1) must stay within
  ``tolerance``, and the period must have the jump's contact pattern (none, or the steady one
  below), else the jump is *rejected*: the state is restored to the end of period p and the
  periods are simulated in full (so a contact that the jump would have skipped is found by
  brute force, at the period brute force finds it). Each rejection for the error doubles the
  simulated periods needed before the next jump (``settle_periods``, up to :data:`MAX_WAIT`;
  an accepted jump resets it), so that a state whose map does not follow a smooth envelope
  stops paying a check period per attempt.
* **Gaps.** Every pair whose stroboscopic gap is below ``track_range`` is tracked at every
  sample of the simulated period; its smallest gap over the period, h_min, and its predicted
  closing per period c (from Delta, along the pair's stroboscopic line of centres) cap K so that
  K c <= ``gap_fraction`` max(h_min, h_inner) (:func:`gap_skip`). Pairs beyond the tracked
  range: 2 K max|Delta| <= ``gap_fraction`` ``track_range`` (:func:`far_skip`).
* **Near contact.** A pair whose gap came below ``contact_guard`` in the simulated period
  (tracked at the samples, or the kernels' smallest gap over every step) is near contact. For
  it the h_inner floor of the gap limit does not apply: K c_near <= ``near_fraction`` h_near,
  with h_near its smallest gap and c_near the change of that smallest gap since the previous
  simulated period, per period (its stroboscopic closing describes the pair at another phase
  of the period; it still enters the gap limit above). The jump's position error is held to
  ``gap_fraction`` h_near as well (the tolerance of the curvature limit and of the a
  posteriori check). A near pair seen for the first time has no measured
  closing yet and allows no jump (:func:`near_skip`). This lets a state with a reversible
  close approach, such as the authors' phi = 0.50 seed (closest approach 2.6e-5 a_1 in every
  period), be skipped, while a pair that closes on contact is simulated.
* **Steady contacts** (``through_contacts``). A period with contacts may be skipped when its
  *contact pattern* is known and steady: the spheres that touched during the period (the
  kernels' smallest gap of each sphere over every step, passed by the driver) are exactly
  those of the tracked pairs with a negative gap at a sample, and that set of pairs is the
  same as in the previous simulated period. In such a state (the phi = 0.50 seed at Sr = 100:
  one pair touches at the same phase of every period, its depth changing by 1e-10 a_1 over
  250 periods once the contact has settled; docs/integrators.md) the stroboscopic map is
  smooth, and the rules above apply, with two more for the contacts: the jump's position
  error is held to ``gap_fraction`` of the shallowest contact's depth d (the smallest |h_min|
  of the contact pairs), and K |c_d| <= ``near_fraction`` d for each contact pair, c_d the
  change of its depth per period since the previous simulated period, so that no contact
  releases or deepens much inside a jump. The check period must show the same pattern, else
  the jump is rejected and simulated. Near pairs are then those with 0 <= h_min <
  ``contact_guard``; the kernels' smallest gap is the contacts' and no longer limits them.
* **Fallback.** No jump from a period with a contact whose pattern is unknown or changed (or
  any contact, without ``through_contacts``), and none before ``settle_periods`` consecutive
  simulated periods with the same pattern (contact-free counts as the empty pattern).

The Lees-Edwards phase is unchanged by a jump (whole periods); the driver rebuilds the pair
list from the extrapolated positions (simulation.py). The run file marks extrapolated periods
(``period_extrapolated``) and records no stroboscopic frame or stress for them
(docs/run_file.md, docs/integrators.md).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from sheared.kernels.neighbours import build_pair_list

#: Most simulated periods waited before a jump after rejections for error (see ``wait``).
MAX_WAIT = 256

#: What :meth:`EnvelopeController.end_of_period` asks the driver to do next.
SIMULATE, EXTRAPOLATE, REJECT = "simulate", "extrapolate", "reject"


@dataclass(frozen=True)
class SkipSettings:
    """The ``integrator.period_skipping`` block of a run config (lengths in a_1)."""

    enabled: bool = False
    tolerance: float = 1.0e-5
    max_skip: int = 64
    min_skip: int = 2
    gap_fraction: float = 0.1
    contact_guard: float = 0.0005
    near_fraction: float = 0.1
    track_range: float = 0.5
    settle_periods: int = 3
    growth: float = 2.0
    through_contacts: bool = True

    @classmethod
    def from_config(cls, config: Mapping[str, Any]) -> SkipSettings:
        """Settings of a validated run config (defaults filled in by the run schema)."""
        block = dict(config["integrator"].get("period_skipping", {}))
        return cls(**{k: block[k] for k in cls.__dataclass_fields__ if k in block})


def periodic_increment(new: np.ndarray, old: np.ndarray, box: float) -> np.ndarray:
    """new - old to the nearest periodic image (a_1). At whole periods the Lees-Edwards offset
    is zero, so the plain minimum image in x, y and z is the displacement over the period."""
    d = np.asarray(new, dtype=float) - np.asarray(old, dtype=float)
    return d - box * np.round(d / box)


def curvature_skip(curvature: float, tolerance: float, max_skip: int) -> int:
    """Largest K <= max_skip with K (K + 1) / 2 * curvature <= tolerance (curvature in a_1 per
    period squared); max_skip when the curvature is zero."""
    if curvature <= 0.0:
        return int(max_skip)
    k = math.floor((-1.0 + math.sqrt(1.0 + 8.0 * tolerance / curvature)) / 2.0)
    return int(max(0, min(k, max_skip)))


def gap_skip(
    closing: np.ndarray, h_min: np.ndarray, fraction: float, h_floor: float, max_skip: int
) -> int:
    """Largest K <= max_skip with K c <= fraction max(h_min, h_floor) for every closing pair.

    ``closing``: predicted gap closing per period (a_1, > 0 when closing); ``h_min``: each
    pair's smallest gap over the simulated period (a_1)."""
    closing = np.asarray(closing, dtype=float)
    sel = closing > 0.0
    if not np.any(sel):
        return int(max_skip)
    room = fraction * np.maximum(np.asarray(h_min, dtype=float)[sel], h_floor)
    return int(max(0, min(max_skip, math.floor(float(np.min(room / closing[sel]))))))


def near_skip(closing: np.ndarray, h_near: float, fraction: float, max_skip: int) -> int:
    """Largest K <= max_skip with K max(closing) <= fraction h_near, for the pairs near contact.

    ``closing``: each near pair's measured closing per period (a_1; NaN when not measured, which
    allows no jump); ``h_near``: their smallest gap (a_1). Opening pairs (closing <= 0) do not
    limit K."""
    closing = np.asarray(closing, dtype=float)
    if closing.size == 0:
        return int(max_skip)
    if np.any(np.isnan(closing)):
        return 0
    c = float(np.max(closing))
    if c <= 0.0:
        return int(max_skip)
    return int(max(0, min(max_skip, math.floor(fraction * h_near / c))))


def far_skip(delta: np.ndarray, margin: float, max_skip: int) -> int:
    """Largest K <= max_skip with 2 K max|Delta_i| <= margin: no untracked pair can close by
    more than ``margin`` (a_1) over the jump."""
    dmax = float(np.max(np.linalg.norm(delta, axis=-1))) if np.size(delta) else 0.0
    if dmax <= 0.0:
        return int(max_skip)
    return int(max(0, min(max_skip, math.floor(margin / (2.0 * dmax)))))


def pair_gaps(
    pos: np.ndarray, radius: np.ndarray, i: np.ndarray, j: np.ndarray, box: float, shift: float
) -> tuple[np.ndarray, np.ndarray]:
    """(surface gaps h_ij, unit vectors n_ij from i to j) of pairs (i, j) under Lees-Edwards
    offset ``shift`` (the kernels' nearest-image convention, lees_edwards.pair_vector)."""
    r = pos[j] - pos[i]
    up = r[:, 1] > 0.5 * box
    down = r[:, 1] < -0.5 * box
    r[up, 1] -= box
    r[up, 0] -= shift
    r[down, 1] += box
    r[down, 0] += shift
    r[:, 0] -= box * np.round(r[:, 0] / box)
    r[:, 2] -= box * np.round(r[:, 2] / box)
    dist = np.sqrt(np.sum(r * r, axis=1))
    return dist - radius[i] - radius[j], r / np.maximum(dist, 1e-300)[:, None]


class EnvelopeController:
    """The period-skipping decisions of one run; its whole state checkpoints (:meth:`arrays`).

    The driver calls :meth:`start_period` at the start of every simulated period,
    :meth:`track_sample` after every sample of it and :meth:`end_of_period` at its end, which
    answers SIMULATE (go on), EXTRAPOLATE (jump ``self.pending`` periods with
    :meth:`extrapolated_positions`, after :meth:`take_snapshot`) or REJECT (restore the
    snapshot, period ``self.base``, and simulate from there).
    """

    SCALARS = (
        "pending", "base", "quiet_run", "k_cap", "has_prev", "contact_seen", "prev_period",
        "prev_pattern_known", "wait",
    )  # fmt: skip
    FLOATS = ("kernel_min", "kernel_min_prev")
    COUNTERS = ("n_jumps", "n_extrapolated", "n_rejected")

    def __init__(self, settings: SkipSettings, radius: np.ndarray, box: float, h_inner: float):
        self.settings = settings
        self.radius = np.asarray(radius, dtype=float)
        self.box = float(box)
        self.h_inner = float(h_inner)
        n = self.radius.shape[0]
        self.x_start = np.zeros((n, 3))  # positions at the start of the current period
        self.delta_prev = np.zeros((n, 3))  # increment of the previous simulated period
        self.delta_pred = np.zeros((n, 3))  # increment used by the pending jump
        self.track_i = np.zeros(0, dtype=np.int64)
        self.track_j = np.zeros(0, dtype=np.int64)
        self.track_n = np.zeros((0, 3))  # stroboscopic line of centres of each tracked pair
        self.h_min = np.zeros(0)
        # each tracked pair's smallest gap in the last simulated period (period prev_period),
        # keyed by pair, for the closing of pairs near contact
        self.prev_keys = np.zeros(0, dtype=np.int64)
        self.prev_h_min = np.zeros(0)
        self.prev_period = -1  # -1: no usable previous period
        self.kernel_min = math.inf  # the kernels' smallest gap over the current period
        self.kernel_min_prev = math.inf  # ... and over period prev_period
        # the contact pattern (sorted keys of the tracked pairs in contact) of the last
        # simulated period; known: it accounted for every sphere the kernels saw touch
        self.prev_pattern = np.zeros(0, dtype=np.int64)
        self.prev_pattern_known = 1
        # simulated periods with the same pattern needed before the next jump: settle_periods,
        # doubled by every jump rejected for its error (a state whose map does not follow its
        # envelope, e.g. a frictional doublet, stops paying for a check period per attempt)
        self.wait = settings.settle_periods
        self.energy_start = np.zeros(0)  # the driver's energy integrals at the period start
        self.pending = 0  # periods of the jump awaiting its check (0: none)
        self.base = 0  # the period the pending jump started from
        self.quiet_run = 0  # consecutive contact-free simulated periods
        self.k_cap = settings.max_skip  # growth limit of the next jump
        self.has_prev = 0  # delta_prev holds the previous period's increment
        self.contact_seen = 0  # a contact was counted in the current period
        self.n_jumps = 0
        self.n_extrapolated = 0
        self.n_rejected = 0
        self.snapshot: dict[str, np.ndarray] = {}
        #: the last decision's numbers, for tests and logs
        self.last: dict[str, float] = {}

    # -- per period ------------------------------------------------------------------------
    def start_period(self, pos: np.ndarray, energy: np.ndarray | None = None) -> None:
        """Record the stroboscopic positions (and the driver's energy integrals, carried for
        the jump) and choose the pairs to track over the period."""
        self.x_start[...] = pos
        self.energy_start = np.zeros(0) if energy is None else np.array(energy, copy=True)
        self.contact_seen = 0
        self.kernel_min = math.inf
        r_track = 2.0 * float(self.radius.max()) + self.settings.track_range
        cap = max(64, 60 * pos.shape[0])
        pi = np.zeros(cap, dtype=np.int64)
        pj = np.zeros(cap, dtype=np.int64)
        m = build_pair_list(pos, self.box, 0.0, r_track, pi, pj)
        if m < 0:  # more close pairs than 60 N: a dense cluster; do not skip
            self.contact_seen = 1
            m = 0
        gaps, normal = pair_gaps(pos, self.radius, pi[:m], pj[:m], self.box, 0.0)
        keep = gaps < self.settings.track_range
        self.track_i = pi[:m][keep].copy()
        self.track_j = pj[:m][keep].copy()
        self.track_n = normal[keep].copy()
        self.h_min = gaps[keep].copy()

    def track_sample(
        self, pos: np.ndarray, shift: float, contact: int = 0, min_gap: float = math.inf
    ) -> None:
        """Update each tracked pair's smallest gap with the sample at Lees-Edwards ``shift``.

        ``contact``: the kernels counted a contact since the last sample; ``min_gap``: their
        smallest gap over the steps since the last sample (a_1)."""
        if contact:
            self.contact_seen = 1
        self.kernel_min = min(self.kernel_min, float(min_gap))
        if self.track_i.size:
            gaps, _ = pair_gaps(pos, self.radius, self.track_i, self.track_j, self.box, shift)
            np.minimum(self.h_min, gaps, out=self.h_min)

    def end_of_period(
        self, period: int, pos: np.ndarray, periods_left: int, touched: np.ndarray | None = None
    ) -> str:
        """Decide after simulated period ``period`` (positions ``pos`` at its end), with
        ``periods_left`` periods of the run after it. ``touched``: per sphere, whether the
        kernels saw it in contact at any step of the period (None: not known, and a period with
        a contact then allows no jump)."""
        s = self.settings
        delta = periodic_increment(pos, self.x_start, self.box)
        h_low = float(self.h_min.min()) if self.h_min.size else math.inf
        contact = bool(self.contact_seen) or h_low < 0.0
        in_contact = self.h_min < 0.0
        pattern, known = self._contact_pattern(in_contact, touched, contact)
        near_pairs = (self.h_min < s.contact_guard) & ~in_contact
        # with contacts the kernels' smallest gap is theirs: it says nothing of the near pairs
        kernel_near = 0.0 <= self.kernel_min < s.contact_guard
        h_near = min(
            float(self.h_min[near_pairs].min()) if np.any(near_pairs) else math.inf,
            self.kernel_min if kernel_near else math.inf,
        )
        depth = float(-self.h_min[in_contact].max()) if np.any(in_contact) else math.inf
        # near contact, the jump's position error must also be small against the gap, and in
        # contact against the shallowest contact's depth
        tolerance = min(s.tolerance, s.gap_fraction * h_near, s.gap_fraction * depth)
        history = self._near_history(period, near_pairs, kernel_near)
        depth_change = self._depth_history(period, in_contact)
        same_pattern = bool(
            known
            and self.prev_pattern_known
            and self.prev_period >= 0
            and np.array_equal(pattern, self.prev_pattern)
        )
        self.last = {
            "period": period,
            "h_min": h_low,
            "h_near": h_near,
            "depth": depth,
            "quiet": float(not contact),
            "contacts": float(pattern.size) if known else math.nan,
        }
        curvature = math.inf
        if self.pending:
            k = self.pending
            curvature = float(np.max(np.linalg.norm(delta - self.delta_pred, axis=1))) / (k + 1)
            error = 0.5 * k * (k + 1) * curvature
            self.last |= {"checked_k": k, "error": error}
            # A contact in the check period that the jump's base did not have (or the loss of
            # one it had) may have begun inside the jump: simulate the jumped periods instead,
            # so that brute force finds the change.
            if not same_pattern or error > tolerance:
                self.n_rejected += 1
                if same_pattern:
                    self.wait = min(2 * self.wait, MAX_WAIT)
                self.pending = 0
                self.quiet_run = 0
                self.has_prev = 0
                self.prev_period = -1
                # the next jump no longer than what the observed curvature allows
                self.k_cap = max(s.min_skip, min(k // 2, curvature_skip(curvature, tolerance, k)))
                return REJECT
            self.n_extrapolated += k
            self.pending = 0
            self.wait = s.settle_periods
            self.k_cap = max(s.min_skip, int(s.growth * k))
        elif self.has_prev and same_pattern:
            curvature = float(np.max(np.linalg.norm(delta - self.delta_prev, axis=1)))
        self._remember_gaps(period, pattern, known)
        if contact and not (known and s.through_contacts):
            self.quiet_run = 0
            self.has_prev = 0
            return SIMULATE
        self.quiet_run = self.quiet_run + 1 if same_pattern else 1
        self.delta_prev[...] = delta
        self.has_prev = 1
        if self.quiet_run < max(s.settle_periods, self.wait) or not math.isfinite(curvature):
            return SIMULATE
        closing = -np.einsum("pc,pc->p", delta[self.track_j] - delta[self.track_i], self.track_n)
        limits = {
            "curvature": curvature_skip(curvature, tolerance, s.max_skip),
            "gap": gap_skip(closing, self.h_min, s.gap_fraction, self.h_inner, s.max_skip),
            # near contact the measured change of the smallest gap is the closing that
            # matters; the stroboscopic closing describes the pair at another phase
            "near": near_skip(history, h_near, s.near_fraction, s.max_skip),
            # in contact, neither a release nor a deepening inside the jump
            "depth": near_skip(depth_change, depth, s.near_fraction, s.max_skip),
            "far": far_skip(delta, s.gap_fraction * s.track_range, s.max_skip),
            "growth": self.k_cap,
            # the run's last period is always simulated (it checks the last jump)
            "end": periods_left - 1,
        }
        k = min(limits.values())
        self.last |= {f"limit_{name}": float(v) for name, v in limits.items()}
        self.last["curvature"] = curvature
        if k < s.min_skip:
            return SIMULATE
        self.pending = int(k)
        self.base = int(period)
        self.delta_pred[...] = delta
        self.n_jumps += 1
        return EXTRAPOLATE

    def _contact_pattern(
        self, in_contact: np.ndarray, touched: np.ndarray | None, contact: bool
    ) -> tuple[np.ndarray, bool]:
        """(sorted keys of the tracked pairs in contact at a sample, whether that is the whole
        pattern: no contact at all, or the spheres of those pairs are exactly the spheres the
        kernels saw touch)."""
        keys = np.sort(self._pair_keys()[in_contact])
        if not contact:
            return keys, True
        if touched is None or keys.size == 0:
            return keys, False
        spheres = np.unique(np.concatenate((self.track_i[in_contact], self.track_j[in_contact])))
        return keys, bool(np.array_equal(spheres, np.flatnonzero(touched)))

    def _pair_keys(self) -> np.ndarray:
        n = self.radius.shape[0]
        return np.minimum(self.track_i, self.track_j) * n + np.maximum(self.track_i, self.track_j)

    def _gap_closing(self, period: int, pairs: np.ndarray) -> np.ndarray:
        """Decrease per period, since the last simulated period, of the smallest gap of each
        tracked pair selected by ``pairs`` (a_1; NaN where it was not measured then)."""
        span = period - self.prev_period if self.prev_period >= 0 else 0
        keys = self._pair_keys()[pairs]
        out = np.full(keys.size, math.nan)
        if span > 0 and self.prev_keys.size and keys.size:
            at = np.clip(np.searchsorted(self.prev_keys, keys), 0, self.prev_keys.size - 1)
            found = self.prev_keys[at] == keys
            out[found] = (self.prev_h_min[at[found]] - self.h_min[pairs][found]) / span
        return out

    def _near_history(self, period: int, near_pairs: np.ndarray, kernel_near: bool) -> np.ndarray:
        """Closing per period since the last simulated period (a_1, NaN where not measured) of
        each tracked near pair's smallest gap, then of the kernels' smallest gap (the last
        entry; -inf when that is not near contact, so that it never limits)."""
        span = period - self.prev_period if self.prev_period >= 0 else 0
        out = np.append(self._gap_closing(period, near_pairs), math.nan)
        if not kernel_near:
            out[-1] = -math.inf
        elif span > 0 and math.isfinite(self.kernel_min_prev):
            out[-1] = (self.kernel_min_prev - self.kernel_min) / span
        return out

    def _depth_history(self, period: int, in_contact: np.ndarray) -> np.ndarray:
        """|change| per period since the last simulated period of each contact pair's
        smallest gap (its depth; a_1, NaN where not measured then)."""
        return np.abs(self._gap_closing(period, in_contact))

    def _remember_gaps(self, period: int, pattern: np.ndarray, known: bool) -> None:
        keys = self._pair_keys()
        order = np.argsort(keys, kind="stable")
        self.prev_keys = keys[order]
        self.prev_h_min = self.h_min[order].copy()
        self.prev_period = int(period)
        self.kernel_min_prev = self.kernel_min
        self.prev_pattern = np.array(pattern, dtype=np.int64)
        self.prev_pattern_known = int(known)

    def extrapolated_positions(self, pos: np.ndarray) -> np.ndarray:
        """x + K Delta wrapped into [0, L) (K = the pending jump)."""
        new = pos + self.pending * self.delta_pred
        return new - self.box * np.floor(new / self.box)

    def summary(self) -> dict[str, int]:
        """Counts for the run file: jumps, extrapolated periods, rejected jumps."""
        return {
            "n_jumps": self.n_jumps,
            "n_extrapolated": self.n_extrapolated,
            "n_rejected": self.n_rejected,
        }

    # -- snapshots and checkpoints ---------------------------------------------------------
    def take_snapshot(self, arrays: Mapping[str, np.ndarray]) -> None:
        """Copy the driver's state arrays at the start of a jump (restored on rejection)."""
        self.snapshot = {name: np.array(value, copy=True) for name, value in arrays.items()}

    def arrays(self) -> dict[str, np.ndarray]:
        """The whole controller state as arrays (for a checkpoint)."""
        out = {
            name: getattr(self, name)
            for name in ("x_start", "delta_prev", "delta_pred", "track_i", "track_j")
        }
        out |= {"track_n": self.track_n, "h_min": self.h_min, "energy_start": self.energy_start}
        out |= {"prev_keys": self.prev_keys, "prev_h_min": self.prev_h_min}
        out["prev_pattern"] = self.prev_pattern
        out |= {
            name: np.array(getattr(self, name))
            for name in self.SCALARS + self.FLOATS + self.COUNTERS
        }
        out |= {f"snap_{name}": value for name, value in self.snapshot.items()}
        return out

    def restore(self, arrays: Mapping[str, np.ndarray]) -> None:
        """Inverse of :meth:`arrays`."""
        for name in ("x_start", "delta_prev", "delta_pred"):
            getattr(self, name)[...] = arrays[name]
        self.track_i = np.array(arrays["track_i"], dtype=np.int64)
        self.track_j = np.array(arrays["track_j"], dtype=np.int64)
        self.track_n = np.array(arrays["track_n"], dtype=float).reshape(-1, 3)
        self.h_min = np.array(arrays["h_min"], dtype=float)
        self.energy_start = np.array(arrays["energy_start"], dtype=float)
        # a checkpoint written before the near-contact history resumes without one
        self.prev_keys = np.array(arrays.get("prev_keys", []), dtype=np.int64)
        self.prev_h_min = np.array(arrays.get("prev_h_min", []), dtype=float)
        self.prev_pattern = np.array(arrays.get("prev_pattern", []), dtype=np.int64)
        # a checkpoint written before the contact patterns resumes without one
        resume_defaults = {"prev_period": -1, "prev_pattern_known": 1, "wait": 0}
        for name in self.SCALARS + self.COUNTERS:
            value = arrays[name] if name in arrays else resume_defaults[name]
            setattr(self, name, int(value))
        for name in self.FLOATS:
            setattr(self, name, float(arrays.get(name, math.inf)))
        self.snapshot = {
            key[len("snap_") :]: np.array(value)
            for key, value in arrays.items()
            if key.startswith("snap_")
        }
