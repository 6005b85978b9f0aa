"""The workflow's closing console messages (sheared.workflow_summary)."""

from __future__ import annotations

import csv
import os
import time

import pytest

from sheared.workflow_summary import (
    claims_lines,
    error_summary,
    failed_jobs,
    format_duration,
    status_counts,
    success_summary,
)

FIELDS = ("key", "claim", "published", "reproduced", "value", "uncertainty", "status", "rule")
CLAIMS = [
    ("sr_c", "Sr_c of the rate dependence", "~100", "1.0 +- 1.1", "1.0", "1.1", "not reproduced"),
    ("beta", "exponent beta of <f_a>", "-0.40", "-1.2 +- 0.45", "-1.2", "0.45", "not testable"),
    (
        "ss_flat",
        "steady eta_R rate independent",
        "flat",
        "slope 0.01 +- 0.02",
        "",
        "",
        "reproduced",
    ),
]


def write_claims(path):
    with open(path, "w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=FIELDS)
        writer.writeheader()
        for row in CLAIMS:
            writer.writerow(dict(zip(FIELDS, (*row, "rule text"), strict=True)))


@pytest.mark.parametrize(
    ("seconds", "text"),
    [(0.4, "0 s"), (52, "52 s"), (465, "7 min 45 s"), (3720, "1 h 02 min")],
)
def test_format_duration(seconds, text):
    assert format_duration(seconds) == text


def test_claims_lines_one_per_claim_aligned():
    rows = [dict(zip(FIELDS, r, strict=False)) for r in CLAIMS]
    lines = claims_lines(rows)
    assert len(lines) == 1 + len(CLAIMS)
    assert lines[0].split() == ["claim", "published", "reproduced", "status"]
    # the status column starts at the same place on every line
    starts = {
        line.index(status) for line, status in zip(lines[1:], (r[6] for r in CLAIMS), strict=True)
    }
    assert len(starts) == 1
    assert status_counts(rows) == "1 not reproduced, 1 not testable, 1 reproduced"


def test_long_cells_are_cut():
    row = dict(zip(FIELDS, ("k", "x" * 200, "1", "2", "", "", "reproduced"), strict=False))
    line = claims_lines([row])[1]
    assert "x" * 200 not in line
    assert "…" in line


def test_success_summary_names_products_claims_and_wall_time(tmp_path):
    figures = tmp_path / "results" / "figures"
    figures.mkdir(parents=True)
    for name in ("fig1", "fig2"):
        for ext in ("pdf", "png"):
            (figures / f"{name}.{ext}").write_bytes(b"x")
    claims = tmp_path / "results" / "report" / "claims.csv"
    claims.parent.mkdir(parents=True)
    write_claims(claims)
    tex = tmp_path / "paper" / "numbers.tex"
    tex.parent.mkdir()
    tex.write_text("% macros\n")
    text = success_summary(
        figures_dir=figures,
        claims_csv=claims,
        numbers_tex=tex,
        report_pdf=tmp_path / "paper" / "reproduction.pdf",
        logs_dir=tmp_path / "results" / "logs",
        started=1000.0,
        now=1000.0 + 465,
    )
    assert str(figures.resolve()) in text
    assert "fig1, fig2; pdf, png" in text
    assert str(claims.resolve()) in text
    assert str(tex.resolve()) in text
    assert "snakemake paper" in text  # no PDF: says how to make it
    for row in CLAIMS:
        assert any(row[1] in line and line.rstrip().endswith(row[6]) for line in text.splitlines())
    assert text.rstrip().endswith("wall time: 7 min 45 s")


def test_success_summary_without_claims(tmp_path):
    text = success_summary(
        figures_dir=tmp_path / "nofig",
        claims_csv=tmp_path / "claims.csv",
        numbers_tex=tmp_path / "numbers.tex",
        report_pdf=tmp_path / "r.pdf",
        logs_dir=tmp_path,
        started=0.0,
        now=5.0,
    )
    assert "claims table: not made by this run" in text
    assert "figures:      none yet" in text


MAIN_LOG = """\
Building DAG of jobs...
[Tue Dec 15 19:00:00 2026]
localrule simulate:
    output: results/runs/a.nc
Error in rule simulate:
    message: None
    jobid: 3
    input: results/packings/p.dat
    output: results/runs/a.nc
    log: {log} (check log file(s) for error details)
    shell:
        sheared simulate ...
        (command exited with non-zero exit code)
Error in rule record_config:
    jobid: 1
    output: results/provenance/config.nc
Shutting down, this might take some time.
"""


def test_failed_jobs_and_error_summary_name_the_failed_log(tmp_path):
    job_log = tmp_path / "results" / "logs" / "simulate" / "a.log"
    job_log.parent.mkdir(parents=True)
    job_log.write_text("simulate: 10%\rsimulate: 20%\nsheared simulate: simulation failed: NaN\n")
    main_log = tmp_path / "main.log"
    main_log.write_text(MAIN_LOG.format(log=job_log))
    assert failed_jobs(main_log) == [("simulate", [str(job_log)]), ("record_config", [])]
    assert failed_jobs([str(main_log)]) == failed_jobs(main_log)  # Snakemake 9 passes a list
    text = error_summary(main_log, logs_dir=tmp_path / "results" / "logs", started=0.0, now=61)
    assert f"rule simulate failed; its log: {job_log.resolve()}" in text
    assert "    | simulate: 20%" in text  # the progress line's last state only
    assert "simulation failed: NaN" in text
    assert "rule record_config failed (it has no log file)" in text
    assert "wall time: 1 min 1 s" in text


def test_error_summary_without_named_job_lists_recent_logs(tmp_path):
    logs = tmp_path / "logs"
    logs.mkdir()
    old, new = logs / "old.log", logs / "new.log"
    old.write_text("old")
    new.write_text("new")
    os.utime(old, (time.time() - 3600, time.time() - 3600))
    text = error_summary(None, logs_dir=logs, started=time.time() - 60)
    assert "no failed job named" in text
    assert str(new.resolve()) in text
    assert str(old.resolve()) not in text
    assert failed_jobs(tmp_path / "absent.log") == []
