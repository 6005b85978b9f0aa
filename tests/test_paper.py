"""The LaTeX report: every macro that paper/reproduction.tex takes from numbers.tex is one the
generator writes, whatever the data; `sheared paper` says which Debian packages to install when
latexmk is missing; and, where latexmk is installed, the report builds without warnings, leaves
no file beside its source and no PDF after a failed build."""

from __future__ import annotations

import math
import re
import shutil
from pathlib import Path

import pytest

from sheared.cli import main
from sheared.config import load_yaml
from sheared.report.claims import evaluate_claims
from sheared.report.cli import _summary
from sheared.report.latex import DEBIAN_PACKAGES, INSTALL_HINT, LatexError, build_pdf
from sheared.report.numbers import TABLE_COLUMNS, numbers_tex
from sheared.report.results import Results

#: Every macro numbers.tex defines starts with one of these (checked below), so a macro of the
#: report with one of them must come from the generator.
GENERATED_PREFIXES = ("Config", "Run", "Claim", "Num", "Experiment")
DEFINED = re.compile(r"^\\newcommand\{\\([A-Za-z]+)\}", re.M)
USED = re.compile(r"\\([A-Za-z]+)")
needs_latexmk = pytest.mark.skipif(shutil.which("latexmk") is None, reason="needs latexmk")

FITTED = Results(
    sr_c=0.3,
    sr_c_log10_se=0.2,
    sr_c_used=0.3,
    sr_c_fitted=True,
    alpha={0.4: (0.3, 0.02), 0.5: (0.15, 0.02)},
    ss_slope={0.4: (-0.03, 0.017)},
    vdw_share=0.044,
    vdw_share_se=0.0066,
    ctt_share_os=0.16,
    ctt_share_os_se=0.002,
    budget_phi=0.4,
    dnorm_slope=-2.65,
    dnorm_slope_se=0.19,
    beta=-0.079,
    beta_se=0.051,
    pn_exponent=-2.78,
    pn_exponent_se=0.17,
    pn_n_tail=125,
    hamaker=1.27e-16,
    hamaker_se=1.02e-16,
    onset_rate=94.0,
    onset_rate_se=5.0,
    tau_a=1.06,
    experiment_synthetic=True,
    gamma0_omega_c=17.7,
    gamma0_omega_c_se=7.9,
    gamma0_phi_c=0.82,
    window_volume=12.6,
)
#: Nothing could be fitted (the worst case of a tiny run): only unconditional macros exist.
UNFITTED = Results(
    gamma0_phi_c=0.82,
    notes={
        "alpha_notes": '{"0.4": "|eta*| at phi = 0.4: power-law fit needs at least 3 points in '
        '[None, 0.29999999999999993], got 2"}',
        "Sr_c_note": "fewer than 5 distinct Sr",
    },
)


def _config(repo_root: Path, name: str) -> dict:
    return {} if name == "none" else load_yaml(repo_root / name)


def _numbers(results: Results, config: dict) -> str:
    return numbers_tex(
        evaluate_claims(results),
        results,
        config_sha256="0" * 64,
        run_summary=_summary(config),
    )


def _report_macros(repo_root: Path) -> set[str]:
    text = (repo_root / "paper" / "reproduction.tex").read_text()
    text = re.sub(r"(?<!\\)%.*", "", text)  # comments
    assert r"\input{numbers.tex}" in text
    return {m for m in USED.findall(text) if m.startswith(GENERATED_PREFIXES)}


@pytest.mark.parametrize("results", [FITTED, UNFITTED], ids=["fitted", "unfitted"])
@pytest.mark.parametrize("config", ["workflow/configs/ci.yaml", "config.yaml", "none"])
def test_every_numbers_macro_of_the_report_is_generated(repo_root, results, config):
    defined = set(DEFINED.findall(_numbers(results, _config(repo_root, config))))
    assert all(name.startswith(GENERATED_PREFIXES) for name in defined), sorted(
        n for n in defined if not n.startswith(GENERATED_PREFIXES)
    )
    used = _report_macros(repo_root)
    assert len(used) > 20, "the report uses hardly any generated number"
    assert not used - defined, f"used by reproduction.tex, not written: {sorted(used - defined)}"


def test_the_report_types_no_result_by_hand(repo_root):
    """Numbers in the text are only the paper's reference and the claims' conditions."""
    text = (repo_root / "paper" / "reproduction.tex").read_text()
    body = text[text.index(r"\begin{document}") :]
    body = re.sub(r"(?<!\\)%.*", "", body)
    body = re.sub(r"\\(?:ref|label|includegraphics(?:\[[^]]*\])?)\{[^}]*\}", "", body)
    numbers = re.findall(r"(?<![\w.])\d+(?:\.\d+)?", body)
    # Phys. Rev. Fluids 6 (2021); the paper's Figs. 1-5; omega = 5 rad/s (a claim's condition);
    # 0.75ex, 0.8 and 0.85 textwidth; 2s in the status rules; gamma^c_{0,omega}
    allowed = {"6", "2021", "0", "1", "2", "3", "4", "5", "0.75", "0.8", "0.85"}
    assert set(numbers) <= allowed, sorted(set(numbers) - allowed)


def test_claims_table_has_one_row_per_claim_and_fits_the_page():
    claims = evaluate_claims(FITTED)
    text = _numbers(FITTED, {})
    body = text[text.index(r"\newcommand{\ClaimsTable}") : text.index(r"\end{tabular}")]
    rows = body.split(r"\tabularnewline")[1:-1]  # after the header, before the last \hline
    assert len(rows) == len(claims)
    for row, claim in zip(rows, claims, strict=True):
        assert len(re.findall(r"(?<!\\)&", row)) == len(TABLE_COLUMNS) - 1
        assert claim.status in row
    assert r"$\pm$" in body  # reproduced value +- its uncertainty
    # A4 with 2 cm margins: \linewidth = 483.7 pt; 2 (columns - 1) gaps of \tabcolsep = 6 pt
    linewidth = 483.7
    width = sum(w for _, w in TABLE_COLUMNS) * linewidth + 2 * (len(TABLE_COLUMNS) - 1) * 6.0
    assert width <= linewidth


def test_numbers_read_the_same_in_math_and_text(repo_root):
    text = _numbers(FITTED, _config(repo_root, "workflow/configs/ci.yaml"))
    macros = dict(re.findall(r"^\\newcommand\{\\([A-Za-z]+)\}\{(.*)\}$", text, re.M))
    assert macros["NumHamaker"] == r"\ensuremath{1.3\times10^{-16}}"
    assert macros["NumBeta"] == r"\ensuremath{-0.079}"
    assert macros["NumSrC"] == "0.30"
    assert macros["ExperimentData"] == "synthetic"
    assert macros["RunN"] == "50" and macros["RunNumOscillatory"] == "14"
    unfitted = dict(
        re.findall(r"^\\newcommand\{\\([A-Za-z]+)\}\{(.*)\}$", _numbers(UNFITTED, {}), re.M)
    )
    assert unfitted["NumBeta"] == r"\mbox{n/a}" and unfitted["RunN"] == "n/a"
    assert math.isnan(UNFITTED.beta)


def test_paper_without_latexmk_names_the_debian_packages(repo_root, tmp_path, monkeypatch, capsys):
    empty = tmp_path / "bin"
    empty.mkdir()
    monkeypatch.setenv("PATH", str(empty))
    out = tmp_path / "paper" / "reproduction.pdf"
    out.parent.mkdir()
    out.write_bytes(b"%PDF stale")  # an earlier build's PDF must not survive a failed one
    log = tmp_path / "paper.log"
    source = repo_root / "paper" / "reproduction.tex"
    assert main(["paper", str(source), "-o", str(out), "--log", str(log)]) == 1
    err = capsys.readouterr().err
    assert "latexmk not found" in err and INSTALL_HINT in err
    for package in DEBIAN_PACKAGES:
        assert package in err
    assert not out.exists()
    assert INSTALL_HINT in log.read_text()


def test_readme_gives_the_packages_the_build_asks_for(repo_root):
    readme = (repo_root / "README.md").read_text()
    assert INSTALL_HINT in readme
    assert "snakemake paper" in readme


def _figures(directory: Path) -> None:
    from matplotlib.figure import Figure

    directory.mkdir()
    for n in range(1, 6):
        fig = Figure(figsize=(3, 2))
        fig.add_subplot().plot([0, 1], [0, n])
        fig.savefig(directory / f"fig{n}.pdf")


@needs_latexmk
def test_the_report_builds_cleanly(repo_root, tmp_path, capsys):
    src = tmp_path / "src"
    src.mkdir()
    shutil.copy(repo_root / "paper" / "reproduction.tex", src)
    _figures(tmp_path / "figures")
    (tmp_path / "numbers").mkdir()
    for name, results in (("unfitted", UNFITTED), ("fitted", FITTED)):
        config = _config(repo_root, "workflow/configs/ci.yaml" if results is FITTED else "none")
        (tmp_path / "numbers" / "numbers.tex").write_text(_numbers(results, config))
        out = tmp_path / name / "reproduction.pdf"
        result = build_pdf(
            src / "reproduction.tex",
            out,
            search_dirs=[tmp_path / "numbers", tmp_path / "figures"],
            log=tmp_path / f"{name}.log",
        )
        assert out.read_bytes().startswith(b"%PDF") and result.pages and result.pages >= 3
        assert result.warnings == [], result.warnings  # no overfull box
        assert sorted(p.name for p in out.parent.iterdir()) == ["reproduction.pdf"]
    assert sorted(p.name for p in src.iterdir()) == ["reproduction.tex"]  # no aux files


@needs_latexmk
def test_a_failed_build_leaves_no_pdf(tmp_path):
    source = tmp_path / "broken.tex"
    source.write_text("\\documentclass{article}\\begin{document}\\NoSuchMacro\\end{document}\n")
    out = tmp_path / "broken.pdf"
    out.write_bytes(b"%PDF stale")
    with pytest.raises(LatexError, match="Undefined control sequence"):
        build_pdf(source, out, log=tmp_path / "broken.log")
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["broken.log", "broken.tex"]
    assert "NoSuchMacro" in (tmp_path / "broken.log").read_text()
