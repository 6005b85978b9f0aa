"""The rheometric identities, checked row by row on a parsed export.

On load, the rheometric identities (|G*| = sqrt(G'^2 + G''^2), eta* = |G*|/omega,
eta' = G''/omega, eta'' = G'/omega, strain rate = gamma0 omega, tan(delta) = G''/G',
stress amplitude = |G*| gamma0, viscosity = stress/shear rate) are checked row by row; a
violation beyond ``rtol`` issues an :class:`~sheared.experiments.errors.IdentityWarning` naming
the file and the rows.

"""

from __future__ import annotations

import warnings

import numpy as np

from sheared.experiments import DEFAULT_RTOL
from sheared.experiments.errors import IdentityWarning
from sheared.experiments.export_model import Export, Step


def angular_frequency(step: Step) -> np.ndarray | None:
    """omega in rad/s: the angular-frequency column, else 2 pi times the frequency column."""
    omega = step.values("angular_frequency")
    if omega is None:
        freq = step.values("frequency")
        omega = None if freq is None else 2.0 * np.pi * freq
    return omega


def identity_residuals(step: Step) -> list[tuple[str, str, np.ndarray, np.ndarray]]:
    """The identities checkable on ``step``: (label, checked variable, stored, expected)."""
    gp, gpp = step.values("storage_modulus"), step.values("loss_modulus")
    gstar = step.values("complex_modulus")
    omega = angular_frequency(step)
    gamma0 = step.values("strain_amplitude")
    found: list[tuple[str, str, np.ndarray, np.ndarray]] = []

    def add(label: str, variable: str, expected: np.ndarray | None) -> None:
        stored = step.values(variable)
        if stored is not None and expected is not None:
            found.append((label, variable, stored, expected))

    have_moduli = gp is not None and gpp is not None
    if have_moduli:
        add("|G*| = sqrt(G'^2 + G''^2)", "complex_modulus", np.hypot(gp, gpp))
    magnitude = gstar if gstar is not None else (np.hypot(gp, gpp) if have_moduli else None)
    with np.errstate(divide="ignore", invalid="ignore"):
        if omega is not None:
            if magnitude is not None:
                add("eta* = |G*|/omega", "complex_viscosity", magnitude / omega)
            if gpp is not None:
                add("eta' = G''/omega", "dynamic_viscosity", gpp / omega)
            if gp is not None:
                add("eta'' = G'/omega", "out_of_phase_viscosity", gp / omega)
            if gamma0 is not None:
                add("strain rate = gamma0 omega", "strain_rate_amplitude", gamma0 * omega)
        if have_moduli:
            add("tan(delta) = G''/G'", "tan_delta", gpp / gp)
        if magnitude is not None and gamma0 is not None:
            add("stress amplitude = |G*| gamma0", "stress_amplitude", magnitude * gamma0)
        stress, rate = step.values("shear_stress"), step.values("shear_rate")
        if stress is not None and rate is not None:
            add("viscosity = stress/shear rate", "viscosity", stress / rate)
    return found


def check_export_identities(
    export: Export, *, rtol: float = DEFAULT_RTOL, display_name: str | None = None
) -> int:
    """Warn (IdentityWarning) about rows violating an identity; return the number of warnings.

    A row violates an identity when ``|stored - expected| > rtol * max(|stored|, |expected|)``;
    rows where either side is missing or not finite are not checked.
    """
    where = display_name or str(export.path)
    issued = 0
    for step in export.steps:
        for label, variable, stored, expected in identity_residuals(step):
            ok = np.isfinite(stored) & np.isfinite(expected)
            scale = np.maximum(np.abs(stored), np.abs(expected))
            bad = ok & (np.abs(stored - expected) > rtol * scale)
            if not bad.any():
                continue
            idx = np.flatnonzero(bad)
            k = int(idx[0])
            rel = abs(stored[k] - expected[k]) / scale[k]
            col = step.column(variable)
            lines = ", ".join(str(int(step.row_lines[j])) for j in idx[:10])
            more = f" and {len(idx) - 10} more" if len(idx) > 10 else ""
            warnings.warn(
                IdentityWarning(
                    f"{where}:{int(step.row_lines[k])}: column '{col.name if col else variable}': "
                    f"{label} violated in {len(idx)} of {int(ok.sum())} rows of step "
                    f"'{step.name}' (data point {k + 1}: stored {stored[k]:.6g}, expected "
                    f"{expected[k]:.6g}, relative difference {rel:.2g} > {rtol:g}); "
                    f"lines {lines}{more}"
                ),
                stacklevel=2,
            )
            issued += 1
    return issued
