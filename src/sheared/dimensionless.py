"""From the dimensionless groups of a run config to code units.

Code units: a_1 = 1 (small-sphere radius), mu = 1 (solvent viscosity) and time in 1/gdot_ref,
with gdot_ref = gamma0*omega (peak rate) in oscillatory shear and gdot in steady shear. So
gdot_ref = 1, forces are in mu a_1^2 gdot_ref and stresses in mu gdot_ref.

Sr conventions (the paper's Sr = tau_s / tau_F, tau_F = F_max / (pi a^2),
F_max = A a / (12 eps^2)):

* oscillatory: tau_s = mu gamma0 omega / (2 pi) gives Sr = 6 mu eps^2 a gamma0 omega / A,
  hence A = 6 eps^2 / Sr in code units;
* steady: tau_s = mu gdot gives Sr = 12 pi mu eps^2 a gdot / A, hence A = 12 pi eps^2 / Sr.

How Sr is varied: through A at a fixed gdot_ref. In the overdamped limit the dynamics depend
on Sr, gamma0, phi, the size ratio, mu_c and the stiffness k_n / (6 pi mu a_1 gdot_ref). Changing
omega instead would also change the dimensionless stiffness (and St for the inertial scheme), so
a sweep over omega at fixed k_n mixes two effects. Changing A moves Sr alone. The paper
"adjusted the non-dimensional time scale"; with the stiffness held fixed the two are equivalent.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from sheared.steps import equal_steps

OSCILLATORY = "oscillatory"
STEADY = "steady"

SR_DEFINITIONS = {
    OSCILLATORY: "Sr = 6 mu eps^2 a_1 gamma0 omega / A",
    STEADY: "Sr = 12 pi mu eps^2 a_1 gdot / A",
}


def implicit_strain_per_step(gamma0: float, samples_per_period: int, dt_max: float) -> float:
    """Strain per step of the implicit integrator at the peak rate, in oscillation, where no
    close pair shortens it: a sampling interval spans 2 pi gamma0 / samples of strain (time
    unit 1/(gamma0 omega), so a period is 2 pi gamma0), and the schedule cuts it into the
    fewest equal steps of at most ``dt_max`` (:func:`sheared.steps.equal_steps`, as the
    implicit kernel does)."""
    interval = 2.0 * math.pi * gamma0 / samples_per_period
    return interval / equal_steps(interval, dt_max)


#: How a config spells Sr = infinity (no attraction); run ids use the same text.
SR_INF_TEXT = "inf"


def sr_value(raw: float | str) -> float:
    """Sr as a float from its config form, a positive number or "inf" (math.inf). Past the
    config every layer uses this float: the kernels' parameters and the run file."""
    return math.inf if raw == SR_INF_TEXT else float(raw)


def hamaker_from_sr(sr: float | str, protocol: str, eps2: float) -> float:
    """Hamaker constant A in code units (mu a_1^3 gdot_ref) for the given Sr; 0 for Sr = inf."""
    sr = sr_value(sr)
    if math.isinf(sr):
        return 0.0
    if sr <= 0:
        raise ValueError(f"Sr must be positive, got {sr}")
    if protocol == OSCILLATORY:
        return 6.0 * eps2 / sr
    if protocol == STEADY:
        return 12.0 * math.pi * eps2 / sr
    raise ValueError(f"unknown protocol {protocol!r}")


def sr_from_hamaker(hamaker: float, protocol: str, eps2: float) -> float:
    """Inverse of :func:`hamaker_from_sr` (inf for A = 0)."""
    if hamaker == 0:
        return math.inf
    factor = 6.0 if protocol == OSCILLATORY else 12.0 * math.pi
    return factor * eps2 / hamaker


@dataclass(frozen=True)
class CodeParameters:
    """Everything the kernels need, in code units (a_1 = mu = gdot_ref = 1)."""

    protocol: str
    Sr: float  #: the rate parameter of the config (math.inf: no attraction)
    gamma0: float  #: strain amplitude (oscillatory), else 0
    omega: float  #: angular frequency, = 1/gamma0 (oscillatory), else 0
    rate: float  #: steady shear rate (= 1), or 0 in oscillation
    period: float  #: oscillation period 2 pi / omega, or 0
    hamaker: float  #: A (mu a_1^3 gdot_ref)
    k_n: float  #: normal stiffness (mu a_1 gdot_ref)
    k_t: float  #: tangential stiffness
    mu_c: float
    h_inner: float
    h_outer: float
    eps2: float
    density: float  #: rho = St (mu / (gdot_ref a_1^2))
    dt_max: float

    def as_dict(self) -> dict[str, Any]:
        """Plain dict (for attributes)."""
        return asdict(self)


def code_parameters(run: Mapping[str, Any]) -> CodeParameters:
    """Map a validated run config (see ``schemas/run.schema.yaml``) to code units."""
    protocol = run["protocol"]
    k_n = run["stiffness"] * 6.0 * math.pi
    if protocol == OSCILLATORY:
        gamma0 = float(run["gamma0"])
        omega = 1.0 / gamma0
        rate = 0.0
        period = 2.0 * math.pi / omega
    else:
        gamma0, omega, rate, period = 0.0, 0.0, 1.0, 0.0
    return CodeParameters(
        protocol=protocol,
        Sr=sr_value(run["Sr"]),
        gamma0=gamma0,
        omega=omega,
        rate=rate,
        period=period,
        hamaker=hamaker_from_sr(run["Sr"], protocol, run["eps2"]),
        k_n=k_n,
        k_t=run["kt_over_kn"] * k_n,
        mu_c=float(run["mu_c"]),
        h_inner=float(run["h_inner"]),
        h_outer=float(run["h_outer"]),
        eps2=float(run["eps2"]),
        density=float(run["integrator"]["St"]),
        dt_max=float(run["integrator"]["dt"]),
    )


def contact_damping_ratio(radius: float, params: CodeParameters, density: float) -> float:
    """Damping ratio of the squeeze mode of two touching spheres of ``radius`` (a_1): the
    relative coordinate obeys m_red h'' = -(X_A(h_inner) + 3 pi a) h' - k_n (-h), so
    zeta = (X_A(h_inner) + 3 pi a) / (2 sqrt(m_red k_n)), m_red = rho (4/3) pi a^3 / 2.
    Above 1 a pressed contact relaxes without bouncing; the implicit-inertia scheme's
    backward-Euler velocities reproduce such motion at steps far longer than its time scales
    and would damp a bounce that the physics has (docs/integrators.md)."""
    from sheared.kernels.resistance import pair_resistances

    x_a = pair_resistances(radius, radius, params.h_inner, params.h_inner)[0]
    m_red = density * 4.0 / 3.0 * math.pi * radius**3 / 2.0
    return (x_a + 3.0 * math.pi * radius) / (2.0 * math.sqrt(m_red * params.k_n))


def _squeeze_mode(
    radius: float, params: CodeParameters, gap: float, lubrication: bool = True
) -> tuple[float, float]:
    """(reduced mass, damping) of the squeeze mode of two spheres of ``radius`` at ``gap``
    (resistance saturated below h_inner, none beyond h_outer or without ``lubrication``), in
    code units."""
    from sheared.kernels.resistance import pair_resistances

    x_a = 0.0
    if lubrication and gap < params.h_outer:
        x_a = pair_resistances(radius, radius, max(gap, params.h_inner), params.h_inner)[0]
    m_red = params.density * 4.0 / 3.0 * math.pi * radius**3 / 2.0
    return m_red, x_a + 3.0 * math.pi * radius


def _spring_map_stable(dt: float, m_red: float, damping: float, stiffness: float) -> bool:
    """Whether one step of the modified velocity-Verlet scheme (kernels/verlet.py) on the
    linear mode m_red x'' = -damping x' - stiffness x has spectral radius <= 1."""
    step = np.empty((2, 2))
    for col, (x, v) in enumerate(((1.0, 0.0), (0.0, 1.0))):
        a = (-damping * v - stiffness * x) / m_red
        x1 = x + dt * v + 0.5 * dt * dt * a
        a1 = (-damping * (v + 0.5 * dt * a) - stiffness * x1) / m_red
        step[:, col] = (x1, v + 0.5 * dt * (a + a1))
    return float(np.max(np.abs(np.linalg.eigvals(step)))) <= 1.0 + 1e-12


def _largest_spring_step(m_red: float, damping: float, stiffness: float) -> float:
    low = 1e-3 * min(m_red / damping, math.sqrt(m_red / stiffness))
    high = 2.0 * low
    while _spring_map_stable(high, m_red, damping, stiffness):
        low, high = high, 2.0 * high
    for _ in range(60):
        mid = 0.5 * (low + high)
        low, high = (
            (mid, high) if _spring_map_stable(mid, m_red, damping, stiffness) else (low, mid)
        )
    return low


def squeeze_relaxation_time(
    radius: float, params: CodeParameters, lubrication: bool = True
) -> float:
    """The fastest inertial time of two spheres of ``radius`` (a_1) at the closest lubricated
    gap: m_red / (X_A(h_inner) + 3 pi a), in 1/gdot_ref. The relative velocity of such a pair,
    started off the slow manifold (the affine start of a run), relaxes within it; the
    implicit-inertia scheme's first step (kernels/inertia.STEP_GROWTH)."""
    m_red, damping = _squeeze_mode(radius, params, params.h_inner, lubrication)
    return m_red / damping


def largest_verlet_step(
    radius: float, params: CodeParameters, lubrication: bool = True, contact: bool = True
) -> float:
    """The largest Verlet dt (1/gdot_ref) that two spheres of ``radius`` (a_1) closing to
    contact tolerate. Two limits:

    * lubrication: the velocity every force is evaluated at, v + dt/2 a (kernels/verlet.py),
      must not reverse the squeeze velocity, dt <= 2 m_red / (X_A(h) + 3 pi a) at every gap,
      the smallest at h_inner. Beyond it a pair pulled together stalls and backs away at the
      gap where the bound is crossed (measured on an attracting pair: the stall sits where
      dt X_A / (2 m_red) = 1.03-1.07 at two dt), although the linearised map is still stable
      there;
    * contact: the linearised step of the touching squeeze mode (spring k_n, damping
      X_A(h_inner) + 3 pi a) has spectral radius <= 1.
    """
    m_red, damping = _squeeze_mode(radius, params, params.h_inner, lubrication)
    if not contact:
        return 2.0 * m_red / damping
    return min(2.0 * m_red / damping, _largest_spring_step(m_red, damping, params.k_n))


def verlet_unstable_gap(
    radius: float,
    params: CodeParameters,
    dt: float,
    lubrication: bool = True,
    contact: bool = True,
) -> float:
    """The surface gap (a_1) below which Verlet's step ``dt`` breaks a limit of
    :func:`largest_verlet_step` for two spheres of ``radius``: -inf when it holds at every gap
    and in contact, 0 when only the contact limit fails, h_outer when even the free drag
    breaks it. The Verlet run stops with a clear error when a pair comes closer.
    ``lubrication`` / ``contact``: whether those interactions are on."""

    def holds(gap: float) -> bool:
        m_red, damping = _squeeze_mode(radius, params, gap, lubrication)
        return dt * damping <= 2.0 * m_red

    if holds(params.h_inner):
        if not contact:
            return -math.inf
        m_red, damping = _squeeze_mode(radius, params, params.h_inner, lubrication)
        return -math.inf if _spring_map_stable(dt, m_red, damping, params.k_n) else 0.0
    if not holds(params.h_outer):
        return params.h_outer
    low, high = params.h_inner, params.h_outer  # broken at low, holds at high
    for _ in range(60):
        mid = 0.5 * (low + high)
        low, high = (low, mid) if holds(mid) else (mid, high)
    return high


def largest_implicit_stokes(radius: float, params: CodeParameters) -> float:
    """The St (= rho in code units) at which :func:`contact_damping_ratio` reaches 1, the
    implicit-inertia scheme's upper bound (zeta scales as St^-1/2)."""
    return params.density * contact_damping_ratio(radius, params, params.density) ** 2
