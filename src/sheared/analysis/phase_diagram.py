"""The irreversibility phase diagram of Fig. 5 (docs/claims.md, definitions).

* Collision threshold (Pine et al. 2005, exponent sign corrected by the paper):
  ``gamma0_phi^c = C phi^-1.93`` with ``C`` fixed by ``gamma0_phi^c(0.40) = 0.82``.
* Attraction threshold: ``gamma0_omega^c = Sr_c / (omega tau_a)``, independent of ``phi``
  (``omega tau_a`` is the normalised frequency, ``tau_a = 6 eta0 eps^2 a / A``, so
  ``Sr = gamma0 omega tau_a``).
* Classification of a point ``(phi, omega tau_a, gamma0)``:

  - ``2`` collision-irreversible when ``gamma0 > gamma0_phi^c`` (collisions act faster, so
    they dominate even where ``gamma0 < gamma0_omega^c`` too);
  - ``1`` attraction-irreversible when ``gamma0 < gamma0_omega^c`` (i.e. ``Sr < Sr_c``) and
    ``gamma0 <= gamma0_phi^c``;
  - ``0`` reversible otherwise, ``gamma0_omega^c <= gamma0 <= gamma0_phi^c``.

* Reversible window ``(gamma0_phi^c - gamma0_omega^c)^+`` over ``(phi, omega tau_a)``.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from sheared.analysis._common import AnalysisError, coordinate, finish, variable
from sheared.analysis.hamaker import tau_a
from sheared.analysis.parameters import (
    PAPER_SR_C,
    PAPER_SUSPENSION,
    PINE_EXPONENT,
    PINE_REFERENCE,
    Suspension,
)

REVERSIBLE, ATTRACTION_IRREVERSIBLE, COLLISION_IRREVERSIBLE = 0, 1, 2
REGIME_MEANINGS = "reversible attraction_irreversible collision_irreversible"


def _grid(values: np.ndarray | list[float] | float, name: str) -> np.ndarray:
    out = np.atleast_1d(np.asarray(values, dtype=float))
    if out.ndim != 1 or out.size == 0:
        raise AnalysisError(f"{name}: expected a non-empty 1-D grid")
    if np.any(~np.isfinite(out)) or np.any(out <= 0):
        raise AnalysisError(f"{name}: grid values must be positive and finite")
    return out


def critical_amplitude_collisions(
    phi: np.ndarray | list[float] | float,
    *,
    exponent: float = PINE_EXPONENT,
    reference: tuple[float, float] = PINE_REFERENCE,
) -> xr.DataArray:
    """``gamma0_phi^c = C phi^-exponent`` with ``C`` such that it equals ``reference[1]`` at
    ``phi = reference[0]``. Dimension ``phi``."""
    phis = _grid(phi, "phi")
    phi_ref, gamma_ref = reference
    c = gamma_ref * phi_ref**exponent
    return variable(
        c * phis**-exponent,
        "phi",
        units="1",
        long_name=f"collision critical amplitude C phi^-{exponent}",
        coords={"phi": coordinate(phis, "phi", units="1", long_name="volume fraction")},
        C=float(c),
    )


def critical_amplitude_attraction(
    omega_tau_a: np.ndarray | list[float] | float, *, sr_c: float = PAPER_SR_C
) -> xr.DataArray:
    """``gamma0_omega^c = Sr_c / (omega tau_a)``. Dimension ``omega_tau_a``."""
    w = _grid(omega_tau_a, "omega_tau_a")
    if not sr_c > 0:
        raise AnalysisError(f"Sr_c must be positive, got {sr_c}")
    return variable(
        sr_c / w,
        "omega_tau_a",
        units="1",
        long_name="attraction critical amplitude Sr_c / (omega tau_a)",
        coords={
            "omega_tau_a": coordinate(
                w, "omega_tau_a", units="1", long_name="normalised frequency omega tau_a"
            )
        },
    )


def omega_tau_a(
    omega_rad_s: float | np.ndarray,
    hamaker_j: float,
    suspension: Suspension = PAPER_SUSPENSION,
) -> float | np.ndarray:
    """Normalised frequency ``omega tau_a`` for ``omega`` in rad/s and ``A`` in J."""
    return np.asarray(omega_rad_s, dtype=float) * tau_a(hamaker_j, suspension)


def phase_diagram(
    phi: np.ndarray | list[float],
    omega_tau_a: np.ndarray | list[float],
    gamma0: np.ndarray | list[float],
    *,
    sr_c: float = PAPER_SR_C,
    sr_c_se: float | None = None,
    exponent: float = PINE_EXPONENT,
    reference: tuple[float, float] = PINE_REFERENCE,
    sources: object = (),
) -> xr.Dataset:
    """Critical amplitudes, regime of every grid point and the reversible window (Fig. 5).

    Returns
    -------
    xarray.Dataset
        Coordinates ``phi``, ``omega_tau_a``, ``gamma0``; ``gamma0_phi_c`` (phi),
        ``gamma0_omega_c`` (omega_tau_a) [and ``gamma0_omega_c_se`` if ``sr_c_se``],
        ``Sr`` (omega_tau_a, gamma0), ``regime`` (phi, omega_tau_a, gamma0; int8 with
        ``flag_values``/``flag_meanings``), ``window`` and ``has_reversible_window``
        (phi, omega_tau_a).
    """
    g_phi = critical_amplitude_collisions(phi, exponent=exponent, reference=reference)
    g_om = critical_amplitude_attraction(omega_tau_a, sr_c=sr_c)
    g0 = _grid(gamma0, "gamma0")
    gamma0_coord = coordinate(g0, "gamma0", units="1", long_name="strain amplitude gamma0")
    gp = g_phi.values[:, None, None]
    go = g_om.values[None, :, None]
    gg = g0[None, None, :]
    regime = np.full(np.broadcast_shapes(gp.shape, go.shape, gg.shape), REVERSIBLE, np.int8)
    regime[np.broadcast_to(gg < go, regime.shape)] = ATTRACTION_IRREVERSIBLE
    regime[np.broadcast_to(gg > gp, regime.shape)] = COLLISION_IRREVERSIBLE
    window = np.maximum(g_phi.values[:, None] - g_om.values[None, :], 0.0)
    coords = {
        "phi": g_phi["phi"],
        "omega_tau_a": g_om["omega_tau_a"],
        "gamma0": gamma0_coord,
    }
    data = {
        "gamma0_phi_c": g_phi,
        "gamma0_omega_c": g_om,
        "Sr": variable(
            g_om["omega_tau_a"].values[:, None] * g0[None, :],
            ("omega_tau_a", "gamma0"),
            units="1",
            long_name="Sr = gamma0 omega tau_a",
        ),
        "regime": variable(
            regime,
            ("phi", "omega_tau_a", "gamma0"),
            units="1",
            long_name="irreversibility regime",
            flag_values=np.array([0, 1, 2], dtype=np.int8),
            flag_meanings=REGIME_MEANINGS,
        ),
        "window": variable(
            window,
            ("phi", "omega_tau_a"),
            units="1",
            long_name="reversible window (gamma0_phi^c - gamma0_omega^c)^+",
        ),
        "has_reversible_window": variable(
            (window > 0).astype(np.int8),
            ("phi", "omega_tau_a"),
            units="1",
            long_name="1 where a reversible absorbing state exists for some gamma0",
        ),
    }
    if sr_c_se is not None:
        data["gamma0_omega_c_se"] = variable(
            g_om.values * sr_c_se / sr_c,
            "omega_tau_a",
            units="1",
            long_name="standard error of gamma0_omega^c from that of Sr_c",
        )
    out = xr.Dataset(data, coords=coords)
    return finish(
        out,
        sources,
        title="irreversibility phase diagram",
        Sr_c=float(sr_c),
        collision_law=f"gamma0_phi^c = C phi^-{exponent}, C = {g_phi.attrs['C']:.6g}",
        regime_rule=(
            "collision if gamma0 > gamma0_phi^c; else attraction if gamma0 < gamma0_omega^c; "
            "else reversible"
        ),
    )
