"""The claims table and ``paper/numbers.tex``: every number of the report, computed.

:func:`extract_results` reads the plain numbers out of the workflow's products;
:func:`evaluate_claims` turns them into one :class:`Claim` per row of the paper's claims
(published value, reproduced value with its standard error, status, the rule and the reason);
:func:`numbers_tex` writes them, with the other reported numbers, as ``\\newcommand`` macros.

Statuses are decided here, by two stated rules (tolerances in :data:`TOLERANCES`):

* **Value claims** (:func:`compare`), published ``v``, tolerance ``tol``, reproduced
  ``x +- se``: *not testable* if ``x`` or ``se`` is missing or ``se > tol`` (too imprecise to
  decide); else *reproduced* if ``|x - v| <= tol + 2 se``; else *not reproduced*. Sr_c and A
  are compared in ``log10``.
* **Sign / threshold claims** (:func:`threshold`), a quantity that must lie below (or above) a
  limit: *reproduced* if ``x + 2 se`` is below it (``x - 2 se`` above it); *not reproduced* if
  ``x - 2 se`` is already on the wrong side (``x + 2 se`` for "above"); else *not testable*
  (inconclusive at this precision). A missing quantity is *not testable*.

Two data rules come first: a number computed from synthetic experimental data (the shipped
demonstration set) is *not testable*, whatever its value, because it tests the pipeline and not
the physics; a number that is an input of the pipeline by construction (``gamma0_phi^c(0.4) =
0.82`` fixes ``C``) is *not testable* too.
"""

from __future__ import annotations

import csv
import json
import math
import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from sheared.report.sampling import Sampling, error_factor, sampling_rows

REPRODUCED, NOT_REPRODUCED, NOT_TESTABLE = "reproduced", "not reproduced", "not testable"
STATUSES = (REPRODUCED, NOT_REPRODUCED, NOT_TESTABLE)

#: Tolerances of the claims (the published value's implied precision; see each claim's rule).
TOLERANCES = {
    # eta_R constant in steady shear: |slope| <= 0.05, i.e. < 12 % change per decade of Sr.
    "ss_slope": 0.05,
    # "Sr_c ~ 100" (the paper cannot determine it exactly): within a factor 10^0.5 ~ 3.
    "sr_c_log10": 0.5,
    # "virtually no vdW contribution visible": |eta_vdw| / eta <= 2 % (invisible in a bar).
    "vdw_share": 0.02,
    # "contact stresses vanishing" in OS: eta'_ctt / eta' <= 5 %.
    "ctt_share": 0.05,
    # "diverge below Sr_c": a log-log slope steeper than -0.1 (> 26 % growth per decade).
    "divergence_slope": -0.1,
    # beta = -0.40 and the P(n) slope -3.33, quoted to two decimals without error bars.
    "beta": 0.10,
    "pn_exponent": 0.30,
    # "A ~ 4e-19 J": within 10^0.1 ~ 26 %.
    "hamaker_log10": 0.1,
    # gamma0_omega^c = 18.8 at 5 rad/s: within 10 %.
    "gamma0_omega_c_relative": 0.10,
}

#: Published values.
PUBLISHED = {
    "Sr_c": 100.0,
    "beta": -0.40,
    "pn_exponent": -3.33,
    "hamaker": 4e-19,
    "gamma0_omega_c": 18.8,
    "gamma0_phi_c": 0.82,
    "alpha_max_phi": 0.40,
}


@dataclass(frozen=True)
class Claim:
    """One row of the claims table."""

    key: str
    claim: str
    published: str
    value: float
    uncertainty: float
    reproduced: str
    status: str
    rule: str
    reason: str

    def __post_init__(self) -> None:
        if self.status not in STATUSES:
            raise ValueError(f"claim {self.key}: unknown status {self.status!r}")
        if not self.key.isalpha():
            raise ValueError(f"claim key {self.key!r} must be letters only (a TeX macro name)")


@dataclass
class Results:
    """The plain numbers the claims rest on (NaN = not available)."""

    sr_c: float = math.nan
    sr_c_log10_se: float = math.nan
    sr_c_used: float = math.nan
    sr_c_fitted: bool = False
    #: phi -> (alpha, se), fitted phi only.
    alpha: dict[float, tuple[float, float]] = field(default_factory=dict)
    #: steady phi -> (slope, se), fitted phi only.
    ss_slope: dict[float, tuple[float, float]] = field(default_factory=dict)
    vdw_share: float = math.nan
    vdw_share_se: float = math.nan
    ctt_share_os: float = math.nan
    ctt_share_os_se: float = math.nan
    budget_phi: float = math.nan
    dnorm_slope: float = math.nan
    dnorm_slope_se: float = math.nan
    beta: float = math.nan
    beta_se: float = math.nan
    pn_exponent: float = math.nan
    pn_exponent_se: float = math.nan
    pn_n_tail: int = 0
    hamaker: float = math.nan
    hamaker_se: float = math.nan
    onset_rate: float = math.nan
    onset_rate_se: float = math.nan
    tau_a: float = math.nan
    experiment_synthetic: bool = True
    gamma0_omega_c: float = math.nan
    gamma0_omega_c_se: float = math.nan
    gamma0_phi_c: float = math.nan
    window_volume: float = math.nan
    #: (phi, Sr) -> (first contact-free period, contact onset after it, periods run), NaN
    #: where none; the microstructure runs (sheared.analysis.tables.contact_onset)
    contact_onset: dict[tuple[float, float], tuple[float, float, int]] = field(default_factory=dict)
    notes: dict[str, str] = field(default_factory=dict)


def note_text(note: Any) -> str:
    """A fit's note in words: the per-phi notes (stored as a JSON object keyed by phi) as
    ``phi 0.4: ...; phi 0.5: ...``; any other note as it is."""
    text = str(note)
    try:
        parsed = json.loads(text)
    except json.JSONDecodeError:
        return text
    if isinstance(parsed, dict):
        return "; ".join(f"phi {key}: {value}" for key, value in parsed.items())
    return text


def _f(ds: xr.Dataset, name: str) -> float:
    return float(ds[name]) if name in ds else math.nan


def extract_results(
    rheology: xr.Dataset,
    microstructure: xr.Dataset,
    hamaker: xr.Dataset,
    phase_diagram: xr.Dataset,
    budget: xr.Dataset,
) -> Results:
    """The numbers of the claims from the workflow's products (``sheared fit``,
    ``sheared hamaker``, ``sheared phase-diagram``, ``sheared aggregate budget``)."""
    r = Results()
    r.sr_c = _f(rheology, "Sr_c")
    r.sr_c_log10_se = _f(rheology, "Sr_c_log10_se")
    r.sr_c_used = _f(rheology, "Sr_c_used")
    r.sr_c_fitted = bool(int(rheology["Sr_c_fitted"]))
    for k, phi in enumerate(rheology["phi"].values):
        if int(rheology["alpha_fitted"].values[k]):
            r.alpha[float(phi)] = (
                float(rheology["alpha"].values[k]),
                float(rheology["alpha_se"].values[k]),
            )
    if "steady_phi" in rheology.dims:
        for k, phi in enumerate(rheology["steady_phi"].values):
            if int(rheology["ss_fitted"].values[k]):
                r.ss_slope[float(phi)] = (
                    float(rheology["ss_slope"].values[k]),
                    float(rheology["ss_slope_se"].values[k]),
                )
    for key in ("Sr_c_note", "alpha_notes", "ss_notes"):
        if key in rheology.attrs:
            r.notes[key] = note_text(rheology.attrs[key])

    if budget.sizes.get("case", 0):
        total = np.abs(budget["eta"].sel(contribution="total").values)
        share = np.abs(budget["eta"].sel(contribution="vdw").values) / total
        share_se = budget["eta_se"].sel(contribution="vdw").values / total
        k = int(np.argmax(share))
        r.vdw_share, r.vdw_share_se = float(share[k]), float(share_se[k])
        osc = budget["protocol"].values == "oscillatory"
        if osc.any():
            ctt = np.abs(budget["eta"].sel(contribution="ctt").values) / total
            ctt_se = budget["eta_se"].sel(contribution="ctt").values / total
            idx = np.flatnonzero(osc)
            k = int(idx[np.argmax(ctt[idx])])
            r.ctt_share_os, r.ctt_share_os_se = float(ctt[k]), float(ctt_se[k])
        r.budget_phi = float(np.unique(budget["phi"].values)[0])

    for prefix, attr in (("dnorm", "dnorm_slope"), ("beta", "beta")):
        if int(microstructure[f"{prefix}_fitted"]):
            setattr(r, attr, _f(microstructure, attr))
            setattr(r, f"{attr}_se", _f(microstructure, f"{attr}_se"))
        elif f"{prefix}_note" in microstructure.attrs:
            r.notes[f"{prefix}_note"] = str(microstructure.attrs[f"{prefix}_note"])
    if "contact_onset_period" in microstructure:
        for phi, sr, free, onset, periods in zip(
            microstructure["case_phi"].values,
            microstructure["Sr"].values,
            microstructure["contact_free_period"].values,
            microstructure["contact_onset_period"].values,
            microstructure["periods_run"].values,
            strict=True,
        ):
            r.contact_onset[(float(phi), float(sr))] = (float(free), float(onset), int(periods))
    if int(microstructure["pn_fitted"]):
        r.pn_exponent = _f(microstructure, "pn_exponent")
        r.pn_exponent_se = _f(microstructure, "pn_exponent_se")
    elif "pn_note" in microstructure.attrs:
        r.notes["pn_note"] = str(microstructure.attrs["pn_note"])
    r.pn_n_tail = int(microstructure["pn_n_tail"])

    if int(hamaker["hamaker_ok"]):
        r.hamaker = _f(hamaker, "hamaker_constant")
        r.hamaker_se = _f(hamaker, "hamaker_constant_se")
        r.onset_rate = _f(hamaker, "onset_rate")
        r.onset_rate_se = _f(hamaker, "onset_rate_se")
        r.tau_a = _f(hamaker, "tau_a")
    elif "onset_note" in hamaker.attrs:
        r.notes["onset_note"] = str(hamaker.attrs["onset_note"])
    r.experiment_synthetic = bool(int(hamaker["experiment_synthetic"]))
    r.gamma0_omega_c = _f(phase_diagram, "gamma0_omega_c_reference")
    r.gamma0_omega_c_se = _f(phase_diagram, "gamma0_omega_c_reference_se")
    r.gamma0_phi_c = _f(phase_diagram, "gamma0_phi_c_reference")
    r.window_volume = _f(phase_diagram, "window_volume")
    return r


# --------------------------------------------------------------------------------------------
# The two status rules


def _missing(*values: float) -> bool:
    return any(v is None or not math.isfinite(v) for v in values)


def compare(x: float, se: float, published: float, tol: float) -> tuple[str, str]:
    """Status of a value claim (module docstring) and the reason, in words."""
    if _missing(x):
        return NOT_TESTABLE, "no value: the data did not allow the estimate"
    if _missing(se):
        return NOT_TESTABLE, f"value {x:.3g} without an uncertainty: cannot be compared"
    if se > tol:
        return NOT_TESTABLE, f"too imprecise to decide: se {se:.3g} > tolerance {tol:.3g}"
    gap = abs(x - published)
    if gap <= tol + 2.0 * se:
        return REPRODUCED, f"|x - v| = {gap:.3g} <= tol + 2 se = {tol + 2 * se:.3g}"
    return NOT_REPRODUCED, f"|x - v| = {gap:.3g} > tol + 2 se = {tol + 2 * se:.3g}"


def threshold(x: float, se: float, limit: float, side: str) -> tuple[str, str]:
    """Status of "x < limit" (``side="below"``) or "x > limit" (``"above"``), 2-se margins."""
    if _missing(x):
        return NOT_TESTABLE, "no value: the data did not allow the estimate"
    if _missing(se):
        return NOT_TESTABLE, f"value {x:.3g} without an uncertainty: cannot be compared"
    lo, hi = x - 2.0 * se, x + 2.0 * se
    if side == "below":
        if hi < limit:
            return REPRODUCED, f"x + 2 se = {hi:.3g} < {limit:g}"
        if lo >= limit:
            return NOT_REPRODUCED, f"x - 2 se = {lo:.3g} >= {limit:g}"
    elif side == "above":
        if lo > limit:
            return REPRODUCED, f"x - 2 se = {lo:.3g} > {limit:g}"
        if hi <= limit:
            return NOT_REPRODUCED, f"x + 2 se = {hi:.3g} <= {limit:g}"
    else:
        raise ValueError(f"side must be 'below' or 'above', got {side!r}")
    return NOT_TESTABLE, f"inconclusive: [{lo:.3g}, {hi:.3g}] straddles {limit:g}"


def _combine(statuses: Sequence[tuple[str, str]]) -> tuple[str, str]:
    """All reproduced -> reproduced; any not reproduced -> not reproduced; else not testable."""
    if not statuses:
        return NOT_TESTABLE, "no value: the data did not allow the estimate"
    reasons = "; ".join(r for _, r in statuses)
    if any(s == NOT_REPRODUCED for s, _ in statuses):
        return NOT_REPRODUCED, reasons
    if all(s == REPRODUCED for s, _ in statuses):
        return REPRODUCED, reasons
    return NOT_TESTABLE, reasons


# --------------------------------------------------------------------------------------------
# Formatting


def format_value(x: float, se: float = math.nan) -> str:
    """Plain-text number rounded to the precision of its error (two significant digits of
    ``se``), else three significant digits; scientific notation outside [1e-3, 1e5)."""
    if _missing(x):
        return "n/a"
    if x != 0 and (abs(x) < 1e-3 or abs(x) >= 1e5):
        exp = math.floor(math.log10(abs(x)))
        mant = x / 10.0**exp
        digits = 2
        if not _missing(se) and se > 0:
            digits = max(0, min(3, 1 - math.floor(math.log10(se / 10.0**exp))))
        return f"{mant:.{digits}f}e{exp}"
    if not _missing(se) and se > 0:
        decimals = max(0, 1 - math.floor(math.log10(se)))
        return f"{x:.{min(decimals, 6)}f}"
    return f"{x:.3g}"


def format_uncertainty(se: float, x: float = math.nan) -> str:
    """The standard error with two significant digits (same exponent as ``x`` if scientific)."""
    if _missing(se):
        return "n/a"
    if not _missing(x) and x != 0 and (abs(x) < 1e-3 or abs(x) >= 1e5):
        # The value's exponent and two significant digits of the error's mantissa.
        exp = math.floor(math.log10(abs(x)))
        mant = se / 10.0**exp
        digits = max(0, min(3, 1 - math.floor(math.log10(mant)))) if mant > 0 else 1
        return f"{mant:.{digits}f}e{exp}"
    if se > 0:
        # Two significant digits, trailing zeros kept (0.20, not 0.2), like format_value.
        decimals = max(0, 1 - math.floor(math.log10(se)))
        return f"{se:.{min(decimals, 6)}f}"
    return f"{se:.2g}"


def _pm(x: float, se: float) -> str:
    if _missing(x):
        return "n/a"
    if _missing(se):
        return format_value(x)
    return f"{format_value(x, se)} +- {format_uncertainty(se, x)}"


# --------------------------------------------------------------------------------------------
# The claims


def _phi_pct(phi: float) -> str:
    return f"{100 * phi:g}%"


def evaluate_claims(r: Results) -> list[Claim]:
    """One :class:`Claim` per row of the paper's claims (module docstring for the rules)."""
    t = TOLERANCES
    claims: list[Claim] = []

    # 1. SS eta_R rate independent
    rows = [compare(p, se, 0.0, t["ss_slope"]) for p, se in r.ss_slope.values()]
    status, reason = _combine(rows)
    if not r.ss_slope:
        reason = "fewer than two steady-shear Sr at one phi: " + r.notes.get("ss_notes", "")
    claims.append(
        Claim(
            "SsRateIndependent",
            "steady-shear eta_R rate independent (Fig. 2 inset)",
            "constant (slope 0)",
            *(_first(r.ss_slope)),
            "; ".join(
                f"slope {_pm(p, se)} at phi {_phi_pct(k)}" for k, (p, se) in r.ss_slope.items()
            )
            or "n/a",
            status,
            f"value rule on the log-log slope of eta_R vs Sr per phi, v = 0, tol = {t['ss_slope']}",
            reason,
        )
    )

    # 2. alpha > 0 with its maximum at 40 %
    ref = PUBLISHED["alpha_max_phi"]
    if len(r.alpha) >= 2 and any(math.isclose(p, ref) for p in r.alpha):
        a_ref, se_ref = next(v for p, v in r.alpha.items() if math.isclose(p, ref))
        rows = [threshold(a, se, 0.0, "above") for a, se in r.alpha.values()]
        rows += [
            threshold(a_ref - a, math.hypot(se_ref, se), 0.0, "above")
            for p, (a, se) in r.alpha.items()
            if not math.isclose(p, ref)
        ]
        status, reason = _combine(rows)
    else:
        status = NOT_TESTABLE
        reason = "needs alpha fitted at phi = 40% and another phi: " + r.notes.get(
            "alpha_notes", "no fit"
        )
    claims.append(
        Claim(
            "AlphaPositiveMaxForty",
            "alpha(phi) > 0, largest at phi = 40% (simulations)",
            "alpha > 0, max at 40%",
            *(_first(r.alpha)),
            "; ".join(f"alpha({_phi_pct(p)}) = {_pm(a, se)}" for p, (a, se) in r.alpha.items())
            or "n/a",
            status,
            "threshold rule: every alpha > 0 and alpha(40%) - alpha(phi) > 0 (2-se margins)",
            reason,
        )
    )

    # 3. Sr_c ~ 100
    if r.sr_c_fitted:
        status, reason = compare(
            math.log10(r.sr_c), r.sr_c_log10_se, math.log10(PUBLISHED["Sr_c"]), t["sr_c_log10"]
        )
    else:
        status = NOT_TESTABLE
        reason = "Sr_c not fitted: " + r.notes.get("Sr_c_note", "")
    claims.append(
        Claim(
            "SrC",
            "Sr_c ~ 100 (onset of rate dependence)",
            "~100",
            r.sr_c,
            r.sr_c * math.log(10) * r.sr_c_log10_se if r.sr_c_fitted else math.nan,
            _pm(r.sr_c, r.sr_c * math.log(10) * r.sr_c_log10_se) if r.sr_c_fitted else "n/a",
            status,
            f"value rule in log10: v = 2, tol = {t['sr_c_log10']}",
            reason,
        )
    )

    # 4. vdW invisible in the budget
    status, reason = compare(r.vdw_share, r.vdw_share_se, 0.0, t["vdw_share"])
    claims.append(
        Claim(
            "VdwInvisible",
            f"vdW part invisible in the stress budget (Fig. 3, phi = {_phi_pct(r.budget_phi)})",
            "~0",
            r.vdw_share,
            r.vdw_share_se,
            f"largest |eta_vdw|/eta = {_pm(r.vdw_share, r.vdw_share_se)}",
            status,
            f"value rule on the largest |eta_vdw|/eta, v = 0, tol = {t['vdw_share']}",
            reason,
        )
    )

    # 5. OS contact stress vanishing
    status, reason = compare(r.ctt_share_os, r.ctt_share_os_se, 0.0, t["ctt_share"])
    claims.append(
        Claim(
            "OsContactVanishing",
            "contact stress vanishing in oscillatory shear (Fig. 3)",
            "~0",
            r.ctt_share_os,
            r.ctt_share_os_se,
            f"largest eta'_ctt/eta' = {_pm(r.ctt_share_os, r.ctt_share_os_se)}",
            status,
            f"value rule on the largest OS eta'_ctt/eta', v = 0, tol = {t['ctt_share']}",
            reason,
        )
    )

    # 6. D/D^inf and f_a diverge below Sr_c
    limit = t["divergence_slope"]
    rows = [
        threshold(r.dnorm_slope, r.dnorm_slope_se, limit, "below"),
        threshold(r.beta, r.beta_se, limit, "below"),
    ]
    status, reason = _combine(rows)
    missing = [n for n in ("dnorm_note", "beta_note") if n in r.notes]
    if missing:
        reason += " (" + "; ".join(r.notes[n] for n in missing) + ")"
    claims.append(
        Claim(
            "DivergeBelowSrC",
            "D_x/D_x^inf and <f_a^inf> diverge below Sr_c (Fig. 4a, b)",
            "diverging",
            r.dnorm_slope,
            r.dnorm_slope_se,
            f"slopes: D {_pm(r.dnorm_slope, r.dnorm_slope_se)}, f_a {_pm(r.beta, r.beta_se)}",
            status,
            f"threshold rule: both log-log slopes below Sr_c < {limit} (2-se margins)",
            reason,
        )
    )

    # 7. beta
    status, reason = compare(r.beta, r.beta_se, PUBLISHED["beta"], t["beta"])
    if "beta_note" in r.notes:
        reason += f" ({r.notes['beta_note']})"
    claims.append(
        Claim(
            "Beta",
            "<f_a^inf> ~ Sr^beta below Sr_c (Fig. 4b)",
            "beta = -0.40",
            r.beta,
            r.beta_se,
            _pm(r.beta, r.beta_se),
            status,
            f"value rule: v = -0.40, tol = {t['beta']}",
            reason,
        )
    )

    # 8. P(n) exponent
    status, reason = compare(
        r.pn_exponent, r.pn_exponent_se, PUBLISHED["pn_exponent"], t["pn_exponent"]
    )
    if "pn_note" in r.notes:
        reason += f" ({r.notes['pn_note']})"
    claims.append(
        Claim(
            "PnExponent",
            "cluster sizes P(n) ~ n^-3.33 (Fig. 4c)",
            "-3.33",
            r.pn_exponent,
            r.pn_exponent_se,
            f"{_pm(r.pn_exponent, r.pn_exponent_se)} ({r.pn_n_tail} clusters)",
            status,
            f"value rule: v = -3.33, tol = {t['pn_exponent']}",
            reason,
        )
    )

    # 9. Hamaker constant
    if r.experiment_synthetic:
        status, reason = NOT_TESTABLE, "synthetic experimental data: checks the pipeline only"
    elif not r.sr_c_fitted:
        status, reason = NOT_TESTABLE, "Sr_c not fitted: A would rest on the assumed Sr_c"
    elif _missing(r.hamaker) or r.hamaker <= 0:
        status, reason = NOT_TESTABLE, "no Hamaker constant: " + r.notes.get("onset_note", "")
    else:
        status, reason = compare(
            math.log10(r.hamaker),
            r.hamaker_se / (r.hamaker * math.log(10)),
            math.log10(PUBLISHED["hamaker"]),
            t["hamaker_log10"],
        )
    claims.append(
        Claim(
            "Hamaker",
            "Hamaker constant from matching experiments and simulations at Sr_c",
            "A ~ 4e-19 J",
            r.hamaker,
            r.hamaker_se,
            f"{_pm(r.hamaker, r.hamaker_se)} J",
            status,
            f"synthetic data -> not testable; else value rule in log10, tol = {t['hamaker_log10']}",
            reason,
        )
    )

    # 10. gamma0_omega^c at 5 rad/s
    tol = t["gamma0_omega_c_relative"] * PUBLISHED["gamma0_omega_c"]
    if r.experiment_synthetic:
        status, reason = NOT_TESTABLE, "synthetic experimental data: checks the pipeline only"
    else:
        status, reason = compare(
            r.gamma0_omega_c, r.gamma0_omega_c_se, PUBLISHED["gamma0_omega_c"], tol
        )
    claims.append(
        Claim(
            "GammaOmegaC",
            "gamma0_omega^c at omega = 5 rad/s, phi = 40% (Sr_c cancels: (gamma0 omega)_c/omega)",
            "18.8",
            r.gamma0_omega_c,
            r.gamma0_omega_c_se,
            _pm(r.gamma0_omega_c, r.gamma0_omega_c_se),
            status,
            f"synthetic data -> not testable; else value rule, tol = {tol:.3g}",
            reason,
        )
    )

    # 11. gamma0_phi^c(0.4)
    claims.append(
        Claim(
            "GammaPhiC",
            "gamma0_phi^c = C phi^-1.93 at phi = 40% (Pine et al. 2005, sign corrected)",
            "0.82",
            r.gamma0_phi_c,
            math.nan,
            format_value(r.gamma0_phi_c),
            NOT_TESTABLE,
            "input by construction -> not testable",
            "C is calibrated to 0.82 at phi = 0.4: an input of the pipeline, not a result",
        )
    )
    return claims


def _first(values: Mapping[float, tuple[float, float]]) -> tuple[float, float]:
    """(value, se) of the smallest key, for the numeric columns of multi-valued claims."""
    if not values:
        return math.nan, math.nan
    return values[min(values)]


# --------------------------------------------------------------------------------------------
# Output

_TEX_SPECIAL = {
    "\\": r"\textbackslash{}",
    "&": r"\&",
    "%": r"\%",
    "$": r"\$",
    "#": r"\#",
    "_": r"\_",
    "{": r"\{",
    "}": r"\}",
    # "~" in the claims' text always means "about" or "scales as"
    "~": r"$\sim$",
    "^": r"\textasciicircum{}",
    "<": r"\textless{}",
    ">": r"\textgreater{}",
    "+-": r"$\pm$",
    "<=": r"$\le$",
    ">=": r"$\ge$",
    "->": r"$\to$",
}
_TEX_TOKEN = re.compile(r"\+-|<=|>=|->|[\\&%$#_{}~^<>]")


def tex_escape(text: str) -> str:
    """Text safe inside a LaTeX macro body: special characters escaped; ``+-``, ``<=``, ``>=``,
    ``->`` and ``~`` as ``$\\pm$``, ``$\\le$``, ``$\\ge$``, ``$\\to$`` and ``$\\sim$``."""
    return _TEX_TOKEN.sub(lambda m: _TEX_SPECIAL[m.group()], str(text))


_SCIENTIFIC = re.compile(r"(?<![\w.])(-?\d+(?:\.\d+)?)e(-?)0*(\d+)(?![\w.])")


def tex_number(text: str) -> str:
    """A number from :func:`format_value` / :func:`format_uncertainty` as TeX that reads the
    same in text and in math mode: ``1.3e-16`` -> ``\\ensuremath{1.3\\times10^{-16}}``,
    ``-0.08`` -> ``\\ensuremath{-0.08}`` (a minus sign, not a hyphen), ``n/a`` ->
    ``\\mbox{n/a}``."""
    text = str(text)
    if text == "n/a":
        return r"\mbox{n/a}"
    if match := _SCIENTIFIC.fullmatch(text):
        mantissa, sign, exponent = match.groups()
        return rf"\ensuremath{{{mantissa}\times10^{{{sign}{exponent}}}}}"
    if text.startswith("-"):
        return rf"\ensuremath{{{text}}}"
    return text


def tex_text(text: str) -> str:
    """Plain text of the claims table as TeX: :func:`tex_escape`, and numbers in scientific
    notation (``4e-19``) as ``$4\\times10^{-19}$``."""
    escaped = tex_escape(text)
    return _SCIENTIFIC.sub(
        lambda m: rf"${m.group(1)}\times10^{{{m.group(2)}{m.group(3)}}}$", escaped
    )


_ONES = [
    "Zero",
    "One",
    "Two",
    "Three",
    "Four",
    "Five",
    "Six",
    "Seven",
    "Eight",
    "Nine",
    "Ten",
    "Eleven",
    "Twelve",
    "Thirteen",
    "Fourteen",
    "Fifteen",
    "Sixteen",
    "Seventeen",
    "Eighteen",
    "Nineteen",
]
_TENS = ["Twenty", "Thirty", "Forty", "Fifty", "Sixty", "Seventy", "Eighty", "Ninety"]


def number_name(value: float) -> str:
    """A number in letters for a macro name: 40 -> ``Forty``, 42.5 -> ``FortyTwoPointFive``."""
    text = f"{value:g}"
    whole, _, frac = text.partition(".")
    n = int(whole)
    if not 0 <= n < 100:
        raise ValueError(f"macro names spell numbers 0..99, got {value}")
    word = _ONES[n] if n < 20 else _TENS[n // 10 - 2] + (_ONES[n % 10] if n % 10 else "")
    if frac:
        word += "Point" + "".join(_ONES[int(d)] for d in frac)
    return word


def _macro(name: str, body: str) -> str:
    if not name.isalpha():
        raise ValueError(f"macro name {name!r} must be letters only")
    return f"\\newcommand{{\\{name}}}{{{body}}}"


#: Column widths of the claims table (fractions of ``\\linewidth``); with the five inner
#: column gaps of ``\\tabcolsep`` (6 pt at 10 pt) they leave room on an A4 page with 2 cm
#: margins, so the table cannot run into the margin.
TABLE_COLUMNS = (("claim", 0.33), ("published", 0.15), ("reproduced", 0.30), ("status", 0.13))


def _tabular(columns: str, header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """A ruled ``tabular`` of TeX cells, lines joined by ``%`` so that it fits in a macro."""
    lines = [
        rf"\begin{{tabular}}{{@{{}}{columns}@{{}}}}",
        rf"\hline {' & '.join(header)}\tabularnewline \hline",
        *(" & ".join(cells) + r"\tabularnewline" for cells in rows),
        r"\hline",
        r"\end{tabular}",
    ]
    return "%\n".join(lines)


def claims_table_tex(claims: Sequence[Claim]) -> str:
    """A ``tabular`` of the claims (claim, published, reproduced value +- se, status), one row
    per claim, ragged-right ``p`` columns (no package beyond LaTeX itself needed)."""
    spec = "".join(rf"p{{{w}\linewidth}}" for _, w in TABLE_COLUMNS)
    header = [rf"\raggedright\textbf{{{name}}}" for name, _ in TABLE_COLUMNS]
    rows = [
        [
            rf"\raggedright {tex_text(cell)}"
            for cell in (c.claim, c.published, c.reproduced, c.status)
        ]
        for c in claims
    ]
    return _tabular(spec, header, rows)


def claims_reasons_tex(claims: Sequence[Claim]) -> str:
    """An ``itemize`` list with each claim's status, the rule that decided it and the reason
    (the numbers the rule compared), in the order of the claims table."""
    lines = [r"\begin{itemize}"]
    for c in claims:
        lines.append(
            rf"\item \textbf{{{tex_text(c.claim)}}}: \emph{{{tex_escape(c.status)}}}. "
            rf"Rule: {tex_text(c.rule)}. Reason: {tex_text(c.reason)}."
        )
    lines.append(r"\end{itemize}")
    return "%\n".join(lines)


def contact_onset_table_tex(
    contact_onset: Mapping[tuple[float, float], tuple[float, float, int]],
) -> str:
    """A ``tabular`` with one row per Sr and one column per phi: the period of the first
    contact after the run has been free of contacts, "none in M" (M the run's periods) if
    there was none, or "from the start" if the run was never free of contacts."""
    if not contact_onset:
        return r"\mbox{n/a}"
    phis = sorted({phi for phi, _ in contact_onset})
    srs = sorted({sr for _, sr in contact_onset})
    rows = []
    for sr in srs:
        cells = [f"{sr:g}"]
        for phi in phis:
            if (phi, sr) not in contact_onset:
                cells.append("")
                continue
            free, onset, periods = contact_onset[(phi, sr)]
            if _missing(free):
                cells.append("from the start")
            else:
                cells.append(f"none in {periods}" if _missing(onset) else f"{onset:.0f}")
        rows.append(cells)
    header = [r"\textbf{Sr}", *(rf"\textbf{{phi = {tex_escape(_phi_pct(p))}}}" for p in phis)]
    return _tabular("l" + "r" * len(phis), header, rows)


def sampling_table_tex(this: Sampling, reference: Sampling) -> str:
    """A ``tabular`` of this run's oscillatory sampling against the reference config's."""
    header = [r"\textbf{quantity}", r"\textbf{this run}", r"\textbf{paper config}"]
    rows = [[tex_text(c) for c in cells] for cells in sampling_rows(this, reference)]
    return _tabular("lll", header, rows)


def sampling_macros(sampling: tuple[Sampling, Sampling] | None) -> list[str]:
    """``RunSamplingTable`` and the ratios the report's sampling section quotes (``n/a`` without
    a reference config)."""
    if sampling is None:
        na = r"\mbox{n/a}"
        return [
            _macro("RunSamplingTable", na),
            _macro("NumSamplingErrorFactor", na),
            _macro("NumSamplingPeriodsRatio", na),
        ]
    this, reference = sampling
    return [
        _macro("RunSamplingTable", sampling_table_tex(this, reference)),
        _macro("NumSamplingErrorFactor", f"{error_factor(this, reference):.2g}"),
        _macro("NumSamplingPeriodsRatio", f"{reference.periods / this.periods:.3g}"),
    ]


def numbers_tex(
    claims: Sequence[Claim],
    results: Results,
    *,
    config_sha256: str,
    run_summary: Mapping[str, Any] | None = None,
    inputs: Sequence[str | os.PathLike[str]] = (),
    sampling: tuple[Sampling, Sampling] | None = None,
) -> str:
    """The text of ``numbers.tex``: one ``\\newcommand`` per number, generated, never typed.

    Comment lines name the generator, the workflow config hash and the ``inputs``;
    ``sampling`` is (this run's, the reference config's) oscillatory sampling.
    """
    out = [
        "% Generated by `sheared numbers` (workflow rule `numbers`). Do not edit: every number",
        "% here is computed from the workflow's products; see sheared.report.numbers.",
        f"% workflow config sha256: {config_sha256}",
        *(f"% input: {p}" for p in inputs),
        _macro("ConfigSha", tex_escape(config_sha256)),
    ]
    for key, value in (run_summary or {}).items():
        out.append(_macro(f"Run{key}", tex_escape(str(value))))
    for c in claims:
        out += [
            _macro(f"Claim{c.key}Text", tex_escape(c.claim)),
            _macro(f"Claim{c.key}Published", tex_escape(c.published)),
            _macro(f"Claim{c.key}Value", tex_number(format_value(c.value, c.uncertainty))),
            _macro(
                f"Claim{c.key}Uncertainty", tex_number(format_uncertainty(c.uncertainty, c.value))
            ),
            _macro(f"Claim{c.key}Reproduced", tex_escape(c.reproduced)),
            _macro(f"Claim{c.key}Status", tex_escape(c.status)),
            _macro(f"Claim{c.key}Rule", tex_escape(c.rule)),
            _macro(f"Claim{c.key}Reason", tex_escape(c.reason)),
        ]
    counts = {s: sum(c.status == s for c in claims) for s in STATUSES}
    out += [
        _macro("NumClaims", str(len(claims))),
        _macro("NumClaimsReproduced", str(counts[REPRODUCED])),
        _macro("NumClaimsNotReproduced", str(counts[NOT_REPRODUCED])),
        _macro("NumClaimsNotTestable", str(counts[NOT_TESTABLE])),
    ]
    r = results
    scalars = {
        "SrC": (r.sr_c, r.sr_c * math.log(10) * r.sr_c_log10_se),
        "SrCUsed": (r.sr_c_used, math.nan),
        "VdwShare": (r.vdw_share, r.vdw_share_se),
        "CttShareOs": (r.ctt_share_os, r.ctt_share_os_se),
        "DnormSlope": (r.dnorm_slope, r.dnorm_slope_se),
        "Beta": (r.beta, r.beta_se),
        "PnExponent": (r.pn_exponent, r.pn_exponent_se),
        "Hamaker": (r.hamaker, r.hamaker_se),
        "OnsetRate": (r.onset_rate, r.onset_rate_se),
        "TauA": (r.tau_a, math.nan),
        "GammaOmegaC": (r.gamma0_omega_c, r.gamma0_omega_c_se),
        "GammaPhiC": (r.gamma0_phi_c, math.nan),
        "WindowVolume": (r.window_volume, math.nan),
    }
    for phi, (a, se) in sorted(r.alpha.items()):
        scalars[f"AlphaPhi{number_name(100 * phi)}"] = (a, se)
    for phi, (p, se) in sorted(r.ss_slope.items()):
        scalars[f"SsSlopePhi{number_name(100 * phi)}"] = (p, se)
    for name, (x, se) in scalars.items():
        out.append(_macro(f"Num{name}", tex_number(format_value(x, se))))
        out.append(_macro(f"Num{name}Err", tex_number(format_uncertainty(se, x))))
    out.append(
        _macro("ExperimentData", "synthetic" if results.experiment_synthetic else "measured")
    )
    out += sampling_macros(sampling)
    onsets = results.contact_onset.values()
    out += [
        _macro("RunContactOnsetTable", contact_onset_table_tex(results.contact_onset)),
        _macro("NumRunsContactOnset", str(sum(not _missing(o) for _, o, _ in onsets))),
        _macro("NumRunsContactFromStart", str(sum(_missing(f) for f, _, _ in onsets))),
        _macro("NumRunsContactTabled", str(len(results.contact_onset))),
    ]
    out.append(_macro("ClaimsTable", claims_table_tex(claims)))
    out.append(_macro("ClaimsReasons", claims_reasons_tex(claims)))
    return "\n".join(out) + "\n"


CSV_FIELDS = (
    "key",
    "claim",
    "published",
    "reproduced",
    "value",
    "uncertainty",
    "status",
    "rule",
    "reason",
)


def write_claims_csv(claims: Sequence[Claim], path: str | os.PathLike[str]) -> Path:
    """The claims table as CSV (one row per claim, :data:`CSV_FIELDS`), written atomically."""
    from sheared.netcdf import atomic_path

    with atomic_path(path) as tmp, open(tmp, "w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=CSV_FIELDS)
        writer.writeheader()
        for c in claims:
            writer.writerow({k: getattr(c, k) for k in CSV_FIELDS})
    return Path(path)


def claims_text_table(claims: Sequence[Claim]) -> str:
    """A plain-text rendering of the claims table, for logs and reports."""
    rows = [("claim", "published", "reproduced", "status")]
    rows += [(c.claim, c.published, c.reproduced, c.status) for c in claims]
    widths = [min(60, max(len(r[i]) for r in rows)) for i in range(4)]
    lines = []
    for row in rows:
        lines.append("  ".join(cell[: widths[i]].ljust(widths[i]) for i, cell in enumerate(row)))
    return "\n".join(lines)
