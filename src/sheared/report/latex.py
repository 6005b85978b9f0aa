"""Build the LaTeX reproduction report (``sheared paper``, workflow rule ``paper``).

:func:`build_pdf` runs ``latexmk`` in a scratch directory of its own, so no auxiliary file
(``.aux``, ``.fdb_latexmk``, ...) lands in the source tree or survives into the next build, and
moves the PDF onto the output path only when the build succeeded: a failed build leaves no PDF
that looks complete (a stale one from an earlier build is removed).
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

#: The Debian packages the report needs (every file the build reads comes from one of them or
#: from their dependencies): latexmk, pdfLaTeX with the LaTeX base (article, fontenc, geometry,
#: graphicx) and the Latin Modern Type 1 fonts (``lmodern``; without it T1 text falls back to
#: bitmap fonts that METAFONT generates at build time, outside the build directory).
DEBIAN_PACKAGES = ("latexmk", "texlive-latex-base", "lmodern")

#: How to install them, as the error message and the README say it.
INSTALL_HINT = "apt-get install --no-install-recommends " + " ".join(DEBIAN_PACKAGES)

#: Warnings of the TeX log that mean the PDF is wrong (missing references or citations):
#: the build fails on them.
FATAL_WARNINGS = (
    re.compile(r"^LaTeX Warning: Reference .* undefined", re.M),
    re.compile(r"^LaTeX Warning: Citation .* undefined", re.M),
    re.compile(r"^LaTeX Warning: There were undefined references", re.M),
)
#: Warnings that are reported but do not fail the build.
OVERFULL = re.compile(r"^Overfull \\[hv]box \((\d+(?:\.\d+)?)pt too \w+\).*$", re.M)
#: Overfull boxes up to this size (pt) are invisible and not reported.
OVERFULL_TOLERANCE_PT = 1.0


class LatexError(RuntimeError):
    """The report could not be built; the message says why and what to do."""


@dataclass
class BuildResult:
    """What :func:`build_pdf` made: the PDF, its page count and the warnings worth reading."""

    pdf: Path
    pages: int | None
    warnings: list[str] = field(default_factory=list)


def find_latexmk(executable: str = "latexmk") -> str:
    """Path of ``latexmk``, or :class:`LatexError` naming the Debian packages to install."""
    path = shutil.which(executable)
    if path is None:
        raise LatexError(
            f"{executable} not found on PATH: the report needs latexmk and a TeX installation. "
            f"On Debian/Ubuntu install them with: {INSTALL_HINT}"
        )
    return path


def texinputs(dirs: Sequence[str | os.PathLike[str]]) -> str:
    """``TEXINPUTS`` that searches ``dirs`` first (absolute paths), then TeX's default path."""
    return "".join(f"{Path(d).resolve()}{os.pathsep}" for d in dirs)


def _errors(log_text: str) -> list[str]:
    """The error lines of a TeX log (``file:line: message`` or ``! message``), with context."""
    lines = log_text.splitlines()
    out = []
    for k, line in enumerate(lines):
        if line.startswith("!") or re.match(r"^[^:\s]+\.\w+:\d+: ", line):
            out.append("\n".join(lines[k : k + 3]).rstrip())
    return out


def _warnings(log_text: str) -> tuple[list[str], list[str]]:
    """(fatal, other) warnings of a TeX log."""
    fatal = [m.group(0) for pattern in FATAL_WARNINGS for m in pattern.finditer(log_text)]
    other = [
        m.group(0) for m in OVERFULL.finditer(log_text) if float(m.group(1)) > OVERFULL_TOLERANCE_PT
    ]
    return fatal, other


def _pages(log_text: str) -> int | None:
    match = re.search(r"^Output written on .*\((\d+) pages?", log_text, re.M)
    return int(match.group(1)) if match else None


def build_pdf(
    source: str | os.PathLike[str],
    output: str | os.PathLike[str],
    *,
    search_dirs: Sequence[str | os.PathLike[str]] = (),
    log: str | os.PathLike[str] | None = None,
    latexmk: str = "latexmk",
    timeout: float = 600.0,
) -> BuildResult:
    """Build ``source`` with ``latexmk -pdf`` into ``output``.

    ``search_dirs`` are searched for ``\\input`` and ``\\includegraphics`` files before the
    source's own directory (so a generated ``numbers.tex`` beside the output wins over a stale
    one beside the source). latexmk runs in a fresh temporary directory, without reading any
    ``latexmkrc`` (``-norc``); its output goes to ``log`` (and the TeX log is appended). The PDF
    is moved onto ``output`` atomically, only if latexmk succeeded and the log has no undefined
    reference or missing file; otherwise :class:`LatexError` says why and ``output`` does not
    exist afterwards.
    """
    source = Path(source).resolve()
    output = Path(output)
    log_path = Path(log) if log is not None else None
    try:
        if not source.is_file():
            raise LatexError(f"LaTeX source {source} not found")
        exe = find_latexmk(latexmk)
        with tempfile.TemporaryDirectory(prefix="sheared-paper-") as tmp:
            result = _run_latexmk(exe, source, Path(tmp), search_dirs, log_path, timeout)
            output.parent.mkdir(parents=True, exist_ok=True)
            from sheared.netcdf import atomic_path

            with atomic_path(output) as part:
                shutil.copyfile(result.pdf, part)
            result.pdf = output
            return result
    except BaseException:
        output.unlink(missing_ok=True)
        raise


def _run_latexmk(
    exe: str,
    source: Path,
    outdir: Path,
    search_dirs: Sequence[str | os.PathLike[str]],
    log_path: Path | None,
    timeout: float,
) -> BuildResult:
    env = dict(os.environ)
    env["TEXINPUTS"] = texinputs([*search_dirs, source.parent]) + env.get("TEXINPUTS", "")
    # unwrapped log lines (TeX breaks them at 79 characters), so messages parse whole
    env.update(max_print_line="10000", error_line="254", half_error_line="238")
    cmd = [
        exe,
        "-norc",
        "-pdf",
        "-interaction=nonstopmode",
        "-halt-on-error",
        "-file-line-error",
        f"-outdir={outdir}",
        str(source),
    ]
    try:
        proc = subprocess.run(
            cmd,
            env=env,
            cwd=outdir,
            stdin=subprocess.DEVNULL,
            capture_output=True,
            text=True,
            timeout=timeout,
            check=False,
        )
        stdout = proc.stdout + proc.stderr
        returncode = proc.returncode
    except subprocess.TimeoutExpired as exc:
        stdout = f"{exc.stdout or ''}{exc.stderr or ''}"
        returncode = None
    tex_log_path = outdir / f"{source.stem}.log"
    tex_log = tex_log_path.read_text(errors="replace") if tex_log_path.is_file() else ""
    if log_path is not None:
        log_path.parent.mkdir(parents=True, exist_ok=True)
        log_path.write_text(
            f"$ TEXINPUTS={env['TEXINPUTS']} {' '.join(cmd)}\n"
            "===== latexmk output (every pass: a later pass resolves the references that an "
            f"earlier one warns about) =====\n{stdout}\n"
            f"===== TeX log of the last pass ({tex_log_path.name}) =====\n{tex_log}",
            encoding="utf-8",
        )
    where = f" (full log: {log_path})" if log_path is not None else ""
    if returncode is None:
        raise LatexError(f"latexmk did not finish within {timeout:g} s{where}")
    pdf = outdir / f"{source.stem}.pdf"
    if returncode != 0 or not pdf.is_file():
        errors = _errors(tex_log) or stdout.strip().splitlines()[-10:]
        raise LatexError(
            f"latexmk failed on {source.name} (exit {returncode}){where}:\n" + "\n".join(errors)
        )
    fatal, other = _warnings(tex_log)
    if fatal:
        raise LatexError(f"{source.name}: " + "; ".join(fatal) + where)
    return BuildResult(pdf=pdf, pages=_pages(tex_log), warnings=other)
