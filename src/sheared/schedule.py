"""The sampling schedule of a run: sampling instants, stroboscopic frames and fixed steps.

All instants are exact multiples of one sampling interval. The steps inside an interval are
cut by :func:`sheared.steps.equal_steps`, the one step-schedule rule of the package
(the Verlet scheme's fixed step here, the implicit scheme's adaptive steps in its kernel).
The run file records the schedule (``samples_per_period``, ``sampling_interval``,
``steps_per_sample``), so that the analysis reads it rather than re-inferring it; periods that
period skipping (:mod:`sheared.envelope`) extrapolates instead of simulating are recorded per
period (``period_extrapolated``).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from sheared.dimensionless import OSCILLATORY, CodeParameters
from sheared.steps import RECALL_STEPS_PER_SAMPLE, equal_steps


class Schedule:
    """Sampling instants and stroboscopic frames of a run (all exact multiples of an interval)."""

    def __init__(self, config: Mapping[str, Any], params: CodeParameters):
        if params.protocol == OSCILLATORY:
            self.per_frame = config["sampling"]["per_period"]
            self.samples_per_period = self.per_frame
            self.interval = params.period / self.per_frame
            self.n_samples = config["length"]["periods"] * self.per_frame
            self.n_periods = config["length"]["periods"]
        else:
            per_strain = config["sampling"]["per_strain"]
            self.samples_per_period = 0  # no period
            self.interval = 1.0 / per_strain
            self.n_samples = max(1, round(config["length"]["strain"] * per_strain))
            self.per_frame = max(1, round(config["record"]["frame_strain"] * per_strain))
            self.n_periods = 0  # no period
        self.scheme = config["integrator"]["scheme"]
        if self.scheme == "verlet":
            self.steps_per_sample = equal_steps(self.interval, params.dt_max)
            self.dt = self.interval / self.steps_per_sample
        else:
            self.steps_per_sample = 0  # adaptive
            self.dt = min(config["integrator"]["dt_max"], self.interval)
        self.n_frames = self.n_samples // self.per_frame + 1
        # the trapezoidal stepper's period recall (kernels/implicit.py): one slot per step
        # of a period that it keeps
        integrator = config["integrator"]
        recall = (
            params.protocol == OSCILLATORY
            and self.scheme == "implicit"
            and integrator["stepper"] == "trapezoidal"
            and integrator["recall_period"]
        )
        self.recall_slots = self.samples_per_period * RECALL_STEPS_PER_SAMPLE if recall else 0

    def recall_slot(self, k: int) -> int:
        """The period-recall slot of the first step after sample k (-1: no recall)."""
        if self.recall_slots == 0:
            return -1
        return (k % self.samples_per_period) * RECALL_STEPS_PER_SAMPLE

    def time(self, k: int) -> float:
        """Time of sample k (sample 0 is the initial instant)."""
        return k * self.interval
