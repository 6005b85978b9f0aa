"""The claims of the paper, one rule each, and the two status rules that decide them.

:func:`evaluate_claims` applies every rule of :data:`CLAIM_RULES` to the numbers of
:class:`sheared.report.results.Results` and returns one :class:`Claim` per row of the paper's
claims (published value, reproduced value with its standard error, status, the rule and the
reason). The writers are :mod:`sheared.report.numbers` (TeX) and
:mod:`sheared.report.claims_csv` (CSV and plain text).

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

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

from sheared.analysis.parameters import PAPER_SR_C
from sheared.report.results import Results, RunLengthResults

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
    "Sr_c": PAPER_SR_C,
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


def claim_ss_rate_independent(r: Results) -> Claim:
    """1. SS eta_R rate independent."""
    t = TOLERANCES
    rows = [compare(p, se, 0.0, t["ss_slope"]) for p, se in r.ss_slope.values()]
    status, reason = _combine(rows)
    if not r.ss_slope:
        reason = "fewer than two steady-shear Sr at one phi: " + r.notes.get("ss_notes", "")
    return Claim(
        "SsRateIndependent",
        "steady-shear eta_R rate independent (Fig. 2b)",
        "constant (slope 0)",
        *(_first(r.ss_slope)),
        "; ".join(f"slope {_pm(p, se)} at phi {_phi_pct(k)}" for k, (p, se) in r.ss_slope.items())
        or "n/a",
        status,
        f"value rule on the log-log slope of eta_R vs Sr per phi, v = 0, tol = {t['ss_slope']}",
        reason,
    )


def claim_alpha_positive_max_forty(r: Results) -> Claim:
    """2. Alpha > 0 with its maximum at 40 %."""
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
    return Claim(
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


def format_two(x: float) -> str:
    """Two significant digits without Python's ``1e+02`` form (``160``, ``0.63``,
    ``1.2e-5`` outside [1e-3, 1e5)); ``n/a`` when missing."""
    return format_significant(x, 2)


def format_significant(x: float, digits: int) -> str:
    """``digits`` significant digits, as :func:`format_two` (which is ``digits`` = 2)."""
    if _missing(x):
        return "n/a"
    if x == 0:
        return "0"
    exp = math.floor(math.log10(abs(x)))
    if exp < -3 or exp >= 5:
        return f"{x / 10.0**exp:.{digits - 1}f}e{exp}"
    value = round(x, digits - 1 - exp)
    # rounding can carry into the next decade (99.6 -> 100): recount the decimals
    exp = math.floor(math.log10(abs(value)))
    return f"{value:.{max(0, digits - 1 - exp)}f}"


def interval_digits(x: float, lo: float, hi: float, most: int = 4) -> int:
    """Significant digits to print ``x [lo, hi]`` with: two, or more (up to ``most``) until
    the rounding step of ``x`` is at most a tenth of the interval's width, so that a narrow
    interval does not print as ``21 [21, 21]``."""
    if _missing(x, lo, hi) or x <= 0 or not hi > lo:
        return 2
    exp = math.floor(math.log10(abs(x)))
    for digits in range(2, most + 1):
        if 10.0 ** (exp - digits + 1) <= (hi - lo) / 10:
            return digits
    return most


def log10_interval(log_x: float, half: float) -> tuple[float, float]:
    """(low, high) = 10^(log_x -+ half): the interval a log10 value and its half-width print."""
    return 10.0 ** (log_x - half), 10.0 ** (log_x + half)


def format_log_interval(x: float, log_se: float, half: float) -> str:
    """``x [lo, hi] (factor f either way; log10 se s)``: the value, the interval the status
    rule uses and its factor f = 10^half (plain ASCII text)."""
    if _missing(x, log_se, half):
        return format_value(x) if not _missing(x) else "n/a"
    lo, hi = log10_interval(math.log10(x), half)
    return (
        f"{format_two(x)} [{format_two(lo)}, {format_two(hi)}] (factor "
        f"{format_two(10.0**half)} either way; log10 se {log_se:.2f})"
    )


def grid_point(x: float, grid: Sequence[float], rel: float = 1e-3) -> float | None:
    """The grid value ``x`` sits on (within ``rel`` in log10 terms), else None."""
    if _missing(x) or x <= 0:
        return None
    for g in grid:
        if g > 0 and abs(math.log10(x / g)) < rel:
            return float(g)
    return None


def claim_sr_c(r: Results) -> Claim:
    """3. Sr_c ~ 100. The value rule in log10; the printed interval is the one the rule uses,
    log10 Sr_c -+ 2 se (the bootstrap se of log10 Sr_c)."""
    t = TOLERANCES
    half = 2.0 * r.sr_c_log10_se
    on_grid = grid_point(r.sr_c, r.sr_grid) if r.sr_c_fitted else None
    if r.sr_c_fitted:
        status, reason = compare(
            math.log10(r.sr_c), r.sr_c_log10_se, math.log10(PUBLISHED["Sr_c"]), t["sr_c_log10"]
        )
        if on_grid is not None:
            reason += (
                f"; Sr_c sits exactly on the sampled Sr = {on_grid:g}: the break is placed at a "
                "grid point, so the data do not locate it more finely than the neighbouring Sr"
            )
    else:
        status = NOT_TESTABLE
        reason = "Sr_c not fitted: " + r.notes.get("Sr_c_note", "")
    shown = format_log_interval(r.sr_c, r.sr_c_log10_se, half) if r.sr_c_fitted else "n/a"
    if on_grid is not None:
        shown += f", on the grid point Sr = {on_grid:g}"
    return Claim(
        "SrC",
        f"Sr_c ~ {PUBLISHED['Sr_c']:g} (onset of rate dependence)",
        f"~{PUBLISHED['Sr_c']:g}",
        r.sr_c,
        r.sr_c_log10_se if r.sr_c_fitted else math.nan,
        shown,
        status,
        f"value rule in log10: v = {math.log10(PUBLISHED['Sr_c']):g}, tol = {t['sr_c_log10']},"
        " interval log10 Sr_c -+ 2 se; uncertainty column: se of log10 Sr_c",
        reason,
    )


def compare_groups_text(rl: RunLengthResults) -> str:
    """The comparison groups of the run-length product in words: each group's own law and
    its Sr_c at the authors' run length with the log10 interval of its own Student quantile
    (the interval Fig. 6 and the report's macros give), or why it has none."""
    parts = []
    for g in rl.compare:
        if not g.fitted or _missing(g.sr_c_authors, g.sr_c_authors_log10_se, g.t_factor):
            parts.append(f"{g.label}: no law ({g.note or 'not fitted'})")
            continue
        half = g.t_factor * g.sr_c_authors_log10_se
        lo, hi = log10_interval(math.log10(g.sr_c_authors), half)
        d = interval_digits(g.sr_c_authors, lo, hi)
        parts.append(
            f"{g.label}: M_on ~ {10**g.log10_prefactor:.3g} Sr^{g.exponent_sr:.3f} "
            f"(se {g.exponent_sr_se:.2g}), Sr_c = {format_significant(g.sr_c_authors, d)} "
            f"[{format_significant(lo, d)}, {format_significant(hi, d)}]"
        )
    level = "" if _missing(rl.confidence) else f"{rl.confidence:.0%} "
    return (
        f"comparison runs fitted apart (Sr_c at {rl.periods_authors:g} periods, "
        f"{level}log10 interval): " + "; ".join(parts)
    )


def claim_sr_c_authors(r: Results) -> Claim:
    """3b. Sr_c at the authors' run length: the run-length law's Sr_c(M = ~5000 periods)
    (sheared.analysis.run_length), against the paper's Sr_c ~ 100, in log10. The interval is
    the product's (and Fig. 6b's): log10 Sr_c -+ t se, t its Student quantile. Not testable if
    the law was not fitted, if a censored run contradicts it, or if se > tol; reproduced if
    |log10 Sr_c - 2| <= tol + t se, else not reproduced."""
    tol = TOLERANCES["sr_c_log10"]
    rl = r.run_length
    v = math.log10(PUBLISHED["Sr_c"])
    rule = (
        f"value rule in log10 on the run-length law's Sr_c(M = authors' run): v = {v:g}, "
        f"tol = {tol}, interval log10 Sr_c -+ t se (as Fig. 6b)"
    )
    text = "Sr_c at the authors' run length (~5000 periods; overdamped onset law, Fig. 6)"
    if rl is None:
        return Claim(
            "SrCAuthors",
            text,
            f"~{PUBLISHED['Sr_c']:g}",
            math.nan,
            math.nan,
            "n/a",
            NOT_TESTABLE,
            rule,
            "no run-length product given",
        )
    text = (
        f"Sr_c at the authors' run length ({rl.periods_authors:g} periods; overdamped onset "
        "law, Fig. 6)"
    )
    x, se, half = rl.sr_c_authors, rl.sr_c_authors_log10_se, rl.t_factor * rl.sr_c_authors_log10_se
    if not rl.fitted:
        status, reason = NOT_TESTABLE, f"onset law not fitted: {rl.note}"
    elif rl.n_censored_inconsistent:
        status = NOT_TESTABLE
        reason = (
            f"{rl.n_censored_inconsistent} censored run(s) ran past the law's upper onset "
            "bound without a contact: the law is contradicted"
        )
    elif _missing(x, se):
        status, reason = NOT_TESTABLE, "no value: the law gives no Sr_c at that run length"
    elif se > tol:
        status, reason = NOT_TESTABLE, f"too imprecise to decide: se {se:.3g} > tolerance {tol}"
    else:
        gap = abs(math.log10(x) - v)
        if gap <= tol + half:
            status, reason = REPRODUCED, f"|x - v| = {gap:.3g} <= tol + t se = {tol + half:.3g}"
        else:
            status = NOT_REPRODUCED
            reason = f"|x - v| = {gap:.3g} > tol + t se = {tol + half:.3g}"
    if rl.fitted:
        reason += (
            f"; law M_on ~ Sr^{rl.exponent_sr:.2f} (se {rl.exponent_sr_se:.2f})"
            + (
                f" gamma0^-{rl.exponent_gamma0:.2f} (se {rl.exponent_gamma0_se:.2f})"
                if not _missing(rl.exponent_gamma0)
                else ""
            )
            + f" from {rl.n_used} onsets at N = {', '.join(map(str, rl.n_fitted))},"
            f" {rl.n_censored} censored excluded; extrapolated from the measured onsets"
        )
    if rl.compare:
        reason += "; not in the rule, " + compare_groups_text(rl)
    return Claim(
        "SrCAuthors",
        text,
        f"~{PUBLISHED['Sr_c']:g}",
        x,
        se,
        format_log_interval(x, se, half) if rl.fitted else "n/a",
        status,
        rule,
        reason,
    )


def claim_vdw_invisible(r: Results) -> Claim:
    """4. VdW invisible in the budget."""
    t = TOLERANCES
    status, reason = compare(r.vdw_share, r.vdw_share_se, 0.0, t["vdw_share"])
    return Claim(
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


def claim_os_contact_vanishing(r: Results) -> Claim:
    """5. OS contact stress vanishing."""
    t = TOLERANCES
    status, reason = compare(r.ctt_share_os, r.ctt_share_os_se, 0.0, t["ctt_share"])
    return Claim(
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


def claim_diverge_below_sr_c(r: Results) -> Claim:
    """6. D/D^inf and f_a diverge below Sr_c."""
    t = TOLERANCES
    limit = t["divergence_slope"]
    rows = [
        threshold(r.dnorm_slope, r.dnorm_slope_se, limit, "below"),
        threshold(r.beta, r.beta_se, limit, "below"),
    ]
    status, reason = _combine(rows)
    missing = [n for n in ("dnorm_note", "beta_note") if n in r.notes]
    if missing:
        reason += " (" + "; ".join(r.notes[n] for n in missing) + ")"
    return Claim(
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


def claim_beta(r: Results) -> Claim:
    """7. Beta."""
    t = TOLERANCES
    status, reason = compare(r.beta, r.beta_se, PUBLISHED["beta"], t["beta"])
    if "beta_note" in r.notes:
        reason += f" ({r.notes['beta_note']})"
    return Claim(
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


def claim_pn_exponent(r: Results) -> Claim:
    """8. P(n) exponent."""
    t = TOLERANCES
    status, reason = compare(
        r.pn_exponent, r.pn_exponent_se, PUBLISHED["pn_exponent"], t["pn_exponent"]
    )
    if "pn_note" in r.notes:
        reason += f" ({r.notes['pn_note']})"
    return Claim(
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


def claim_hamaker(r: Results) -> Claim:
    """9. Hamaker constant."""
    t = TOLERANCES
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
    return Claim(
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


def claim_gamma_omega_c(r: Results) -> Claim:
    """10. Gamma0_omega^c at 5 rad/s."""
    t = TOLERANCES
    tol = t["gamma0_omega_c_relative"] * PUBLISHED["gamma0_omega_c"]
    if r.experiment_synthetic:
        status, reason = NOT_TESTABLE, "synthetic experimental data: checks the pipeline only"
    else:
        status, reason = compare(
            r.gamma0_omega_c, r.gamma0_omega_c_se, PUBLISHED["gamma0_omega_c"], tol
        )
    return Claim(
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


def claim_gamma_phi_c(r: Results) -> Claim:
    """11. Gamma0_phi^c(0.4)."""
    return Claim(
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


#: The claims table, one rule per row, in the paper's order.
CLAIM_RULES: tuple[Callable[[Results], Claim], ...] = (
    claim_ss_rate_independent,
    claim_alpha_positive_max_forty,
    claim_sr_c,
    claim_sr_c_authors,
    claim_vdw_invisible,
    claim_os_contact_vanishing,
    claim_diverge_below_sr_c,
    claim_beta,
    claim_pn_exponent,
    claim_hamaker,
    claim_gamma_omega_c,
    claim_gamma_phi_c,
)


def evaluate_claims(r: Results) -> list[Claim]:
    """One :class:`Claim` per row of the paper's claims (module docstring for the rules)."""
    return [rule(r) for rule in CLAIM_RULES]


def _first(values: Mapping[float, tuple[float, float]]) -> tuple[float, float]:
    """(value, se) of the smallest key, for the numeric columns of multi-valued claims."""
    if not values:
        return math.nan, math.nan
    return values[min(values)]
