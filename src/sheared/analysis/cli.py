"""``sheared analyse RUN.nc -o OUT.nc``: the per-run analysis product.

Wire into the main parser with ``sheared.analysis.cli.register(subparsers)`` (the aggregation
stages are :mod:`sheared.analysis.workflow_cli`, registered beside it: this module imports only
what the per-run analysis runs, which the workflow's code inputs follow); the command writes
:func:`sheared.analysis.run_analysis.analyse_run` with the project's provenance attributes (the
analysis settings as the product's config, plus ``source_runs``).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from sheared.analysis._common import SOURCE_RUNS_ATTR, AnalysisError


def _cmd_analyse(args: argparse.Namespace) -> int:
    from sheared.analysis.run_analysis import analyse_run
    from sheared.netcdf import write_dataset
    from sheared.provenance import global_attributes

    settings = {
        "discard_periods": args.discard_periods,
        "displacement_threshold": args.displacement_threshold,
        "bin_strain": args.bin_strain,
        "n_boot": args.n_boot,
        "seed": args.seed,
    }
    try:
        product = analyse_run(args.run, **settings)
    except AnalysisError as exc:
        print(f"sheared analyse: error: {exc}", file=sys.stderr)
        return 2
    sources = json.loads(product.attrs[SOURCE_RUNS_ATTR])
    config = {"analysis": settings, "source_runs": sources}
    rules = {k: v for k, v in product.attrs.items() if k not in ("title", SOURCE_RUNS_ATTR)}
    product.attrs = global_attributes(
        config,
        product.attrs.get("title", "per-run analysis"),
        extra={SOURCE_RUNS_ATTR: product.attrs[SOURCE_RUNS_ATTR], **rules},
    )
    write_dataset(product, args.output)
    print(f"wrote {args.output}")
    return 0


def register(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add the ``analyse`` subcommand to the ``sheared`` parser's subparsers."""
    p = subparsers.add_parser("analyse", help="derived quantities of one run file")
    p.add_argument("run", type=Path, help="run file written by 'sheared simulate'")
    p.add_argument("-o", "--output", type=Path, required=True, help="netCDF file to write")
    p.add_argument(
        "--discard-periods",
        type=int,
        default=None,
        help="periods (steady: strain bins) to drop as transient (default: MSER rule)",
    )
    p.add_argument(
        "--displacement-threshold",
        type=float,
        default=0.1,
        help="displacement (a_1) above which a particle counts as active (default: %(default)s)",
    )
    p.add_argument(
        "--bin-strain",
        type=float,
        default=0.5,
        help="strain bin of the steady-shear series (default: %(default)s)",
    )
    p.add_argument("--n-boot", type=int, default=200, help="bootstrap resamples for D")
    p.add_argument("--seed", type=int, default=0, help="bootstrap seed")
    p.set_defaults(func=_cmd_analyse)
    return p
