"""What a reduced sweep costs in statistics: the sampling of this run against a reference
config (the paper-fidelity ``workflow/configs/paper.yaml``), for the report.

The comparison is per sweep point (one phi, gamma0, Sr): the stroboscopic statistics of
Figs. 2 and 4 are means over particles, periods and seeds, so their standard errors scale as
``1 / sqrt(N x periods x seeds)`` when the samples are independent. The factor is an estimate
(correlated periods make it smaller, a longer run that reaches a different state changes the
mean, not only its error), and the report says so.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from sheared.dimensionless import implicit_strain_per_step
from sheared.sweeps import sweep_integrator


@dataclass(frozen=True)
class Sampling:
    """The oscillatory sweep of a workflow config, as the report compares it."""

    n_particles: int
    phi: tuple[float, ...]
    gamma0: tuple[float, ...]
    sr: tuple[float, ...]
    seeds: int
    periods: int
    samples_per_period: int
    n_oscillatory_runs: int
    #: implicit integrator only (NaN for Verlet): the step cap and the CG residual
    dt_max: float = math.nan
    cg_tolerance: float = math.nan

    @property
    def largest_strain_per_step(self) -> float:
        """Largest strain per implicit step at the peak rate over the amplitudes
        (:func:`sheared.dimensionless.implicit_strain_per_step`; the gap budget may cut
        further where pairs are close)."""
        return max(
            implicit_strain_per_step(g, self.samples_per_period, self.dt_max) for g in self.gamma0
        )

    @property
    def particle_periods(self) -> int:
        """Stroboscopic particle displacements per sweep point (N x periods x seeds)."""
        return self.n_particles * self.periods * self.seeds


def sweep_sampling(config: Mapping[str, Any]) -> Sampling:
    """The :class:`Sampling` of a validated workflow config (defaults filled in)."""
    try:
        osc = config["sweeps"]["oscillatory"]
        defaults = config["run_defaults"]
        integrator = sweep_integrator(config, "oscillatory")
        implicit = (
            {
                "dt_max": float(integrator["dt_max"]),
                "cg_tolerance": float(integrator["cg_tolerance"]),
            }
            if integrator["scheme"] in ("implicit", "implicit_inertial")
            else {}
        )
        return Sampling(
            n_particles=int(defaults["N"]),
            phi=tuple(float(v) for v in osc["phi"]),
            gamma0=tuple(float(v) for v in osc["gamma0"]),
            sr=tuple(float(v) for v in osc["Sr"]),
            seeds=len(osc["seeds"]),
            periods=int(osc["periods"]),
            samples_per_period=int(defaults["samples_per_period"]),
            n_oscillatory_runs=len(osc["phi"])
            * len(osc["gamma0"])
            * len(osc["Sr"])
            * len(osc["seeds"]),
            **implicit,
        )
    except KeyError as exc:
        raise ValueError(
            f"workflow config: missing key {exc} (sweeps.oscillatory, run_defaults); pass a "
            "validated config with its defaults filled in"
        ) from exc


def error_factor(this: Sampling, reference: Sampling) -> float:
    """By how much the standard error of a per-point mean shrinks from ``this`` sampling to
    ``reference`` for independent samples: sqrt of the ratio of particle-periods."""
    return math.sqrt(reference.particle_periods / this.particle_periods)


def _values(values: tuple[float, ...]) -> str:
    if len(values) <= 4:
        return ", ".join(f"{v:g}" for v in values)
    return f"{len(values)} values, {min(values):g} to {max(values):g}"


def _percent(value: float) -> str:
    return "n/a (explicit scheme)" if math.isnan(value) else f"{100 * value:.2g}%"


def sampling_rows(this: Sampling, reference: Sampling) -> list[tuple[str, str, str]]:
    """(quantity, this run, reference) rows of the report's sampling table, as plain text."""

    def row(name: str, get) -> tuple[str, str, str]:
        return name, get(this), get(reference)

    return [
        row("spheres N", lambda s: f"{s.n_particles}"),
        row("volume fractions", lambda s: _values(s.phi)),
        row("strain amplitudes", lambda s: _values(s.gamma0)),
        row("Sr", lambda s: _values(s.sr)),
        row("seeds (packings)", lambda s: f"{s.seeds}"),
        row("periods per run", lambda s: f"{s.periods}"),
        row("samples per period", lambda s: f"{s.samples_per_period}"),
        row("largest strain per step", lambda s: _percent(s.largest_strain_per_step)),
        row(
            "CG residual", lambda s: "n/a" if math.isnan(s.cg_tolerance) else f"{s.cg_tolerance:g}"
        ),
        row("oscillatory runs", lambda s: f"{s.n_oscillatory_runs}"),
        row("particle-periods per point", lambda s: f"{s.particle_periods:,}"),
    ]
