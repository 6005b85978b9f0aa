"""The ingestion subcommand ``sheared ingest`` (Fig. 1 is ``sheared figure fig1``).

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
    """Add ``ingest`` to the ``sheared`` parser's subparsers."""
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


def _report_warnings(caught: list[warnings.WarningMessage]) -> None:
    for w in caught:
        print(f"warning: {w.message}", file=sys.stderr)


def _cmd_ingest(args: argparse.Namespace) -> int:
    from sheared.experiments.ingest import ingest
    from sheared.experiments.onset import fit_onset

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
