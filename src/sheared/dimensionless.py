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


def largest_implicit_stokes(radius: float, params: CodeParameters) -> float:
    """The St (= rho in code units) at which :func:`contact_damping_ratio` reaches 1, the
    implicit-inertia scheme's upper bound (zeta scales as St^-1/2)."""
    return params.density * contact_damping_ratio(radius, params, params.density) ** 2
