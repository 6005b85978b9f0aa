"""``sheared figure figN``: draw one of the paper's figures from the workflow's products;
``sheared figure contact-sheet``: all of them on one page.

Registered on the main parser by :func:`register`. The options of ``figN`` are its module's
``INPUTS`` (:mod:`sheared.figures`); matplotlib is imported only when a figure is drawn, so
``sheared --help`` stays fast. Each drawing is checked by :mod:`sheared.figures.layout`: the
problems are printed, and with ``--strict-layout`` they fail the command (exit status 3)
after the files are written, so they can be looked at.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from sheared.figures import FIGURES, PRODUCTS, figure_config_options, figure_module


def register(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add ``figure`` (with one subcommand per figure) to the ``sheared`` subparsers."""
    p = sub.add_parser("figure", help="draw one of the paper's figures (PDF + PNG)")
    figs = p.add_subparsers(dest="figure", metavar="FIGURE", required=True)
    for name in FIGURES:
        module = figure_module(name)
        q = figs.add_parser(name, help=module.DESCRIPTION, description=module.DESCRIPTION)
        for key, product in module.INPUTS.items():
            q.add_argument(
                f"--{key.replace('_', '-')}",
                dest=key,
                type=Path,
                required=True,
                metavar="NC",
                help=PRODUCTS[product],
            )
        q.add_argument("-o", "--output", type=Path, required=True, help="path without extension")
        q.add_argument("--formats", nargs="+", default=["pdf", "png"], help="file formats")
        q.add_argument("--dpi", type=int, default=200, help="PNG resolution")
        q.add_argument("--rule", default=f"sheared figure {name}", help="recorded in metadata")
        q.add_argument(
            "--config-sha256", default="unknown", help="workflow config hash, for the metadata"
        )
        options = figure_config_options(name)
        q.add_argument(
            "--options-json",
            default="{}",
            help="JSON object of the figure's settings from the config's figures section"
            + (f" (keys: {', '.join(options)})" if options else " (none for this figure)"),
        )
        q.add_argument(
            "--strict-layout", action="store_true", help="exit 3 if the layout check fails"
        )
        q.set_defaults(func=_cmd_figure)
    q = figs.add_parser("contact-sheet", help="all figures' PNGs on one page")
    q.add_argument("pngs", type=Path, nargs="+", help="figure PNGs, in reading order")
    q.add_argument("-o", "--output", type=Path, required=True, help="contact sheet PNG")
    q.add_argument("--columns", type=int, default=3, help="figures per row")
    q.add_argument("--dpi", type=int, default=150, help="resolution of the sheet")
    q.add_argument("--rule", default="sheared figure contact-sheet", help="for the metadata")
    q.add_argument("--config-sha256", default="unknown", help="workflow config hash")
    q.set_defaults(func=_cmd_contact_sheet)
    return p


def _cmd_figure(args: argparse.Namespace) -> int:
    from sheared.figures import make_figure
    from sheared.figures.layout import format_problems

    module = figure_module(args.figure)
    inputs = {key: getattr(args, key) for key in module.INPUTS}
    missing = [str(p) for p in inputs.values() if not Path(p).is_file()]
    if missing:
        print(f"sheared figure {args.figure}: error: missing input {missing}", file=sys.stderr)
        return 2
    try:
        options = json.loads(args.options_json)
    except json.JSONDecodeError as exc:
        print(f"sheared figure {args.figure}: error: --options-json: {exc}", file=sys.stderr)
        return 2
    allowed = set(figure_config_options(args.figure))
    if not isinstance(options, dict) or not set(options) <= allowed:
        print(
            f"sheared figure {args.figure}: error: --options-json: expected an object with keys "
            f"among {list(figure_config_options(args.figure))}, got {args.options_json}",
            file=sys.stderr,
        )
        return 2
    paths, problems = make_figure(
        args.figure,
        inputs,
        args.output,
        rule=args.rule,
        config_sha256=args.config_sha256,
        formats=args.formats,
        dpi=args.dpi,
        options=options,
    )
    for path in paths:
        print(f"wrote {path}")
    print(format_problems(args.figure, problems), file=sys.stderr if problems else sys.stdout)
    return 3 if problems and args.strict_layout else 0


def _cmd_contact_sheet(args: argparse.Namespace) -> int:
    from sheared.figures.contact_sheet import contact_sheet

    missing = [str(p) for p in args.pngs if not p.is_file()]
    if missing:
        print(f"sheared figure contact-sheet: error: missing {missing}", file=sys.stderr)
        return 2
    path = contact_sheet(
        args.pngs,
        args.output,
        columns=args.columns,
        dpi=args.dpi,
        rule=args.rule,
        config_sha256=args.config_sha256,
    )
    print(f"wrote {path}")
    return 0
