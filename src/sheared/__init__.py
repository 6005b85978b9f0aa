"""sheared: a reproducible pipeline for sheared adhesive suspensions.

Re-derives the figures and numbers of Ge, Martone, Brandt & Minale, "Irreversibility and rate
dependence in sheared adhesive suspensions", Phys. Rev. Fluids 6, L101301 (2021),
doi:10.1103/PhysRevFluids.6.L101301.
"""

from sheared._version import __version__

__all__ = ["__version__"]
