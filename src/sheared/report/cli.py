"""``sheared numbers``: the claims table and ``paper/numbers.tex`` from the workflow's products;
``sheared paper``: the LaTeX report from them (:mod:`sheared.report.latex`).

Registered on the main parser by :func:`register`.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


def register(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add the ``numbers`` subcommand to the ``sheared`` subparsers."""
    p = sub.add_parser(
        "numbers",
        help="claims table (published vs reproduced, status) and numbers.tex macros",
    )
    for name, text in (
        ("rheology", "rheology fits (sheared fit rheology)"),
        ("microstructure", "microstructure fits (sheared fit microstructure)"),
        ("hamaker", "Hamaker product (sheared hamaker)"),
        ("phase-diagram", "phase-diagram product (sheared phase-diagram)"),
        ("budget", "stress budget (sheared aggregate budget)"),
    ):
        p.add_argument(f"--{name}", type=Path, required=True, metavar="NC", help=text)
    p.add_argument(
        "--run-length",
        type=Path,
        metavar="NC",
        help="run-length product (sheared run-length): the claim 'Sr_c at the authors' run "
        "length' (not testable without it)",
    )
    p.add_argument(
        "--protocol-effects",
        type=Path,
        metavar="NC",
        help="protocol-effects product (sheared protocol-effects): the inertia and pre-shear "
        "numbers (n/a without it)",
    )
    p.add_argument(
        "--figures", type=Path, nargs="*", default=[], help="figure files the report shows"
    )
    p.add_argument(
        "--config-json", default="{}", help="the resolved workflow config (for hash and summary)"
    )
    p.add_argument(
        "--reference-config-json",
        help="the resolved paper-fidelity config, for the report's table of what the reduced "
        "sampling costs",
    )
    p.add_argument("-o", "--output", type=Path, required=True, help="numbers.tex to write")
    p.add_argument("--claims-csv", type=Path, help="also write the claims table as CSV")
    p.set_defaults(func=_cmd_numbers)

    q = sub.add_parser(
        "paper",
        help="build the LaTeX report (latexmk in a scratch directory; the PDF moved into place)",
    )
    q.add_argument("source", type=Path, help="the report's LaTeX source (paper/reproduction.tex)")
    q.add_argument("-o", "--output", type=Path, required=True, help="PDF to write")
    q.add_argument(
        "--search-dir",
        type=Path,
        action="append",
        default=[],
        metavar="DIR",
        help="directory searched first for \\input files and figures (numbers.tex, the "
        "figures); repeatable",
    )
    q.add_argument("--log", type=Path, help="write latexmk's output and the TeX log here")
    q.set_defaults(func=_cmd_paper)
    return p


def _summary(config: dict) -> dict[str, object]:
    """What the numbers were computed from, for the report's text."""
    from sheared.sweeps import run_ids

    # Every key always: the report uses each as a macro (n/a when the config does not say).
    sweeps = config.get("sweeps") or {}
    defaults = config.get("run_defaults") or {}
    return {
        "N": defaults.get("N", "n/a"),
        "PackingMinGap": defaults.get("packing_min_gap", "n/a"),
        "Integrator": (defaults.get("integrator") or {}).get("scheme", "n/a"),
        "Periods": (sweeps.get("oscillatory") or {}).get("periods", "n/a"),
        "NumOscillatory": len(run_ids(config, "oscillatory")) if sweeps else "n/a",
        "NumSteady": len(run_ids(config, "steady")) if sweeps else "n/a",
    }


def _cmd_numbers(args: argparse.Namespace) -> int:
    import xarray as xr

    from sheared.netcdf import atomic_path
    from sheared.provenance import config_sha256
    from sheared.report.claims import evaluate_claims
    from sheared.report.claims_csv import claims_text_table, write_claims_csv
    from sheared.report.numbers import numbers_tex
    from sheared.report.results import extract_results

    try:
        config = json.loads(args.config_json)
    except json.JSONDecodeError as exc:
        print(f"sheared numbers: error: --config-json: {exc}", file=sys.stderr)
        return 2
    paths = [args.rheology, args.microstructure, args.hamaker, args.phase_diagram, args.budget]
    optional = [p for p in (args.run_length, args.protocol_effects) if p]
    missing = [str(p) for p in [*paths, *optional] if not p.is_file()]
    if missing:
        print(f"sheared numbers: error: missing input {missing}", file=sys.stderr)
        return 2
    sampling = None
    if args.reference_config_json:
        from sheared.report.sampling import sweep_sampling

        try:
            reference = json.loads(args.reference_config_json)
            sampling = (sweep_sampling(config), sweep_sampling(reference))
        except (json.JSONDecodeError, ValueError) as exc:
            print(f"sheared numbers: error: --reference-config-json: {exc}", file=sys.stderr)
            return 2
    products = [xr.load_dataset(p) for p in paths]
    # the oscillatory sweep's Sr, to say when the fitted Sr_c sits on one of them
    sr_grid = tuple(config.get("sweeps", {}).get("oscillatory", {}).get("Sr", ()))
    results = extract_results(
        *products,
        run_length=xr.load_dataset(args.run_length) if args.run_length else None,
        sr_grid=sr_grid,
        protocol_effects=xr.load_dataset(args.protocol_effects) if args.protocol_effects else None,
    )
    claims = evaluate_claims(results)
    text = numbers_tex(
        claims,
        results,
        config_sha256=config_sha256(config),
        run_summary=_summary(config),
        inputs=[*paths, *optional, *args.figures],
        sampling=sampling,
    )
    with atomic_path(args.output) as tmp:
        tmp.write_text(text, encoding="utf-8")
    print(f"wrote {args.output}")
    if args.claims_csv:
        write_claims_csv(claims, args.claims_csv)
        print(f"wrote {args.claims_csv}")
    print(claims_text_table(claims))
    return 0


def _cmd_paper(args: argparse.Namespace) -> int:
    from sheared.report.latex import LatexError, build_pdf

    if args.log is not None:
        args.log.unlink(missing_ok=True)  # no stale log from an earlier build
    try:
        result = build_pdf(args.source, args.output, search_dirs=args.search_dir, log=args.log)
    except LatexError as exc:
        message = f"sheared paper: error: {exc}"
        print(message, file=sys.stderr)
        if args.log is not None:
            args.log.parent.mkdir(parents=True, exist_ok=True)
            with open(args.log, "a", encoding="utf-8") as fh:
                fh.write(message + "\n")
        return 1
    pages = f" ({result.pages} pages)" if result.pages is not None else ""
    print(f"wrote {result.pdf}{pages}")
    for warning in result.warnings:
        print(f"sheared paper: warning: {warning}", file=sys.stderr)
    return 0
