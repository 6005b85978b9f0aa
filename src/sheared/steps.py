"""The equal-step rule of every step schedule in the package (a leaf module, plain Python).

The Verlet scheme's fixed step (schedule.py), the implicit kernel's steps inside a sampling
interval (kernels/implicit.py, compiled from this same function by kernels/protocol.py) and the
report's strain per step (dimensionless.implicit_strain_per_step) all cut a span this way.
"""

from __future__ import annotations

import math

#: Steps of a sampling interval that the trapezoidal stepper's period recall keeps
#: (kernels/implicit.py; the creep-free ladder takes one step per interval). Its slots are
#: numbered by the interval within the period times this, plus the step within the interval.
RECALL_STEPS_PER_SAMPLE = 2


def equal_steps(span: float, dt_target: float) -> int:
    """Fewest equal steps of at most ``dt_target`` that cover ``span`` (at least one).

    The relative slack 1e-12 keeps a span that is a whole multiple of ``dt_target`` up to
    rounding at that multiple.
    """
    return max(1, math.ceil(span / dt_target * (1.0 - 1e-12)))
