"""Analysis of run files: the derived quantities behind the paper's figures and claims.

Every function takes run files (paths or :class:`xarray.Dataset` in the layout of
``docs/run_file.md``) or products of other functions here, and returns xarray objects whose
variables carry ``units`` and ``long_name`` and whose ``source_runs`` attribute lists the run
files (with their ``config_sha256``) they came from. Bad input raises :class:`AnalysisError`
naming the run file and what was missing. Conventions are documented in each module and in
``docs/analysis.md``.
"""

from sheared.analysis._common import AnalysisError, open_run, source_runs
from sheared.analysis.activity import active_flags, active_fraction
from sheared.analysis.clusters import cluster_labels, cluster_snapshot, clusters, size_distribution
from sheared.analysis.diffusion import diffusivity, stroboscopic_displacements
from sheared.analysis.fits import power_law_fit, two_regime_fit
from sheared.analysis.geometry import close_pairs, minimum_image, pair_vectors, unwrap
from sheared.analysis.hamaker import hamaker_constant, hamaker_from_fits, shear_rate_number, tau_a
from sheared.analysis.microstructure_fits import diffusivity_inf, normalised_diffusivity
from sheared.analysis.parameters import (
    PAPER_SR_C,
    PAPER_SUSPENSION,
    PINE_EXPONENT,
    PINE_REFERENCE,
    Suspension,
)
from sheared.analysis.phase_diagram import (
    critical_amplitude_attraction,
    critical_amplitude_collisions,
    omega_tau_a,
    phase_diagram,
)
from sheared.analysis.powerlaw import fit_discrete_power_law
from sheared.analysis.rheology import oscillatory_periods, oscillatory_rheology, steady_rheology
from sheared.analysis.run_analysis import analyse_run
from sheared.analysis.stats import batch_means, mser_truncation
from sheared.analysis.tables import stress_budget

__all__ = [
    "PAPER_SR_C",
    "PAPER_SUSPENSION",
    "PINE_EXPONENT",
    "PINE_REFERENCE",
    "AnalysisError",
    "Suspension",
    "active_flags",
    "active_fraction",
    "analyse_run",
    "batch_means",
    "close_pairs",
    "cluster_labels",
    "cluster_snapshot",
    "clusters",
    "critical_amplitude_attraction",
    "critical_amplitude_collisions",
    "diffusivity",
    "diffusivity_inf",
    "fit_discrete_power_law",
    "hamaker_constant",
    "hamaker_from_fits",
    "minimum_image",
    "mser_truncation",
    "normalised_diffusivity",
    "omega_tau_a",
    "open_run",
    "oscillatory_periods",
    "oscillatory_rheology",
    "pair_vectors",
    "phase_diagram",
    "power_law_fit",
    "shear_rate_number",
    "size_distribution",
    "source_runs",
    "steady_rheology",
    "stress_budget",
    "stroboscopic_displacements",
    "tau_a",
    "two_regime_fit",
    "unwrap",
]
