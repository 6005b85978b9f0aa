"""The paper's physical parameters, in SI units, in one place.

Functions that need them take them as arguments with these values as documented defaults;
no number below is typed into a formula anywhere else.

Sources: the seed paper (Ge, Martone, Brandt & Minale, PRF 6, L101301, 2021; ``docs/claims.md``
says where in it each value is given):
hollow glass beads of mean diameter 15.4 um (``a = 7.7 um``) in polyisobutene of viscosity
``eta0 = 15.8 Pa s`` (21.2 C); van der Waals regularisation ``eps^2 = 1e-5 a^2``;
``Sr_c ~ 100``; Pine et al. (2005) critical amplitude ``C phi^-1.93`` (the paper corrects the
printed sign of the exponent) with ``0.82`` at ``phi = 0.40``.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Suspension:
    """Particle radius, solvent viscosity and attraction regularisation of a suspension (SI).

    Attributes
    ----------
    radius_m:
        Particle radius ``a`` in m.
    eta0_pa_s:
        Solvent viscosity ``eta0`` in Pa s.
    eps2_over_a2:
        ``eps^2 / a^2`` of the regularised van der Waals force ``A abar / (12 (h^2 + eps^2))``.
    """

    radius_m: float = 7.7e-6
    eta0_pa_s: float = 15.8
    eps2_over_a2: float = 1e-5

    @property
    def eps2_m2(self) -> float:
        """``eps^2`` in m^2."""
        return self.eps2_over_a2 * self.radius_m**2

    @property
    def viscous_scale_j_s(self) -> float:
        """``6 eta0 eps^2 a`` in J s (= ``tau_a A``; 4.33e-19 J s for the paper's values)."""
        return 6.0 * self.eta0_pa_s * self.eps2_m2 * self.radius_m


#: The experimental suspension of the paper.
PAPER_SUSPENSION = Suspension()
#: The paper's critical rate (onset of rate dependence and of irreversibility).
PAPER_SR_C = 100.0
#: Exponent of the collision-driven critical amplitude gamma0_phi^c = C phi^-exponent.
PINE_EXPONENT = 1.93
#: (phi, gamma0_phi^c) fixing C: 0.82 at phi = 0.40.
PINE_REFERENCE = (0.40, 0.82)
