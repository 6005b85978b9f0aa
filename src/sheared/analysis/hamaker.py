"""The Hamaker constant from the experimental and simulated onsets of rate dependence (SI).

``Sr = 6 eta0 eps^2 a gamma0 omega / A`` (oscillatory; the paper's definition, with
``tau_s = eta0 gamma0 omega / (2 pi)`` over ``tau_F = A / (12 pi eps^2 a)``). Matching the
experimental onset ``(gamma0 omega)_c`` of the master curve with the simulated ``Sr_c``::

    A = 6 eta0 eps^2 a (gamma0 omega)_c / Sr_c            [J]
    tau_a = 6 eta0 eps^2 a / A                            [s]

Uncertainties propagate to first order in relative terms,
``(se_A / A)^2 = (se_rate / rate)^2 + (se_Src / Src)^2``; fits that give a standard error of
``log10`` (the two-regime fit) convert it by ``se_x / x = ln(10) se_log10x``. The suspension
parameters (``a``, ``eta0``, ``eps^2``) are taken as exact.

Steady shear uses ``tau_s = eta0 gdot``, so ``Sr_SS = 12 pi eta0 eps^2 a gdot / A``
(:func:`shear_rate_number` with ``protocol="steady"``).
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from sheared.analysis._common import AnalysisError, finish, variable
from sheared.analysis.parameters import PAPER_SUSPENSION, Suspension

LN10 = float(np.log(10.0))


def _positive(value: float, name: str) -> float:
    out = float(value)
    if not np.isfinite(out) or out <= 0:
        raise AnalysisError(f"{name} must be positive and finite, got {value!r}")
    return out


def tau_a(hamaker_j: float, suspension: Suspension = PAPER_SUSPENSION) -> float:
    """Attraction time ``tau_a = 6 eta0 eps^2 a / A`` in s, for ``A`` in J."""
    return suspension.viscous_scale_j_s / _positive(hamaker_j, "A")


def shear_rate_number(
    rate_per_s: float | np.ndarray,
    hamaker_j: float,
    *,
    protocol: str = "oscillatory",
    suspension: Suspension = PAPER_SUSPENSION,
) -> float | np.ndarray:
    """``Sr`` for a peak rate ``gamma0 omega`` (oscillatory) or a rate ``gdot`` (steady), 1/s."""
    factor = {"oscillatory": 1.0, "steady": 2.0 * np.pi}.get(protocol)
    if factor is None:
        raise ValueError(f"protocol must be 'oscillatory' or 'steady', got {protocol!r}")
    return factor * np.asarray(rate_per_s) * tau_a(hamaker_j, suspension)


def hamaker_constant(
    onset_rate_per_s: float,
    sr_c: float,
    *,
    onset_rate_se: float = 0.0,
    sr_c_se: float = 0.0,
    suspension: Suspension = PAPER_SUSPENSION,
    sources: object = (),
) -> xr.Dataset:
    """``A = 6 eta0 eps^2 a (gamma0 omega)_c / Sr_c`` with its propagated standard error.

    Parameters
    ----------
    onset_rate_per_s:
        Experimental onset ``(gamma0 omega)_c`` in 1/s.
    sr_c:
        Simulated critical rate (dimensionless).
    onset_rate_se, sr_c_se:
        Their standard errors (same units).
    suspension:
        Particle radius, solvent viscosity and ``eps^2/a^2`` (SI).
    sources:
        Products (or runs) the inputs came from, for the provenance attribute.

    Returns
    -------
    xarray.Dataset
        Scalars ``hamaker_constant`` and ``hamaker_constant_se`` (J), ``tau_a`` and
        ``tau_a_se`` (s), the inputs (``onset_rate`` in 1/s, ``Sr_c``) and the suspension
        parameters (``radius`` m, ``eta0`` Pa s, ``eps2`` m^2, ``viscous_scale`` J s).
    """
    rate = _positive(onset_rate_per_s, "onset rate (gamma0 omega)_c")
    src = _positive(sr_c, "Sr_c")
    if onset_rate_se < 0 or sr_c_se < 0:
        raise AnalysisError("standard errors must be non-negative")
    scale = suspension.viscous_scale_j_s
    A = scale * rate / src
    rel = float(np.hypot(onset_rate_se / rate, sr_c_se / src))
    t_a = scale / A
    out = xr.Dataset(
        {
            "hamaker_constant": variable(A, (), units="J", long_name="Hamaker constant A"),
            "hamaker_constant_se": variable(
                A * rel, (), units="J", long_name="standard error of A (first-order propagation)"
            ),
            "tau_a": variable(t_a, (), units="s", long_name="attraction time 6 eta0 eps^2 a / A"),
            "tau_a_se": variable(t_a * rel, (), units="s", long_name="standard error of tau_a"),
            "onset_rate": variable(
                rate, (), units="1/s", long_name="experimental onset (gamma0 omega)_c"
            ),
            "onset_rate_se": variable(
                float(onset_rate_se), (), units="1/s", long_name="standard error of the onset"
            ),
            "Sr_c": variable(src, (), units="1", long_name="simulated critical rate Sr_c"),
            "Sr_c_se": variable(float(sr_c_se), (), units="1", long_name="standard error of Sr_c"),
            "radius": variable(suspension.radius_m, (), units="m", long_name="particle radius a"),
            "eta0": variable(suspension.eta0_pa_s, (), units="Pa s", long_name="solvent viscosity"),
            "eps2": variable(
                suspension.eps2_m2, (), units="m^2", long_name="van der Waals regularisation eps^2"
            ),
            "viscous_scale": variable(scale, (), units="J s", long_name="6 eta0 eps^2 a"),
        }
    )
    return finish(
        out,
        sources,
        title="Hamaker constant from the onset of rate dependence",
        formula="A = 6 eta0 eps^2 a (gamma0 omega)_c / Sr_c",
        Sr_definition="Sr = 6 eta0 eps^2 a gamma0 omega / A (oscillatory)",
    )


def hamaker_from_fits(
    experiment_fit: xr.Dataset,
    simulation_fit: xr.Dataset,
    *,
    suspension: Suspension = PAPER_SUSPENSION,
) -> xr.Dataset:
    """:func:`hamaker_constant` from two :func:`sheared.analysis.fits.two_regime_fit` results.

    ``experiment_fit`` must have been fitted against ``gamma0 omega`` in 1/s, and
    ``simulation_fit`` against ``Sr``. Their bootstrap ``log10`` errors become relative ones.
    """
    rate = float(experiment_fit["x_c"])
    sr_c = float(simulation_fit["x_c"])
    return hamaker_constant(
        rate,
        sr_c,
        onset_rate_se=rate * LN10 * float(experiment_fit["log10_x_c_se"]),
        sr_c_se=sr_c * LN10 * float(simulation_fit["log10_x_c_se"]),
        suspension=suspension,
        sources=[experiment_fit, simulation_fit],
    )
