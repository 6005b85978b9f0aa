"""``sheared figure figN``: draw one of the paper's figures from the workflow's products.

Registered on the main parser by :func:`register`; matplotlib is imported only when a figure is
drawn, so ``sheared --help`` stays fast.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from sheared.figures import FIGURES, figure_module

_DESCRIPTIONS = {
    "fig1": "experiments: steady eta_R and N1 (a); eta'_R, eta''_R vs gamma_tot (b, c)",
    "fig2": "|eta*_R| vs Sr: simulations, experiments on Sr, power-law fits; SS inset",
    "fig3": "stress budget (stk, lub, ctt, vdw) of ten OS and SS cases at one phi",
    "fig4": "D_x/D_x^inf (a), <f_a^inf> (b), P(n) (c) vs Sr; 3-D cluster snapshot (d)",
    "fig5": "critical amplitudes (a), irreversibility map (b), reversible window (c)",
}
#: Input options of each figure (kept here so that --help imports no figure module).
_INPUTS = {
    "fig1": ("oscillatory", "steady"),
    "fig2": ("oscillatory", "steady", "rheology", "hamaker", "master_curve"),
    "fig3": ("budget",),
    "fig4": ("microstructure", "fits", "snapshot"),
    "fig5": ("phase_diagram",),
}


def register(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Add ``figure`` (with one subcommand per figure) to the ``sheared`` subparsers."""
    p = sub.add_parser("figure", help="draw one of the paper's figures (PDF + PNG)")
    figs = p.add_subparsers(dest="figure", metavar="FIGURE", required=True)
    for name in FIGURES:
        q = figs.add_parser(name, help=_DESCRIPTIONS[name])
        for key in _INPUTS[name]:
            q.add_argument(
                f"--{key.replace('_', '-')}", dest=key, type=Path, required=True, metavar="NC"
            )
        q.add_argument("-o", "--output", type=Path, required=True, help="path without extension")
        q.add_argument("--formats", nargs="+", default=["pdf", "png"], help="file formats")
        q.add_argument("--dpi", type=int, default=200, help="PNG resolution")
        q.add_argument("--rule", default=f"sheared figure {name}", help="recorded in metadata")
        q.add_argument(
            "--config-sha256", default="unknown", help="workflow config hash, for the metadata"
        )
        q.set_defaults(func=_cmd_figure)
    return p


def _cmd_figure(args: argparse.Namespace) -> int:
    from sheared.figures import make_figure

    module = figure_module(args.figure)
    inputs = {key: getattr(args, key) for key in module.INPUTS}
    missing = [str(p) for p in inputs.values() if not Path(p).is_file()]
    if missing:
        print(f"sheared figure {args.figure}: error: missing input {missing}", file=sys.stderr)
        return 2
    paths = make_figure(
        args.figure,
        inputs,
        args.output,
        rule=args.rule,
        config_sha256=args.config_sha256,
        formats=args.formats,
        dpi=args.dpi,
    )
    for path in paths:
        print(f"wrote {path}")
    return 0
