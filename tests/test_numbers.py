"""The claims table: statuses from known inputs, the numbers.tex format, the CLI."""

from __future__ import annotations

import csv
import json
import math
import re
from dataclasses import replace
from pathlib import Path

import pytest

from sheared.report.claims import (
    NOT_REPRODUCED,
    NOT_TESTABLE,
    REPRODUCED,
    Claim,
    compare,
    evaluate_claims,
    format_significant,
    format_two,
    format_uncertainty,
    format_value,
    interval_digits,
    threshold,
)
from sheared.report.claims_csv import write_claims_csv
from sheared.report.numbers import (
    REPORTED_COMPARE_GROUPS,
    compare_macros,
    compare_tag,
    count_name,
    number_name,
    numbers_tex,
    tex_escape,
    tex_number,
    tex_text,
)
from sheared.report.results import CompareGroupResults, Results, RunLengthResults


def run_length_like(**changes) -> RunLengthResults:
    """A run-length law whose Sr_c at the authors' 5000 periods is the paper's 100."""
    base = RunLengthResults(
        fitted=True,
        exponent_sr=1.0,
        exponent_sr_se=0.05,
        exponent_gamma0=1.0,
        exponent_gamma0_se=0.1,
        log10_prefactor=math.log10(50.0),
        log10_prefactor_se=0.05,
        t_factor=2.5,
        confidence=0.95,
        gamma0_ref=0.05,
        n_used=6,
        n_censored=1,
        periods_default=80,
        periods_authors=5000,
        sr_c_default=1.6,
        sr_c_default_log10_se=0.05,
        sr_c_default_low=1.2,
        sr_c_default_high=2.1,
        sr_c_authors=100.0,
        sr_c_authors_log10_se=0.1,
        sr_c_authors_low=56.0,
        sr_c_authors_high=178.0,
        n_fitted=(100,),
        compare=(SEED_PHI04, SEED_PHI05),
    )
    return replace(base, **changes)


#: comparison groups: the authors' phi = 0.40 seed (Sr_c 21 at 5000 periods, t = 2.5) and the
#: phi = 0.50 seed (Sr_c 1660, t = 12.7, se 0.002: [1570, 1760])
SEED_PHI04 = CompareGroupResults(
    label="phi = 0.40, N = 500, authors' seed",
    phi=0.4,
    N=500,
    fitted=True,
    exponent_sr=1.0,
    exponent_sr_se=0.001,
    log10_prefactor=math.log10(238.0),
    t_factor=2.5,
    sr_c_authors=21.0,
    sr_c_authors_log10_se=0.001,
    control_runs=2,
    control_periods=5000.0,
)
SEED_PHI05 = CompareGroupResults(
    label="phi = 0.50, N = 500, authors' seed",
    phi=0.5,
    N=500,
    fitted=True,
    exponent_sr=0.995,
    exponent_sr_se=0.0015,
    log10_prefactor=math.log10(3.11),
    t_factor=12.7,
    sr_c_authors=1660.0,
    sr_c_authors_log10_se=0.002,
    control_runs=1,
    control_periods=5000.0,
)


def paper_like(**changes) -> Results:
    """Results as the paper reports them, with measured (non-synthetic) experiments."""
    base = Results(
        sr_c=100.0,
        sr_c_log10_se=0.1,
        sr_c_used=100.0,
        sr_c_fitted=True,
        alpha={0.4: (0.3, 0.02), 0.5: (0.15, 0.02)},
        ss_slope={0.4: (0.005, 0.01)},
        vdw_share=0.001,
        vdw_share_se=0.0005,
        ctt_share_os=0.01,
        ctt_share_os_se=0.005,
        budget_phi=0.4,
        dnorm_slope=-0.8,
        dnorm_slope_se=0.1,
        beta=-0.41,
        beta_se=0.03,
        pn_exponent=-3.3,
        pn_exponent_se=0.1,
        pn_n_tail=500,
        hamaker=4.07e-19,
        hamaker_se=0.3e-19,
        onset_rate=94.0,
        onset_rate_se=5.0,
        tau_a=1.06,
        experiment_synthetic=False,
        gamma0_omega_c=18.8,
        gamma0_omega_c_se=1.0,
        gamma0_phi_c=0.82,
        window_volume=7.8,
        run_length=run_length_like(),
    )
    return replace(base, **changes)


def statuses(results: Results) -> dict[str, str]:
    return {c.key: c.status for c in evaluate_claims(results)}


def test_the_paper_itself_reproduces_except_the_calibration_input():
    got = statuses(paper_like())
    assert got.pop("GammaPhiC") == NOT_TESTABLE
    assert set(got.values()) == {REPRODUCED}, got
    assert len(evaluate_claims(paper_like())) == 12


def test_synthetic_experiments_make_a_and_gamma0_omega_not_testable():
    got = statuses(paper_like(experiment_synthetic=True))
    assert got["Hamaker"] == NOT_TESTABLE and got["GammaOmegaC"] == NOT_TESTABLE
    assert got["SrC"] == REPRODUCED  # simulation claims are unaffected


@pytest.mark.parametrize(
    ("changes", "key", "expected"),
    [
        ({"sr_c": 1.0}, "SrC", NOT_REPRODUCED),
        ({"sr_c_fitted": False, "sr_c": math.nan}, "SrC", NOT_TESTABLE),
        ({"sr_c_log10_se": math.nan}, "SrC", NOT_TESTABLE),
        ({"sr_c_log10_se": 0.8}, "SrC", NOT_TESTABLE),  # too imprecise
        ({"sr_c_fitted": False}, "Hamaker", NOT_TESTABLE),
        ({"hamaker": 4e-17}, "Hamaker", NOT_REPRODUCED),
        ({"beta": -0.9}, "Beta", NOT_REPRODUCED),
        ({"beta": math.nan, "beta_se": math.nan}, "Beta", NOT_TESTABLE),
        ({"pn_exponent": -2.0}, "PnExponent", NOT_REPRODUCED),
        ({"vdw_share": 0.2, "vdw_share_se": 0.01}, "VdwInvisible", NOT_REPRODUCED),
        ({"ctt_share_os": 0.3}, "OsContactVanishing", NOT_REPRODUCED),
        ({"ss_slope": {0.4: (-0.3, 0.01)}}, "SsRateIndependent", NOT_REPRODUCED),
        ({"ss_slope": {}}, "SsRateIndependent", NOT_TESTABLE),
        ({"alpha": {0.4: (0.1, 0.01), 0.5: (0.3, 0.01)}}, "AlphaPositiveMaxForty", NOT_REPRODUCED),
        ({"alpha": {0.4: (0.3, 0.02), 0.5: (-0.2, 0.02)}}, "AlphaPositiveMaxForty", NOT_REPRODUCED),
        ({"alpha": {0.4: (0.3, 0.2), 0.5: (0.2, 0.2)}}, "AlphaPositiveMaxForty", NOT_TESTABLE),
        ({"alpha": {0.4: (0.3, 0.02)}}, "AlphaPositiveMaxForty", NOT_TESTABLE),
        ({"dnorm_slope": 0.0, "dnorm_slope_se": 0.01}, "DivergeBelowSrC", NOT_REPRODUCED),
        ({"beta": -0.15, "beta_se": 0.1}, "DivergeBelowSrC", NOT_TESTABLE),
        ({"gamma0_omega_c": 25.0}, "GammaOmegaC", NOT_REPRODUCED),
    ],
)
def test_a_changed_result_changes_its_status(changes, key, expected):
    claim = next(c for c in evaluate_claims(paper_like(**changes)) if c.key == key)
    assert claim.status == expected, claim.reason
    assert claim.reason


@pytest.mark.parametrize(
    ("changes", "expected", "why"),
    [
        ({}, REPRODUCED, "<= tol + t se"),
        # 10^(2 - 0.5 - 2.5 x 0.1) = 17.8 is the edge of tol + t se
        ({"sr_c_authors": 18.5}, REPRODUCED, "<= tol + t se"),
        ({"sr_c_authors": 17.0}, NOT_REPRODUCED, "> tol + t se"),
        ({"sr_c_authors": 17.0, "t_factor": 3.0}, REPRODUCED, "<= tol + t se"),
        ({"sr_c_authors_log10_se": 0.6}, NOT_TESTABLE, "too imprecise"),
        ({"fitted": False, "note": "needs at least 3"}, NOT_TESTABLE, "not fitted"),
        ({"n_censored_inconsistent": 1}, NOT_TESTABLE, "contradicted"),
    ],
)
def test_sr_c_at_the_authors_run_length(changes, expected, why):
    r = paper_like(run_length=run_length_like(**changes))
    claim = next(c for c in evaluate_claims(r) if c.key == "SrCAuthors")
    assert claim.status == expected, claim.reason
    assert why in claim.reason
    if r.run_length.fitted:
        x, se, t = (
            r.run_length.sr_c_authors,
            r.run_length.sr_c_authors_log10_se,
            r.run_length.t_factor,
        )
        # the printed interval is the one the rule used
        lo, hi = 10 ** (math.log10(x) - t * se), 10 ** (math.log10(x) + t * se)
        assert f"[{format_two(lo)}, {format_two(hi)}]" in claim.reproduced


def test_sr_c_authors_without_a_product_is_not_testable():
    claim = next(c for c in evaluate_claims(paper_like(run_length=None)) if c.key == "SrCAuthors")
    assert claim.status == NOT_TESTABLE and "no run-length product" in claim.reason


def test_sr_c_row_prints_its_log10_interval_and_grid_point():
    claim = next(
        c for c in evaluate_claims(paper_like(sr_c=1.0, sr_grid=(0.3, 1.0, 3.0))) if c.key == "SrC"
    )
    # 2 se in log10: a factor 10^0.2 = 1.6 either way
    assert claim.reproduced.startswith("1.0 [0.63, 1.6] (factor 1.6 either way")
    assert "on the grid point Sr = 1" in claim.reproduced
    assert "sits exactly on the sampled Sr = 1" in claim.reason
    assert claim.uncertainty == 0.1  # the se of log10 Sr_c
    off = next(
        c for c in evaluate_claims(paper_like(sr_c=1.3, sr_grid=(0.3, 1.0, 3.0))) if c.key == "SrC"
    )
    assert "grid point" not in off.reproduced


def test_format_two():
    assert [format_two(x) for x in (100.0, 158.5, 99.6, 0.631, 1.0, 2.5e-5, math.nan)] == [
        "100",
        "160",
        "100",
        "0.63",
        "1.0",
        "2.5e-5",
        "n/a",
    ]


def test_compare_rule():
    assert compare(1.05, 0.01, 1.0, 0.1)[0] == REPRODUCED
    assert compare(1.25, 0.01, 1.0, 0.1)[0] == NOT_REPRODUCED
    assert compare(1.25, 0.1, 1.0, 0.1)[0] == REPRODUCED  # within tol + 2 se
    assert compare(1.25, 0.2, 1.0, 0.1)[0] == NOT_TESTABLE  # se > tol
    assert compare(math.nan, 0.1, 1.0, 0.1)[0] == NOT_TESTABLE


def test_threshold_rule():
    assert threshold(-0.5, 0.1, -0.1, "below")[0] == REPRODUCED
    assert threshold(0.2, 0.1, -0.1, "below")[0] == NOT_REPRODUCED
    assert threshold(-0.15, 0.1, -0.1, "below")[0] == NOT_TESTABLE
    assert threshold(0.3, 0.1, 0.0, "above")[0] == REPRODUCED
    assert threshold(-0.3, 0.1, 0.0, "above")[0] == NOT_REPRODUCED
    with pytest.raises(ValueError):
        threshold(0.0, 0.1, 0.0, "sideways")


def test_claim_rejects_unknown_status_and_bad_key():
    with pytest.raises(ValueError, match="unknown status"):
        Claim("Ok", "c", "p", 1.0, 0.1, "r", "maybe", "rule", "reason")
    with pytest.raises(ValueError, match="letters only"):
        Claim("Sr_c", "c", "p", 1.0, 0.1, "r", REPRODUCED, "rule", "reason")


def test_number_formatting():
    assert format_value(0.3456, 0.021) == "0.346"
    assert format_uncertainty(0.2, 0.3) == "0.20"
    assert format_value(4.07e-19, 0.3e-19) == "4.07e-19"
    assert format_uncertainty(0.3e-19, 4.07e-19) == "0.30e-19"
    assert format_value(math.nan) == "n/a"
    assert number_name(40) == "Forty" and number_name(42.5) == "FortyTwoPointFive"
    assert number_name(5) == "Five"


def test_tex_escape():
    assert tex_escape("5% of a_1 & ~x^2 {y} #1 <= 1 +- 2 -> <x>") == (
        r"5\% of a\_1 \& $\sim$x\textasciicircum{}2 \{y\} \#1 $\le$ 1 $\pm$ 2 $\to$ "
        r"\textless{}x\textgreater{}"
    )
    assert tex_text("A ~ 4e-19 J, 1.3e-16 +- 1.0e-16") == (
        r"A $\sim$ $4\times10^{-19}$ J, $1.3\times10^{-16}$ $\pm$ $1.0\times10^{-16}$"
    )
    assert tex_number("1.3e-16") == r"\ensuremath{1.3\times10^{-16}}"
    assert tex_number("-0.08") == r"\ensuremath{-0.08}" and tex_number("0.30") == "0.30"
    assert tex_number("n/a") == r"\mbox{n/a}"


MACRO = re.compile(r"^\\newcommand\{\\([A-Za-z]+)\}\{(.*)\}$", re.DOTALL)


def _macros(text: str) -> dict[str, str]:
    body = [line for line in text.split("\n") if line and not line.startswith("%")]
    # the claims table spans lines joined by "%\n"; rejoin them
    joined = "\n".join(body).replace("%\n", "")
    out = {}
    for line in joined.split("\n"):
        match = MACRO.match(line)
        assert match, f"not a \\newcommand line: {line!r}"
        name, value = match.groups()
        assert name not in out, f"macro {name} defined twice"
        depth = 0
        for ch, prev in zip(value, " " + value, strict=False):
            if prev == "\\":
                continue
            depth += {"{": 1, "}": -1}.get(ch, 0)
            assert depth >= 0, f"unbalanced braces in {name}"
        assert depth == 0, f"unbalanced braces in {name}"
        out[name] = value
    return out


def test_numbers_tex_format():
    results = paper_like()
    claims = evaluate_claims(results)
    text = numbers_tex(
        claims, results, config_sha256="0" * 64, run_summary={"N": 500}, inputs=["a.nc"]
    )
    assert text.startswith("% Generated by `sheared numbers`")
    assert "% input: a.nc\n" in text
    macros = _macros(text)
    for c in claims:
        for suffix in ("Text", "Published", "Value", "Uncertainty", "Status", "Rule", "Reason"):
            assert f"Claim{c.key}{suffix}" in macros
        assert macros[f"Claim{c.key}Status"] == c.status
    # log10 se 0.1: the 2-se interval is a factor 10^0.2 = 1.6 either way
    assert macros["NumSrC"] == "100"
    assert macros["NumSrCLow"] == "63" and macros["NumSrCHigh"] == "160"
    assert macros["NumSrCFactor"] == "1.6" and macros["NumSrCLogSe"] == "0.10"
    assert macros["NumSrCAuthors"] == "100" and macros["NumSrCAuthorsHigh"] == "180"
    assert macros["NumPeriodsAuthors"] == "5000" and macros["NumOnsetN"] == "100"
    assert macros["NumAlphaPhiForty"] == "0.300" and macros["NumAlphaPhiFiftyErr"] == "0.020"
    assert macros["RunN"] == "500" and macros["ConfigSha"] == "0" * 64
    assert macros["NumClaims"] == "12" and macros["NumClaimsNotTestable"] == "1"
    assert macros["ClaimsTable"].startswith(r"\begin{tabular}")
    assert "nan" not in text.lower().replace("n/a", "")


def test_claims_csv_round_trip(tmp_path):
    claims = evaluate_claims(paper_like())
    path = write_claims_csv(claims, tmp_path / "claims.csv")
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["key"] for r in rows] == [c.key for c in claims]
    assert {r["status"] for r in rows} <= {REPRODUCED, NOT_REPRODUCED, NOT_TESTABLE}


def test_numbers_cli_on_the_synthetic_sweep(products, tmp_path, capsys):
    from sheared.cli import main

    out = tmp_path / "paper" / "numbers.tex"
    argv = ["numbers", "-o", str(out), "--claims-csv", str(tmp_path / "claims.csv")]
    for key, name in (
        ("rheology", "rheology"),
        ("microstructure", "micro_fits"),
        ("hamaker", "hamaker"),
        ("phase-diagram", "phase_diagram"),
        ("budget", "budget"),
    ):
        argv += [f"--{key}", str(products[name])]
    # the committed inertia and pre-shear results the default config names (protocol_effects)
    from sheared.analysis.protocol_effects import protocol_effects_product
    from sheared.config import load_yaml
    from sheared.netcdf import write_dataset

    repo = Path(__file__).resolve().parents[1]
    files = {k: repo / v for k, v in load_yaml(repo / "config.yaml")["protocol_effects"].items()}
    protocol = write_dataset(
        protocol_effects_product(files["inertia"], files["pre_shear"]),
        tmp_path / "protocol_effects.nc",
    )
    argv += ["--protocol-effects", str(protocol)]
    assert main(argv) == 0
    macros = _macros(out.read_text())
    inertia = json.loads(files["inertia"].read_text())
    inertial = [r for r in inertia["runs"] if r["name"] == "inertial"]
    assert macros["NumInertiaRuns"] == str(len(inertial))
    assert macros["NumInertiaSt"] == f"{inertia['St']:g}"
    partial = "runs" not in json.loads(files["pre_shear"].read_text())
    assert macros["RunPreShearRecord"].startswith("a partial" if partial else "the benchmark")
    # the shipped experiments are synthetic: the claims resting on them are not testable
    assert macros["ClaimHamakerStatus"] == NOT_TESTABLE
    assert "synthetic" in macros["ClaimHamakerReason"]
    # the synthetic sweep's f_a follows Sr^-0.4 below Sr_c by construction
    assert macros["ClaimBetaStatus"] == REPRODUCED
    printed = capsys.readouterr().out
    assert "not testable" in printed and "claim" in printed


def test_per_phi_notes_read_as_words():
    from sheared.report.results import note_text

    assert note_text('{"0.4": "too few points", "0.5": "no fit"}') == (
        "phi 0.4: too few points; phi 0.5: no fit"
    )
    assert note_text("fewer than 5 distinct Sr") == "fewer than 5 distinct Sr"
    assert note_text("[1, 2]") == "[1, 2]"


def test_contact_onset_table_has_a_row_per_sr_and_a_column_per_phi():
    from sheared.report.numbers import contact_onset_table_tex

    nan = math.nan
    table = contact_onset_table_tex(
        {
            (0.4, 0.3): (1.0, 24.0, 80),
            (0.4, 1000.0): (1.0, nan, 80),
            (0.5, 0.3): (nan, nan, 80),
        }
    )
    rows = table.split(r"\tabularnewline")[1:-1]
    assert len(rows) == 2
    assert rows[0].split("&")[1:] == [" 24 ", " from the start"]
    assert "1000" in rows[1] and "none in 80" in rows[1]
    assert rows[1].rstrip().endswith("&")  # no run at phi = 0.5, Sr = 1000: an empty cell
    assert contact_onset_table_tex({}) == r"\mbox{n/a}"


def test_claims_table_typesets_symbols_and_the_csv_keeps_plain_text(tmp_path):
    import csv

    from sheared.report.numbers import CLAIM_TEX, claims_table_tex, tex_symbols

    results = Results(ss_slope={0.4: (-0.01, 0.02)}, beta=-0.41, beta_se=0.03, budget_phi=0.4)
    claims = evaluate_claims(results)
    assert {c.key for c in claims} == set(CLAIM_TEX)
    table = claims_table_tex(claims, results)
    for tex in (
        r"$\eta_R$",
        r"$\langle f_a^\infty\rangle \sim \mathrm{Sr}^\beta$",
        r"$\gamma^c_{0,\omega}$",
        r"$D_x/D_x^\infty$",
        r"$\phi = 40\%$",
    ):
        assert tex in table, tex
    for plain in ("eta\\_R", "f\\_a\\textasciicircum", "gamma0\\_omega"):
        assert plain not in table, plain
    assert tex_symbols("alpha(40%) = 0.5 +- 0.1") == r"$\alpha$(40\%) = 0.5 $\pm$ 0.1"
    path = write_claims_csv(claims, tmp_path / "claims.csv")
    rows = {row["key"]: row for row in csv.DictReader(path.open())}
    assert rows["Beta"]["claim"] == "<f_a^inf> ~ Sr^beta below Sr_c (Fig. 4b)"
    assert "$" not in path.read_text()


def test_count_names_and_compare_tags():
    assert count_name(500) == "FiveHundred" and count_name(100) == "OneHundred"
    assert count_name(50) == "Fifty" and count_name(2048) == "TwoThousandFortyEight"
    assert count_name(1000) == "OneThousand" and count_name(120_305) == (
        "OneHundredTwentyThousandThreeHundredFive"
    )
    with pytest.raises(ValueError):
        count_name(1.5)
    assert compare_tag(0.5, 500) == "PhiFiftyNFiveHundred"
    assert compare_tag(0.4, 100) == "PhiFortyNOneHundred"
    assert compare_tag(math.nan, 0) == "PhiUnknownNUnknown"


def test_narrow_intervals_keep_their_ends_apart():
    # the rounding step is at most a tenth of the interval's width (2 to 4 digits)
    assert interval_digits(100.0, 56.0, 178.0) == 2
    assert interval_digits(1664.0, 1570.0, 1763.0) == 3
    assert interval_digits(21.01, 20.89, 21.12) == 4
    assert format_significant(1663.67, 3) == "1660" and format_significant(21.0085, 4) == "21.01"
    assert format_significant(1.23e-7, 3) == "1.23e-7"


def test_each_comparison_group_gets_its_macros_with_its_own_interval():
    macros = _macros("\n".join(compare_macros(run_length_like())))
    assert macros["NumCompareGroups"] == "2"
    a, b = "NumComparePhiFortyNFiveHundred", "NumComparePhiFiftyNFiveHundred"
    assert macros[f"{a}Phi"] == "0.40" and macros[f"{b}Phi"] == "0.50"
    assert macros[f"{b}N"] == "500"
    assert macros[f"{b}OnsetPrefactor"] == "3.11" and macros[f"{a}OnsetPrefactor"] == "238"
    assert macros[f"{b}OnsetExponentSr"] == "0.9950" and macros[f"{b}OnsetExponentSrErr"] == (
        "0.0015"
    )
    # phi = 0.50 seed: 10^(log10 1660 -+ 12.7 x 0.002) = [1570, 1760], the group's own t
    assert macros[f"{b}SrCAuthors"] == "1660"
    assert macros[f"{b}SrCAuthorsLow"] == "1570" and macros[f"{b}SrCAuthorsHigh"] == "1760"
    # phi = 0.40 seed: t = 2.5, se 0.001: [20.88, 21.12]
    assert macros[f"{a}SrCAuthors"] == "21.00"
    assert macros[f"{a}SrCAuthorsLow"] == "20.88" and macros[f"{a}SrCAuthorsHigh"] == "21.12"
    assert macros[f"{a}ControlRuns"] == "2" and macros[f"{a}ControlPeriods"] == "5000"
    # a group the report names but the product lacks: n/a, so the report still builds
    c = "NumComparePhiFiftyNOneHundred"
    assert macros[f"{c}SrCAuthors"] == r"\mbox{n/a}" and macros[f"{c}Phi"] == "n/a"
    assert macros[f"{c}ControlRuns"] == "n/a"
    assert {compare_tag(phi, n) for phi, n in REPORTED_COMPARE_GROUPS} == {
        "PhiFortyNFiveHundred",
        "PhiFiftyNFiveHundred",
        "PhiFiftyNOneHundred",
    }


def test_two_groups_at_one_phi_and_n_get_distinct_macros():
    twin = replace(SEED_PHI05, label="phi = 0.50, N = 500, random packing", sr_c_authors=20.0)
    macros = _macros("\n".join(compare_macros(run_length_like(compare=(SEED_PHI05, twin)))))
    assert macros["NumComparePhiFiftyNFiveHundredSrCAuthors"] == "1660"
    assert macros["NumComparePhiFiftyNFiveHundredBSrCAuthors"] == "20.0"


def test_sr_c_authors_row_names_each_comparison_group_and_keeps_its_rule():
    claim = next(c for c in evaluate_claims(paper_like()) if c.key == "SrCAuthors")
    assert claim.status == REPRODUCED  # the rule: the workflow's own law (Sr_c = 100)
    assert "phi = 0.50, N = 500, authors' seed: M_on ~ 3.11 Sr^0.995" in claim.reason
    assert "Sr_c = 1660 [1570, 1760]" in claim.reason
    assert "Sr_c = 21.00 [20.88, 21.12]" in claim.reason
    # the comparison groups do not change the status
    far = replace(SEED_PHI04, sr_c_authors=1e4)
    other = next(
        c
        for c in evaluate_claims(paper_like(run_length=run_length_like(compare=(far,))))
        if c.key == "SrCAuthors"
    )
    assert other.status == REPRODUCED and other.value == claim.value
    unfitted = replace(SEED_PHI05, fitted=False, note="needs at least 3", sr_c_authors=math.nan)
    row = next(
        c
        for c in evaluate_claims(paper_like(run_length=run_length_like(compare=(unfitted,))))
        if c.key == "SrCAuthors"
    )
    assert "phi = 0.50, N = 500, authors' seed: no law (needs at least 3)" in row.reason
