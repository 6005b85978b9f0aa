"""The phase-diagram product (``sheared phase-diagram``, fits/phase_diagram.nc; Fig. 5).

:func:`sheared.analysis.phase_diagram.phase_diagram` on grids, with the Sr_c and A of the
Hamaker product, plus the paper's reference numbers and the reversible-window volume.
"""

from __future__ import annotations

import json

import numpy as np
import xarray as xr

from sheared.analysis._common import finish
from sheared.analysis._products import scalar
from sheared.analysis.hamaker import tau_a
from sheared.analysis.parameters import PAPER_SUSPENSION, Suspension
from sheared.analysis.phase_diagram import critical_amplitude_collisions, phase_diagram

#: Conditions of the paper's phase-diagram numbers: a 40 % suspension at 5 rad/s.
REFERENCE_OMEGA_RAD_S = 5.0
REFERENCE_PHI = 0.40
#: Default grids of the phase diagram (Fig. 5): phi, omega tau_a (log), gamma0 (log).
PHI_GRID = (0.05, 0.55, 51)
OMEGA_TAU_A_GRID = (1e-1, 1e5, 121)
GAMMA0_GRID = (1e-3, 1e2, 101)


def _grid(spec: tuple[float, float, int], log: bool) -> np.ndarray:
    lo, hi, n = spec
    return np.logspace(np.log10(lo), np.log10(hi), int(n)) if log else np.linspace(lo, hi, int(n))


def phase_diagram_product(
    hamaker: xr.Dataset,
    *,
    phi: tuple[float, float, int] = PHI_GRID,
    omega_tau_a: tuple[float, float, int] = OMEGA_TAU_A_GRID,
    gamma0: tuple[float, float, int] = GAMMA0_GRID,
    omega_reference: float = REFERENCE_OMEGA_RAD_S,
    phi_reference: float = REFERENCE_PHI,
    suspension: Suspension = PAPER_SUSPENSION,
) -> xr.Dataset:
    """:func:`sheared.analysis.phase_diagram.phase_diagram` on grids (``(min, max, n)``; phi
    linear, omega tau_a and gamma0 logarithmic) with the Sr_c of ``hamaker``, plus the
    paper's reference numbers and the reversible-window volume.

    Extra variables: ``omega_tau_a_reference`` (omega tau_a at ``omega_reference`` rad/s, from
    the fitted A), ``gamma0_omega_c_reference`` with its standard error (Sr_c cancels:
    ``gamma0_omega^c = Sr_c / (omega tau_a) = (gamma0 omega)_c / omega``, so only the onset's
    error enters), ``gamma0_phi_c_reference`` (at ``phi_reference``), ``window_volume``
    (``int int window dphi dlog10(omega tau_a)`` over the grid).
    """
    sr_c = float(hamaker["Sr_c"])
    sr_c_se = float(hamaker["Sr_c_se"])
    g_phi, g_w, g_0 = _grid(phi, False), _grid(omega_tau_a, True), _grid(gamma0, True)
    pd = phase_diagram(
        g_phi, g_w, g_0, sr_c=sr_c, sr_c_se=sr_c_se if sr_c_se > 0 else None, sources=[hamaker]
    )
    a = float(hamaker["hamaker_constant"])
    if np.isfinite(a) and a > 0:
        w_ref = omega_reference * tau_a(a, suspension)
        g_ref = sr_c / w_ref
        rel = float(hamaker["onset_rate_se"]) / float(hamaker["onset_rate"])
        g_ref_se = g_ref * rel
        ref_note = ""
    else:
        w_ref = g_ref = g_ref_se = np.nan
        ref_note = "no Hamaker constant (experimental onset not fitted)"
    window = pd["window"].values
    log_w = np.log10(g_w)
    volume = (
        float(np.trapezoid(np.trapezoid(window, log_w, axis=1), g_phi))
        if g_phi.size > 1 and log_w.size > 1
        else np.nan
    )
    pd["omega_tau_a_reference"] = scalar(
        w_ref, "1", f"omega tau_a at omega = {omega_reference:g} rad/s"
    )
    pd["gamma0_omega_c_reference"] = scalar(
        g_ref, "1", f"gamma0_omega^c at omega = {omega_reference:g} rad/s"
    )
    pd["gamma0_omega_c_reference_se"] = scalar(
        g_ref_se, "1", "standard error (the experimental onset's; Sr_c cancels)"
    )
    pd["gamma0_phi_c_reference"] = scalar(
        float(critical_amplitude_collisions(phi_reference).values[0]),
        "1",
        f"gamma0_phi^c at phi = {phi_reference:g}",
    )
    pd["window_volume"] = scalar(
        volume, "1", "volume of the reversible states: int int window dphi dlog10(omega tau_a)"
    )
    pd["hamaker_constant"] = scalar(a, "J", "Hamaker constant A used for the reference point")
    return finish(
        pd,
        hamaker,
        title="irreversibility phase diagram (Fig. 5)",
        omega_reference=float(omega_reference),
        phi_reference=float(phi_reference),
        reference_note=ref_note or None,
        Sr_c_origin=str(hamaker.attrs.get("Sr_c_origin", "")),
        grids=json.dumps(
            {"phi": list(phi), "omega_tau_a": list(omega_tau_a), "gamma0": list(gamma0)}
        ),
    )
