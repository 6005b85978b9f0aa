"""What the workflow prints when it ends: the Snakefile's ``onsuccess:`` and ``onerror:``
handlers call these functions and print what they return.

On success: where the figures, the claims table and the report are, the claims table itself
(one line per claim with its status) and the wall time. On error: the failed jobs' rules and
their log files (with the last lines of each), read from Snakemake's main log, which records an
``Error in rule NAME:`` block with a ``log:`` line for every failed job.
"""

from __future__ import annotations

import csv
import os
import re
import time
from collections.abc import Iterable, Sequence
from pathlib import Path

#: Claims-table columns shown on the console (the CSV holds more: value, rule, reason, ...).
CONSOLE_COLUMNS = ("claim", "published", "reproduced", "status")
#: Widest a console column gets; longer cells are cut with an ellipsis.
MAX_WIDTH = {"claim": 42, "published": 21, "reproduced": 40, "status": 16}
#: Lines of a failed job's log shown under its name.
LOG_TAIL_LINES = 8

_ERROR_BLOCK = re.compile(r"^Error in rule (?P<rule>[\w.-]+)")
_LOG_LINE = re.compile(r"^\s+log: (?P<paths>.+?) \(check log file\(s\) for error details\)\s*$")


def format_duration(seconds: float) -> str:
    """``'7 min 45 s'``, ``'52 s'``, ``'1 h 02 min'``: a wall time for people."""
    seconds = max(0, round(seconds))
    hours, rest = divmod(seconds, 3600)
    minutes, secs = divmod(rest, 60)
    if hours:
        return f"{hours} h {minutes:02d} min"
    if minutes:
        return f"{minutes} min {secs} s"
    return f"{secs} s"


def _cut(text: str, width: int) -> str:
    return text if len(text) <= width else text[: width - 1] + "…"


def read_claims(path: str | os.PathLike[str]) -> list[dict[str, str]]:
    """Rows of the claims table (``results/report/claims.csv``) as dicts of text."""
    with open(path, newline="", encoding="utf-8") as handle:
        rows = list(csv.DictReader(handle))
    missing = [c for c in CONSOLE_COLUMNS if rows and c not in rows[0]]
    if missing:
        raise ValueError(f"{path}: claims table lacks the column(s) {', '.join(missing)}")
    return rows


def claims_lines(rows: Sequence[dict[str, str]]) -> list[str]:
    """The claims table as aligned text, a header and one line per claim."""
    table = [dict(zip(CONSOLE_COLUMNS, CONSOLE_COLUMNS, strict=True))]
    table += [{c: _cut(row.get(c) or "", MAX_WIDTH[c]) for c in CONSOLE_COLUMNS} for row in rows]
    widths = {c: max(len(r[c]) for r in table) for c in CONSOLE_COLUMNS}
    return ["  ".join(r[c].ljust(widths[c]) for c in CONSOLE_COLUMNS).rstrip() for r in table]


def status_counts(rows: Iterable[dict[str, str]]) -> str:
    """``'3 reproduced, 2 not reproduced, 9 not testable'`` (statuses in order of appearance)."""
    counts: dict[str, int] = {}
    for row in rows:
        counts[row["status"]] = counts.get(row["status"], 0) + 1
    return ", ".join(f"{n} {status}" for status, n in counts.items())


def success_summary(
    *,
    figures_dir: str | os.PathLike[str],
    claims_csv: str | os.PathLike[str],
    numbers_tex: str | os.PathLike[str],
    report_pdf: str | os.PathLike[str],
    logs_dir: str | os.PathLike[str],
    started: float,
    now: float | None = None,
) -> str:
    """The summary printed after a successful run (paths absolute, so that a run made with
    ``--directory`` can be found). ``started`` is the ``time.time()`` at which the workflow
    was loaded. A product this run did not make (another target) is said to be missing."""
    now = time.time() if now is None else now
    figures_dir, claims_csv = Path(figures_dir), Path(claims_csv)
    numbers_tex, report_pdf = Path(numbers_tex), Path(report_pdf)
    lines = ["", "== sheared: workflow finished"]
    figures = sorted(figures_dir.glob("fig*.*")) if figures_dir.is_dir() else []
    if figures:
        names = sorted({p.stem for p in figures})
        kinds = sorted({p.suffix.lstrip(".") for p in figures})
        lines.append(
            f"figures:      {figures_dir.resolve()}/ ({', '.join(names)}; {', '.join(kinds)})"
        )
    else:
        lines.append(f"figures:      none yet in {figures_dir.resolve()}/")
    if claims_csv.is_file():
        rows = read_claims(claims_csv)
        lines.append(f"claims table: {claims_csv.resolve()} ({status_counts(rows)})")
    else:
        rows = []
        lines.append(f"claims table: not made by this run ({claims_csv.resolve()})")
    if numbers_tex.is_file():
        lines.append(f"report:       numbers in {numbers_tex.resolve()}")
    if report_pdf.is_file():
        lines.append(f"              PDF {report_pdf.resolve()}")
    else:
        lines.append("              PDF: `snakemake paper` (needs LaTeX, README)")
    lines.append("              HTML with provenance: `snakemake --report report.html`")
    lines.append(f"logs:         {Path(logs_dir).resolve()}/ (one per job)")
    if rows:
        lines.append("")
        lines += claims_lines(rows)
    lines.append("")
    lines.append(f"wall time: {format_duration(now - started)}")
    return "\n".join(lines)


MainLog = str | os.PathLike[str] | Sequence[str | os.PathLike[str]] | None


def _main_logs(main_log: MainLog) -> list[Path]:
    """Snakemake hands the handlers its main log as a path or (Snakemake 9) a list of them."""
    if not main_log:
        return []
    if isinstance(main_log, str | os.PathLike):
        return [Path(main_log)]
    return [Path(p) for p in main_log]


def failed_jobs(main_log: MainLog) -> list[tuple[str, list[str]]]:
    """(rule, log paths) of every failed job recorded in Snakemake's main log (a path, or a
    list of paths as Snakemake 9 passes it), in order; empty if the log is missing or names
    none."""
    lines: list[str] = []
    for path in _main_logs(main_log):
        if path.is_file():
            lines += path.read_text(encoding="utf-8", errors="replace").splitlines()
    failures: list[tuple[str, list[str]]] = []
    for line in lines:
        if match := _ERROR_BLOCK.match(line):
            failures.append((match["rule"], []))
        elif failures and not failures[-1][1] and (match := _LOG_LINE.match(line)):
            failures[-1][1].extend(p.strip() for p in match["paths"].split(", "))
    return failures


def _tail(path: Path, n: int) -> list[str]:
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError:
        return []
    # Progress bars rewrite their line with carriage returns; keep the last state of each.
    lines = [line.rsplit("\r", 1)[-1] for line in text.splitlines()]
    return [line for line in lines if line.strip()][-n:]


def recent_logs(logs_dir: str | os.PathLike[str], since: float) -> list[Path]:
    """Job logs under ``logs_dir`` written since ``since`` (a ``time.time()``), newest first."""
    root = Path(logs_dir)
    if not root.is_dir():
        return []
    found = [p for p in root.rglob("*.log") if p.is_file() and p.stat().st_mtime >= since]
    return sorted(found, key=lambda p: p.stat().st_mtime, reverse=True)


def error_summary(
    main_log: MainLog,
    *,
    logs_dir: str | os.PathLike[str],
    started: float,
    now: float | None = None,
    tail: int = LOG_TAIL_LINES,
) -> str:
    """The message printed after a failed run: each failed rule with its log file and that
    log's last lines. If the main log names no failed job (a failure outside a job, such as a
    missing input), the job logs written during this run are listed instead."""
    now = time.time() if now is None else now
    lines = ["", "== sheared: workflow FAILED"]
    failures = failed_jobs(main_log)
    for rule, logs in failures:
        if not logs:
            lines.append(f"rule {rule} failed (it has no log file)")
        for log in logs:
            lines.append(f"rule {rule} failed; its log: {Path(log).resolve()}")
            lines += [f"    | {line}" for line in _tail(Path(log), tail)]
    if not failures:
        lines.append("no failed job named in Snakemake's log")
        recent = recent_logs(logs_dir, started)[:3]
        if recent:
            lines.append("job logs written by this run, newest first:")
            lines += [f"    {p.resolve()}" for p in recent]
    for path in _main_logs(main_log):
        lines.append(f"Snakemake's own log: {path.resolve()}")
    lines.append("After fixing the cause, rerun the same command: finished jobs are kept and")
    lines.append("interrupted simulations resume from their checkpoints (README, 'After an")
    lines.append("interruption').")
    lines.append(f"wall time: {format_duration(now - started)}")
    return "\n".join(lines)
