"""``paper/numbers.tex``: every number of the report as a ``\\newcommand`` macro, and the
claims table typeset in TeX.

:func:`numbers_tex` writes the claims of :mod:`sheared.report.claims` and the other reported
numbers (:class:`sheared.report.results.Results`). The claim and published columns are typeset
through :data:`CLAIM_TEX`, one mapping from claim keys to TeX (the CSV writer does not use
it); the computed columns (reproduced value, rule, reason) are plain text whose symbols
:data:`SYMBOL_TEX` typesets as math.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Mapping, Sequence
from typing import Any

from sheared.report.claims import (
    NOT_REPRODUCED,
    NOT_TESTABLE,
    REPRODUCED,
    STATUSES,
    Claim,
    _missing,
    _phi_pct,
    format_uncertainty,
    format_value,
)
from sheared.report.results import ProtocolResults, ProtocolRun, Results, RunLengthResults
from sheared.report.sampling import Sampling, error_factor, sampling_rows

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


def count_name(value: int) -> str:
    """A whole count in letters for a macro name: 500 -> ``FiveHundred``, 2048 ->
    ``TwoThousandFortyEight`` (0 <= value < 10^6)."""
    n = int(value)
    if not 0 <= n < 1_000_000 or n != value:
        raise ValueError(f"macro names spell whole counts 0..999999, got {value}")
    if n >= 1000:
        rest = n % 1000
        return count_name(n // 1000) + "Thousand" + (count_name(rest) if rest else "")
    if n >= 100:
        rest = n % 100
        return _ONES[n // 100] + "Hundred" + (number_name(rest) if rest else "")
    return number_name(n)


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


#: The claim and published columns of each claim, in TeX, by claim key (the CSV keeps the
#: plain text of :mod:`sheared.report.claims`). ``<budget_phi>`` and ``<sr_c>`` are replaced
#: by the budget's phi (percent) and the published Sr_c.
CLAIM_TEX: dict[str, tuple[str, str]] = {
    "SsRateIndependent": (
        r"steady-shear $\eta_R$ rate independent (Fig.~2b)",
        r"constant (slope~0)",
    ),
    "AlphaPositiveMaxForty": (
        r"$\alpha(\phi) > 0$, largest at $\phi = 40\%$ (simulations)",
        r"$\alpha > 0$, largest at 40\%",
    ),
    "SrC": (r"$\mathrm{Sr}_c \sim <sr_c>$ (onset of rate dependence)", r"$\sim <sr_c>$"),
    "SrCAuthors": (
        r"$\mathrm{Sr}_c$ at the authors' run length (overdamped onset law, Fig.~6)",
        r"$\sim <sr_c>$",
    ),
    "VdwInvisible": (
        r"van der Waals part invisible in the stress budget (Fig.~3, $\phi = <budget_phi>\%$)",
        r"$\sim 0$",
    ),
    "OsContactVanishing": (
        r"contact stress vanishing in oscillatory shear (Fig.~3)",
        r"$\sim 0$",
    ),
    "DivergeBelowSrC": (
        r"$D_x/D_x^\infty$ and $\langle f_a^\infty\rangle$ diverge below $\mathrm{Sr}_c$"
        r" (Fig.~4a, b)",
        r"diverging",
    ),
    "Beta": (
        r"$\langle f_a^\infty\rangle \sim \mathrm{Sr}^\beta$ below $\mathrm{Sr}_c$ (Fig.~4b)",
        r"$\beta = -0.40$",
    ),
    "PnExponent": (r"cluster sizes $P(n) \sim n^{-3.33}$ (Fig.~4c)", r"$-3.33$"),
    "Hamaker": (
        r"Hamaker constant from matching experiments and simulations at $\mathrm{Sr}_c$",
        r"$A \sim 4\times10^{-19}$~J",
    ),
    "GammaOmegaC": (
        r"$\gamma^c_{0,\omega}$ at $\omega = 5$~rad/s, $\phi = 40\%$ ($\mathrm{Sr}_c$ cancels:"
        r" $(\gamma_0\omega)_c/\omega$)",
        r"18.8",
    ),
    "GammaPhiC": (
        r"$\gamma^c_{0,\phi} = C\phi^{-1.93}$ at $\phi = 40\%$ (Pine et al.\ 2005, sign"
        r" corrected)",
        r"0.82",
    ),
}

#: Symbols in the computed columns (reproduced value, rule, reason), plain text -> TeX math,
#: matched as whole words, longest first.
SYMBOL_TEX = {
    "<f_a^inf>": r"$\langle f_a^\infty\rangle$",
    "D_x/D_x^inf": r"$D_x/D_x^\infty$",
    "|eta_vdw|/eta": r"$|\eta_\mathrm{vdW}|/\eta$",
    "eta'_ctt/eta'": r"$\eta'_\mathrm{ctt}/\eta'$",
    "(gamma0 omega)_c": r"$(\gamma_0\omega)_c$",
    "gamma0_omega^c": r"$\gamma^c_{0,\omega}$",
    "gamma0_phi^c": r"$\gamma^c_{0,\phi}$",
    "phi^-1.93": r"$\phi^{-1.93}$",
    "D/D^inf": r"$D/D^\infty$",
    "Sr^beta": r"$\mathrm{Sr}^\beta$",
    "n^-3.33": r"$n^{-3.33}$",
    "Sr_c": r"$\mathrm{Sr}_c$",
    "eta_R": r"$\eta_R$",
    "eta_r": r"$\eta_r$",
    "gamma0": r"$\gamma_0$",
    "alpha": r"$\alpha$",
    "beta": r"$\beta$",
    "omega": r"$\omega$",
    "f_a": r"$f_a$",
    "phi": r"$\phi$",
}
_SYMBOL = re.compile(
    r"(?<![\w^])("
    + "|".join(re.escape(k) for k in sorted(SYMBOL_TEX, key=len, reverse=True))
    + r")(?![\w])"
)


def tex_symbols(text: str) -> str:
    """Plain text with its symbols (:data:`SYMBOL_TEX`) as TeX math and the rest through
    :func:`tex_text`."""
    out, last = [], 0
    for match in _SYMBOL.finditer(str(text)):
        out.append(tex_text(text[last : match.start()]))
        out.append(SYMBOL_TEX[match.group(1)])
        last = match.end()
    out.append(tex_text(text[last:]))
    return "".join(out)


def claim_tex(claim: Claim, results: Results) -> tuple[str, str]:
    """(claim, published) of ``claim`` in TeX, from :data:`CLAIM_TEX`."""
    from sheared.report.claims import PUBLISHED

    if claim.key not in CLAIM_TEX:
        raise KeyError(f"claim {claim.key!r} has no entry in sheared.report.numbers.CLAIM_TEX")
    fields = {
        "<budget_phi>": f"{100 * results.budget_phi:g}"
        if not _missing(results.budget_phi)
        else "?",
        "<sr_c>": f"{PUBLISHED['Sr_c']:g}",
    }
    texts = []
    for text in CLAIM_TEX[claim.key]:
        for key, value in fields.items():
            text = text.replace(key, value)
        texts.append(text)
    return texts[0], texts[1]


def claims_table_tex(claims: Sequence[Claim], results: Results) -> str:
    """A ``tabular`` of the claims (claim, published, reproduced value +- se, status), one row
    per claim, ragged-right ``p`` columns (no package beyond LaTeX itself needed)."""
    spec = "".join(rf"p{{{w}\linewidth}}" for _, w in TABLE_COLUMNS)
    header = [rf"\raggedright\textbf{{{name}}}" for name, _ in TABLE_COLUMNS]
    rows = []
    for c in claims:
        text, published = claim_tex(c, results)
        cells = (text, published, tex_symbols(c.reproduced), tex_escape(c.status))
        rows.append([rf"\raggedright {cell}" for cell in cells])
    return _tabular(spec, header, rows)


def claims_reasons_tex(claims: Sequence[Claim], results: Results) -> str:
    """An ``itemize`` list with each claim's status, the rule that decided it and the reason
    (the numbers the rule compared), in the order of the claims table."""
    lines = [r"\begin{itemize}"]
    for c in claims:
        lines.append(
            rf"\item \textbf{{{claim_tex(c, results)[0]}}}: \emph{{{tex_escape(c.status)}}}. "
            rf"Rule: {tex_symbols(c.rule)}. Reason: {tex_symbols(c.reason)}."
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


def _interval_macros(name: str, x: float, log_se: float, half: float) -> list[str]:
    """``Num<name>`` (two significant digits), ``Num<name>LogSe`` (se of log10),
    ``Num<name>Factor`` (10^half), ``Num<name>Low``/``High`` (10^(log10 x -+ half))."""
    from sheared.report.claims import format_two

    if _missing(x, log_se, half) or x <= 0:
        shown = tex_number(format_two(x))
        return [_macro(f"Num{name}", shown)] + [
            _macro(f"Num{name}{k}", "n/a") for k in ("LogSe", "Factor", "Low", "High")
        ]
    lo, hi = 10 ** (math.log10(x) - half), 10 ** (math.log10(x) + half)
    return [
        _macro(f"Num{name}", tex_number(format_two(x))),
        _macro(f"Num{name}LogSe", f"{log_se:.2f}"),
        _macro(f"Num{name}Factor", tex_number(format_two(10**half))),
        _macro(f"Num{name}Low", tex_number(format_two(lo))),
        _macro(f"Num{name}High", tex_number(format_two(hi))),
    ]


def sr_c_macros(results: Results) -> list[str]:
    """Sr_c of the rate dependence and of the run-length law, each with the log10 interval
    its claim's status rule uses (2 se, and t se); the onset law; the grid-point note."""
    from sheared.report.claims import grid_point

    r = results
    out = _interval_macros("SrC", r.sr_c, r.sr_c_log10_se, 2 * r.sr_c_log10_se)
    g = grid_point(r.sr_c, r.sr_grid) if r.sr_c_fitted else None
    out.append(
        _macro(
            "NumSrCGridNote",
            f"on the sampled grid point $\\mathrm{{Sr}} = {g:g}$" if g is not None else "",
        )
    )
    from sheared.analysis.parameters import PAPER_SR_C

    out.append(_macro("NumPaperSrC", f"{PAPER_SR_C:g}"))
    # without a run-length product every macro exists, as n/a
    rl = r.run_length or RunLengthResults()
    t = rl.t_factor
    for tag in ("Default", "Authors"):
        x = getattr(rl, f"sr_c_{tag.lower()}")
        se = getattr(rl, f"sr_c_{tag.lower()}_log10_se")
        out += _interval_macros(f"SrC{tag}", x, se, t * se)
        out.append(_macro(f"NumPeriods{tag}", f"{getattr(rl, f'periods_{tag.lower()}'):g}"))
    for name, x, se in (
        ("OnsetExponentSr", rl.exponent_sr, rl.exponent_sr_se),
        ("OnsetExponentGamma", rl.exponent_gamma0, rl.exponent_gamma0_se),
    ):
        out.append(_macro(f"Num{name}", tex_number(format_value(x, se))))
        out.append(_macro(f"Num{name}Err", tex_number(format_uncertainty(se, x))))
    out.append(
        _macro(
            "NumOnsetPrefactor",
            tex_number(f"{10**rl.log10_prefactor:.3g}") if rl.fitted else "n/a",
        )
    )
    out += compare_macros(rl)
    from sheared.report.claims import format_two

    out += [
        _macro("NumPeriodsForPaperSrC", tex_number(format_two(rl.periods_for_paper_sr_c))),
        _macro("NumControlRuns", str(rl.control_runs)),
        _macro("NumControlContacts", str(rl.control_contacts)),
        _macro("NumControlPeriods", _count_tex(rl.control_periods)),
        _macro("NumControlMsd", tex_number(format_two(rl.control_msd_total))),
        _macro("NumOnsetConfidence", f"{100 * rl.confidence:.0f}" if rl.fitted else "n/a"),
        _macro("NumOnsetUsed", str(rl.n_used)),
        _macro("NumOnsetCensored", str(rl.n_censored)),
        _macro("NumOnsetCensoredInconsistent", str(rl.n_censored_inconsistent)),
        _macro("NumOnsetN", ", ".join(map(str, rl.n_fitted)) or "n/a"),
        _macro("NumOnsetGammaRef", f"{rl.gamma0_ref:g}"),
    ]
    return out


#: The comparison groups (phi, N) the report's text names: their macros exist whatever the
#: config lists (n/a when absent), so the report builds with any run_length.compare.
REPORTED_COMPARE_GROUPS = ((0.4, 500), (0.5, 500), (0.5, 100))


def compare_tag(phi: float, n: int) -> str:
    """The macro name part of a comparison group: ``PhiFiftyNFiveHundred`` (phi = 0.50,
    N = 500); ``PhiUnknown`` / ``NUnknown`` where the records do not say."""
    phi_part = "Unknown" if _missing(phi) else number_name(round(100 * phi, 4))
    return f"Phi{phi_part}N{count_name(n) if n else 'Unknown'}"


def compare_macros(rl: RunLengthResults) -> list[str]:
    """``NumCompare<tag><field>`` for each comparison group (tag :func:`compare_tag`; a
    second group with the same phi and N gets ``B``, ``C``, ...): its ``Phi``, ``N``, onset
    law (``OnsetExponentSr`` with ``Err``, ``OnsetPrefactor``), Sr_c at the authors' run
    length with the log10 interval of the group's own Student quantile (``SrCAuthors``,
    ``Low``, ``High``, ``Factor``, ``LogSe``) and its controls (``ControlRuns``,
    ``ControlContacts``, ``ControlPeriods``, ``ControlMsd``); and ``NumCompareGroups``. The
    groups of :data:`REPORTED_COMPARE_GROUPS` are always written, n/a when absent."""
    from sheared.report.claims import format_two
    from sheared.report.results import CompareGroupResults

    groups: dict[str, CompareGroupResults] = {}
    for g in rl.compare:
        tag = compare_tag(g.phi, g.N)
        k = 0
        while tag + ("" if k == 0 else chr(ord("A") + k)) in groups:
            k += 1
        groups[tag + ("" if k == 0 else chr(ord("A") + k))] = g
    for phi, n in REPORTED_COMPARE_GROUPS:
        groups.setdefault(compare_tag(phi, n), CompareGroupResults(label="", phi=math.nan))
    out = [_macro("NumCompareGroups", str(len(rl.compare)))]
    for tag, g in groups.items():
        name = f"Compare{tag}"
        present = bool(g.label)
        out += [
            _macro(f"Num{name}Phi", f"{g.phi:.2f}" if present and not _missing(g.phi) else "n/a"),
            _macro(f"Num{name}N", str(g.N) if present and g.N else "n/a"),
            _macro(
                f"Num{name}OnsetExponentSr",
                tex_number(format_value(g.exponent_sr, g.exponent_sr_se)),
            ),
            _macro(
                f"Num{name}OnsetExponentSrErr",
                tex_number(format_uncertainty(g.exponent_sr_se, g.exponent_sr)),
            ),
            _macro(
                f"Num{name}OnsetPrefactor",
                tex_number(f"{10**g.log10_prefactor:.3g}") if g.fitted else "n/a",
            ),
        ]
        out += _narrow_interval_macros(
            f"{name}SrCAuthors", g.sr_c_authors, g.sr_c_authors_log10_se, g.t_factor
        )
        out += [
            _macro(f"Num{name}ControlRuns", str(g.control_runs) if present else "n/a"),
            _macro(f"Num{name}ControlContacts", str(g.control_contacts) if present else "n/a"),
            _macro(f"Num{name}ControlPeriods", _count_tex(g.control_periods)),
            _macro(f"Num{name}ControlMsd", tex_number(format_two(g.control_msd_total))),
        ]
    return out


def _count_tex(x: float) -> str:
    """A count of periods as a whole number (``5000``, not ``5e+03``); n/a when missing."""
    return r"\mbox{n/a}" if _missing(x) else f"{x:.0f}"


def _narrow_interval_macros(name: str, x: float, log_se: float, t: float) -> list[str]:
    """As :func:`_interval_macros` with half-width ``t log_se``, printed with the digits
    :func:`~sheared.report.claims.interval_digits` gives (a narrow interval keeps its ends
    apart); ``LogSe`` with two significant digits."""
    from sheared.report.claims import format_significant, format_two, interval_digits

    half = t * log_se
    if _missing(x, log_se, half) or x <= 0:
        return _interval_macros(name, x, log_se, half)
    lo, hi = 10 ** (math.log10(x) - half), 10 ** (math.log10(x) + half)
    digits = interval_digits(x, lo, hi)
    return [
        _macro(f"Num{name}", tex_number(format_significant(x, digits))),
        _macro(f"Num{name}LogSe", tex_number(format_two(log_se))),
        _macro(f"Num{name}Factor", tex_number(format_significant(10**half, max(digits, 2)))),
        _macro(f"Num{name}Low", tex_number(format_significant(lo, digits))),
        _macro(f"Num{name}High", tex_number(format_significant(hi, digits))),
    ]


def _sr_tex(sr: float) -> str:
    return r"\ensuremath{\infty}" if math.isinf(sr) else f"{sr:g}"


def _first_contact_tex(run: ProtocolRun) -> str:
    return f"none in {run.periods}" if _missing(run.first_contact) else f"{run.first_contact:.0f}"


def _contact_phrase(run: ProtocolRun | None) -> str:
    """``its first contact in period P``, ``no contact in M periods``, or ``not in this
    record`` when there is no such run."""
    if run is None:
        return "not in this record"
    if _missing(run.first_contact):
        return f"no contact in {run.periods} periods"
    return f"its first contact in period {run.first_contact:.0f}"


def inertia_verdict(inf: ProtocolRun | None, over: ProtocolRun | None) -> str:
    """What the Sr = inf runs show about contacts without attraction, in words."""
    if inf is None:
        return "no inertial run without attraction was measured"
    if _missing(inf.first_contact):
        return "without attraction the inertial run stayed free of contacts too"
    if over is not None and not _missing(over.first_contact):
        return "without attraction both schemes made contacts"
    return "with inertia, contacts come without attraction"


#: a ratio differs from 1 when it is this many standard errors away
SIGNIFICANCE = 3.0


def rate_dependence_phrase(runs: Sequence[ProtocolRun]) -> str:
    """At which finite Sr the inertial runs' f_a / f_a^inf differs from 1 by more than
    :data:`SIGNIFICANCE` standard errors, in words (LaTeX)."""
    rated = sorted(
        (r for r in runs if r.name == "inertial" and math.isfinite(r.sr)),
        key=lambda r: r.sr,
        reverse=True,
    )
    known = [r for r in rated if r.active_fraction_ratio_se > 0]  # NaN compares False
    ratio = r"$f_a/f_a^\infty$"
    if not known:
        return f"the runs carry no error bar on {ratio} (no per-period $f_a$ recorded)"
    changed = [
        r
        for r in known
        if abs(r.active_fraction_ratio - 1) > SIGNIFICANCE * r.active_fraction_ratio_se
    ]
    unchanged = [r for r in known if r not in changed]

    def srs(group: Sequence[ProtocolRun]) -> str:
        return ", ".join(f"{r.sr:g}" for r in group)

    if not changed:
        return (
            f"{ratio} stays within {SIGNIFICANCE:g} standard errors of 1 at every Sr measured "
            f"({srs(known)})"
        )
    words = (
        f"{ratio} differs from 1 by more than {SIGNIFICANCE:g} standard errors at "
        f"$\\mathrm{{Sr}}$ = {srs(changed)}"
    )
    if unchanged:
        words += f" and not at {srs(unchanged)}"
    top = changed[0]
    position = known.index(top)
    if position == 0:
        return words + (
            f": the rate dependence reaches the largest Sr measured ({top.sr:g}), so its onset "
            "lies there or above"
        )
    return words + (
        f": the rate dependence sets in between $\\mathrm{{Sr}}$ = {top.sr:g} and "
        f"{known[position - 1].sr:g}"
    )


def pre_shear_verdict(fresh: ProtocolRun | None, pre: ProtocolRun | None) -> str:
    """What the Sr = inf runs show about a pre-sheared start, in words ("most": late f_a
    above one half)."""
    if pre is None or _missing(pre.active_fraction):
        return "no pre-sheared run without attraction was measured"
    share = pre.active_fraction
    if share > 0.5:
        words = "most particles of the pre-sheared start are in contact"
    elif share > 0:
        words = "some particles of the pre-sheared start are in contact"
    else:
        words = "the pre-sheared start is free of contacts"
    if not _missing(pre.first_contact) and pre.first_contact == 1:
        words += " from the first period on"
    if fresh is not None and share > 0 and _missing(fresh.first_contact):
        words += ", where the fresh start has none"
    return words


def _ratio(x: float) -> str:
    """Three significant digits (scientific outside [1e-3, 1e5)); ``n/a`` when missing."""
    return tex_number(format_value(x))


def _two(x: float) -> str:
    from sheared.report.claims import format_two

    return tex_number(format_two(x))


def _span(values: Sequence[float], fmt: Any = "{:g}".format) -> str:
    """``a`` if all values are equal, else ``min--max``; ``n/a`` if there are none."""
    if not values:
        return r"\mbox{n/a}"
    lo, hi = fmt(min(values)), fmt(max(values))
    return lo if lo == hi else f"{lo}--{hi}"


def inertia_table_tex(runs: Sequence[ProtocolRun]) -> str:
    """A ``tabular`` of the inertia runs, one row per (scheme, Sr): first contact, late f_a
    and D with their ratios to the Sr = inf run of the same scheme, eta''."""
    if not runs:
        return r"\mbox{n/a}"
    header = [
        r"\textbf{scheme}",
        r"\textbf{Sr}",
        r"\textbf{first contact}",
        r"$f_a$",
        r"$f_a/f_a^\infty$",
        r"$D$ ($a_1^2$/period)",
        r"$D/D^\infty$",
        r"$\eta''$",
    ]
    rows = [
        [
            tex_escape(r.name),
            _sr_tex(r.sr),
            _first_contact_tex(r),
            _two(r.active_fraction),
            _ratio(r.active_fraction_ratio),
            _two(r.diffusivity),
            _ratio(r.diffusivity_ratio),
            _two(r.eta_double_prime),
        ]
        for r in runs
    ]
    return _tabular("llrrrrrr", header, rows)


def pre_shear_table_tex(runs: Sequence[ProtocolRun]) -> str:
    """A ``tabular`` of the pre-shear runs, one row per (Sr, start): pre-shear strain, periods
    simulated, first contact and late f_a."""
    if not runs:
        return r"\mbox{n/a}"
    header = [
        r"\textbf{Sr}",
        r"\textbf{start}",
        r"\textbf{pre-shear strain}",
        r"\textbf{periods}",
        r"\textbf{first contact}",
        r"$f_a$",
    ]
    order = sorted(runs, key=lambda r: (-r.sr, r.pre_shear_strain))
    rows = [
        [
            _sr_tex(r.sr),
            tex_escape(r.name),
            f"{r.pre_shear_strain:g}",
            str(r.periods),
            _first_contact_tex(r),
            _two(r.active_fraction),
        ]
        for r in order
    ]
    return _tabular("llrrrr", header, rows)


def protocol_macros(p: ProtocolResults | None) -> list[str]:
    """The inertia (``NumInertia*``, ``NumOverdamped*``, ``RunInertiaTable``) and pre-shear
    (``NumPreShear*``, ``RunPreShearTable``) numbers of the report; every macro exists,
    ``n/a`` where a measurement is absent."""
    p = p or ProtocolResults()
    na = r"\mbox{n/a}"
    inertial = [r for r in p.inertia if r.name == "inertial"]
    finite = [r for r in inertial if math.isfinite(r.sr)]

    def control(runs: Sequence[ProtocolRun], name: str) -> ProtocolRun | None:
        return next((r for r in runs if r.name == name and math.isinf(r.sr)), None)

    inf = control(p.inertia, "inertial")
    over = control(p.inertia, "overdamped")
    contacts = [r.first_contact for r in inertial if not _missing(r.first_contact)]
    fa_ratios = [r.active_fraction_ratio for r in finite if not _missing(r.active_fraction_ratio)]
    d_ratios = [r.diffusivity_ratio for r in finite if not _missing(r.diffusivity_ratio)]
    out = [
        _macro("NumInertiaSt", f"{p.inertia_st:g}" if not _missing(p.inertia_st) else na),
        _macro("NumInertiaN", f"{p.inertia_n:g}" if not _missing(p.inertia_n) else na),
        _macro("NumInertiaPeriods", _span([r.periods for r in inertial])),
        _macro("NumInertiaRuns", str(len(inertial))),
        _macro("NumInertiaRunsContact", str(len(contacts))),
        _macro("NumInertiaFirstContactMin", f"{min(contacts):.0f}" if contacts else na),
        _macro("NumInertiaFirstContactMax", f"{max(contacts):.0f}" if contacts else na),
        _macro("NumInertiaFirstContactInf", _contact_phrase(inf)),
        _macro("NumInertiaSrMin", f"{min(r.sr for r in finite):g}" if finite else na),
        _macro("NumInertiaSrMax", f"{max(r.sr for r in finite):g}" if finite else na),
        _macro("NumInertiaFaInf", _two(inf.active_fraction) if inf else na),
        _macro("NumInertiaDinf", _two(inf.diffusivity) if inf else na),
        _macro("NumInertiaEtaDoublePrime", _two(inf.eta_double_prime) if inf else na),
        _macro("NumOverdampedDinf", _two(over.diffusivity) if over else na),
        _macro("NumOverdampedEtaDoublePrime", _two(over.eta_double_prime) if over else na),
        _macro("NumOverdampedFirstContactInf", _contact_phrase(over)),
        _macro("RunInertiaVerdict", inertia_verdict(inf, over)),
        _macro("NumInertiaFaRatioMin", _ratio(min(fa_ratios)) if fa_ratios else na),
        _macro("NumInertiaFaRatioMax", _ratio(max(fa_ratios)) if fa_ratios else na),
        _macro("NumInertiaDRatioMin", _ratio(min(d_ratios)) if d_ratios else na),
        _macro("NumInertiaDRatioMax", _ratio(max(d_ratios)) if d_ratios else na),
        _macro("RunInertiaTable", inertia_table_tex(p.inertia)),
        _macro("RunInertiaRateDependence", rate_dependence_phrase(p.inertia)),
    ]
    fresh = control(p.pre_shear, "fresh")
    pre = control(p.pre_shear, "pre-sheared")
    srs = sorted({r.sr for r in p.pre_shear}, reverse=True)
    note = {
        "": "not measured",
        "partial": "a partial record: the benchmark stopped for time, and the quantities it "
        "did not record are n/a",
        "pre_shear.py": "the benchmark's result",
    }.get(p.pre_shear_format, tex_escape(p.pre_shear_format))
    out += [
        _macro(
            "NumPreShearStrain",
            f"{p.pre_shear_strain:g}" if not _missing(p.pre_shear_strain) else na,
        ),
        _macro("NumPreShearN", f"{p.pre_shear_n:g}" if not _missing(p.pre_shear_n) else na),
        _macro("NumPreShearSr", ", ".join(_sr_tex(x) for x in srs) if srs else na),
        _macro("NumPreShearFaFreshInf", _two(fresh.active_fraction) if fresh else na),
        _macro("NumPreShearFaPreInf", _two(pre.active_fraction) if pre else na),
        _macro("NumPreShearFirstContactFreshInf", _contact_phrase(fresh)),
        _macro("NumPreShearFirstContactPreInf", _contact_phrase(pre)),
        _macro("RunPreShearVerdict", pre_shear_verdict(fresh, pre)),
        _macro("NumPreShearPeriodsPreInf", str(pre.periods) if pre else na),
        _macro("RunPreShearRecord", note),
        _macro("RunPreShearTable", pre_shear_table_tex(p.pre_shear)),
    ]
    return out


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
            _macro(f"Claim{c.key}Text", claim_tex(c, results)[0]),
            _macro(f"Claim{c.key}Published", claim_tex(c, results)[1]),
            _macro(f"Claim{c.key}Value", tex_number(format_value(c.value, c.uncertainty))),
            _macro(
                f"Claim{c.key}Uncertainty", tex_number(format_uncertainty(c.uncertainty, c.value))
            ),
            _macro(f"Claim{c.key}Reproduced", tex_symbols(c.reproduced)),
            _macro(f"Claim{c.key}Status", tex_escape(c.status)),
            _macro(f"Claim{c.key}Rule", tex_symbols(c.rule)),
            _macro(f"Claim{c.key}Reason", tex_symbols(c.reason)),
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
    out += sr_c_macros(results)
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
    out += protocol_macros(results.protocol_effects)
    out.append(_macro("ClaimsTable", claims_table_tex(claims, results)))
    out.append(_macro("ClaimsReasons", claims_reasons_tex(claims, results)))
    return "\n".join(out) + "\n"
