"""Subcommands of the ingestion: ``sheared ingest`` and ``sheared plot-experiments``.

Registered on the main parser by :func:`register`; heavy imports happen only when a subcommand
runs, so ``sheared --help`` stays fast.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

from sheared.experiments import DEFAULT_LAST_FRACTION, DEFAULT_MIN_POINTS, DEFAULT_RTOL
from sheared.experiments.errors import ExperimentDataError


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ingestion subcommands to the ``sheared`` parser's subparsers."""
    p = sub.add_parser(
        "ingest",
        help="read the rheometer exports of a manifest and write the derived netCDF products",
        description="Read every export listed in the manifest (TRIOS 5, TRIOS 4 or CSV), check "
        "the rheometric identities, and write oscillatory.nc, master_curve.nc and steady.nc.",
    )
    p.add_argument("--manifest", type=Path, required=True, help="manifest YAML of the exports")
    p.add_argument("-o", "--output-dir", type=Path, required=True, help="folder of the products")
    p.add_argument(
        "--last-fraction",
        type=float,
        default=DEFAULT_LAST_FRACTION,
        help="steady-state window: last fraction of each time sweep's accumulated strain "
        "(default: %(default)s)",
    )
    p.add_argument(
        "--min-points",
        type=int,
        default=DEFAULT_MIN_POINTS,
        help="fewest points in the steady-state window (default: %(default)s)",
    )
    p.add_argument(
        "--identity-rtol",
        type=float,
        default=DEFAULT_RTOL,
        help="relative tolerance of the identity checks on load (default: %(default)s)",
    )
    p.set_defaults(func=_cmd_ingest)

    p = sub.add_parser(
        "plot-experiments",
        help="plot Fig. 1 (steady shear; eta'_R, eta''_R against gamma_tot) from ingested data",
    )
    p.add_argument("--input-dir", type=Path, required=True, help="folder of the ingest products")
    p.add_argument("--phi", type=float, default=0.4, help="volume fraction shown (default: 0.4)")
    p.add_argument(
        "--gamma0",
        type=float,
        nargs=2,
        default=(0.01, 0.1),
        metavar=("B", "C"),
        help="strain amplitudes of panels b and c (default: 0.01 0.1)",
    )
    p.add_argument("-o", "--output", type=Path, required=True, help="figure path without extension")
    p.add_argument("--formats", nargs="+", default=["pdf", "png"], help="file formats")
    p.add_argument("--dpi", type=int, default=200, help="PNG resolution")
    p.set_defaults(func=_cmd_plot)


def _report_warnings(caught: list[warnings.WarningMessage]) -> None:
    for w in caught:
        print(f"warning: {w.message}", file=sys.stderr)


def _cmd_ingest(args: argparse.Namespace) -> int:
    from sheared.experiments.derive import fit_onset, ingest

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            result = ingest(
                args.manifest,
                args.output_dir,
                last_fraction=args.last_fraction,
                min_points=args.min_points,
                rtol=args.identity_rtol,
            )
        except ExperimentDataError as exc:
            _report_warnings(caught)
            print(f"sheared ingest: error: {exc}", file=sys.stderr)
            return 2
    _report_warnings(caught)
    for s in result.series:
        print(
            f"{s.display}: step '{s.step.name}' ({s.export.layout}, {s.step.n_points} points): "
            f"{s.protocol}, phi = {s.entry.phi:g}{' [synthetic]' if s.entry.synthetic else ''}"
        )
    for name, path in result.paths.items():
        ds = result.datasets[name]
        print(f"wrote {path} ({', '.join(f'{k} = {v}' for k, v in ds.sizes.items())})")
    master = result.datasets["master_curve"]
    try:
        onset = fit_onset(master)
    except ValueError as exc:
        print(f"onset fit skipped: {exc}")
    else:
        label = master.attrs.get("data_label", "")
        print(
            f"onset of rate dependence (pipeline check): gamma0*omega = {onset['rate_c']:.1f} 1/s "
            f"[{onset['rate_c_low']:.1f}, {onset['rate_c_high']:.1f}] -> A = "
            f"{onset['hamaker']:.3g} J at Sr_c = {onset['sr_c']:g}"
            + (f" ({label}: this checks the pipeline, not the physics)" if label else "")
        )
    return 0


def _cmd_plot(args: argparse.Namespace) -> int:
    from sheared.experiments.figures import plot_fig1

    paths = plot_fig1(
        args.input_dir,
        args.output,
        phi=args.phi,
        gamma0=tuple(args.gamma0),
        formats=args.formats,
        dpi=args.dpi,
    )
    for path in paths:
        print(f"wrote {path}")
    return 0
