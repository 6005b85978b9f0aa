"""Subcommands of the workflow's aggregation stages (thin: the logic is in the package).

* ``sheared aggregate viscosity|microstructure|budget PRODUCTS... -o OUT``: tables over runs
  from the per-run products of ``sheared analyse`` (:mod:`sheared.analysis.tables`);
* ``sheared fit rheology|microstructure``: Sr_c, alpha, the steady slope
  (:mod:`sheared.analysis.rheology_fits`); D/D^inf, beta, P(n)
  (:mod:`sheared.analysis.microstructure_fits`);
* ``sheared hamaker``: the Hamaker constant from the experimental master curve and Sr_c
  (:mod:`sheared.analysis.hamaker_product`);
* ``sheared phase-diagram``: Fig. 5's critical amplitudes, regimes and reversible window
  (:mod:`sheared.analysis.phase_diagram_product`);
* ``sheared cluster-snapshot``: Fig. 4d's clusters of one run (:mod:`sheared.analysis.snapshot`);
* ``sheared protocol-effects``: what inertia and pre-shear change in the attraction onset, from
  committed benchmark results (:mod:`sheared.analysis.protocol_effects`).

Every output is netCDF with the provenance attributes of
:func:`sheared.provenance.global_attributes`; its ``config_json`` holds the command's settings
and input files, ``source_runs`` the run files behind it.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from sheared.analysis._common import SOURCE_RUNS_ATTR, AnalysisError
from sheared.analysis.phase_diagram_product import (
    GAMMA0_GRID,
    OMEGA_TAU_A_GRID,
    PHI_GRID,
    REFERENCE_OMEGA_RAD_S,
    REFERENCE_PHI,
)


def _write(product, output: Path, settings: Mapping[str, Any], inputs: Sequence[Path]) -> None:
    """Write ``product`` with the standard provenance (settings and inputs as its config)."""
    from sheared.netcdf import write_dataset
    from sheared.provenance import global_attributes

    config = {"settings": dict(settings), "inputs": [str(p) for p in inputs]}
    title = str(product.attrs.get("title", "sheared product"))
    standard = set(global_attributes({}, "", action=""))
    rules = {
        k: v
        for k, v in product.attrs.items()
        if k not in ("title", SOURCE_RUNS_ATTR) and k not in standard
    }
    product.attrs = global_attributes(
        config,
        title,
        extra={SOURCE_RUNS_ATTR: product.attrs.get(SOURCE_RUNS_ATTR, "[]"), **rules},
    )
    write_dataset(product, output)
    print(f"wrote {output}")


def _load(path: Path):
    import xarray as xr

    if not path.is_file():
        raise AnalysisError(f"{path}: input not found")
    ds = xr.load_dataset(path)
    ds.encoding["source"] = str(path)
    return ds


def _cmd_aggregate(args: argparse.Namespace) -> int:
    from sheared.analysis import tables

    products = [tables.open_product(p) for p in args.products]
    if args.kind == "viscosity":
        osc = [p for p in products if tables.run_identity(p)["protocol"] == "oscillatory"]
        steady = [p for p in products if tables.run_identity(p)["protocol"] == "steady"]
        _write(tables.oscillatory_viscosity_table(osc), args.oscillatory_out, {}, args.products)
        _write(tables.steady_viscosity_table(steady), args.steady_out, {}, args.products)
    elif args.kind == "microstructure":
        _write(tables.microstructure_table(products), args.output, {}, args.products)
    else:
        _write(tables.budget_table(products), args.output, {}, args.products)
    return 0


def _cmd_fit(args: argparse.Namespace) -> int:
    if args.kind == "rheology":
        from sheared.analysis.rheology_fits import rheology_fits

        product = rheology_fits(
            _load(args.oscillatory), _load(args.steady), n_boot=args.n_boot, seed=args.seed
        )
        inputs = [args.oscillatory, args.steady]
        settings = {"n_boot": args.n_boot, "seed": args.seed}
    else:
        from sheared.analysis.microstructure_fits import microstructure_fits

        product = microstructure_fits(_load(args.microstructure), _load(args.rheology))
        inputs, settings = [args.microstructure, args.rheology], {}
    _write(product, args.output, settings, inputs)
    for name in ("Sr_c", "Sr_c_used", "beta", "pn_exponent", "dnorm_slope"):
        if name in product:
            print(f"{name} = {float(product[name]):.4g}")
    for key, value in product.attrs.items():
        if key.endswith(("_note", "_notes")):
            print(f"{key}: {value}")
    return 0


def _cmd_hamaker(args: argparse.Namespace) -> int:
    from sheared.analysis.hamaker_product import hamaker_product

    product = hamaker_product(
        _load(args.master_curve), _load(args.rheology), n_boot=args.n_boot, seed=args.seed
    )
    _write(
        product,
        args.output,
        {"n_boot": args.n_boot, "seed": args.seed},
        [args.master_curve, args.rheology],
    )
    print(
        f"A = {float(product['hamaker_constant']):.3g} +- "
        f"{float(product['hamaker_constant_se']):.2g} J (onset "
        f"{float(product['onset_rate']):.3g} 1/s, Sr_c {float(product['Sr_c']):.3g})"
    )
    return 0


def _cmd_run_length(args: argparse.Namespace) -> int:
    from sheared.analysis.run_length import load_onset_records, run_length_product

    records = [r for path in args.onsets for r in load_onset_records(path)]
    # one comparison group per file (and per phi, N within a file): sheared.analysis.run_length
    compare = {str(path): load_onset_records(path) for path in args.compare}
    product = run_length_product(
        records,
        compare=compare,
        gamma0_ref=args.gamma0_ref,
        default_periods=args.default_periods,
        authors_periods=args.authors_periods,
    )
    settings = {
        "gamma0_ref": args.gamma0_ref,
        "default_periods": args.default_periods,
        "authors_periods": args.authors_periods,
        "compare": [str(p) for p in args.compare],
    }
    _write(product, args.output, settings, [*args.onsets, *args.compare])
    print(
        f"onset ~ Sr^{float(product['exponent_sr']):.2f} +- "
        f"{float(product['exponent_sr_se']):.2f}; Sr_c at M = "
        f"{int(product['periods_authors'])}: {float(product['Sr_c_authors']):.3g} "
        f"[{float(product['Sr_c_authors_low']):.3g}, {float(product['Sr_c_authors_high']):.3g}]"
    )
    for k in range(product.sizes["compare_group"]):
        group = product.isel(compare_group=k)
        print(
            f"  compare {group['compare_label'].values!s}: onset ~ "
            f"{10 ** float(group['compare_log10_prefactor']):.3g} "
            f"Sr^{float(group['compare_exponent_sr']):.3f}; Sr_c = "
            f"{float(group['compare_Sr_c_authors']):.3g} "
            f"[{float(group['compare_Sr_c_authors_low']):.3g}, "
            f"{float(group['compare_Sr_c_authors_high']):.3g}]"
            + (f" ({group['compare_note'].values})" if str(group["compare_note"].values) else "")
        )
    return 0


def _cmd_phase_diagram(args: argparse.Namespace) -> int:
    from sheared.analysis.phase_diagram_product import phase_diagram_product

    settings = {
        "phi": args.phi,
        "omega_tau_a": args.omega_tau_a,
        "gamma0": args.gamma0,
        "omega_reference": args.omega_reference,
        "phi_reference": args.phi_reference,
    }
    grids = {
        k: (float(v[0]), float(v[1]), int(v[2]))
        for k, v in settings.items()
        if k in ("phi", "omega_tau_a", "gamma0")
    }
    product = phase_diagram_product(
        _load(args.hamaker),
        **grids,
        omega_reference=args.omega_reference,
        phi_reference=args.phi_reference,
    )
    _write(product, args.output, settings, [args.hamaker])
    print(
        f"gamma0_omega^c({args.omega_reference:g} rad/s) = "
        f"{float(product['gamma0_omega_c_reference']):.3g}; gamma0_phi^c({args.phi_reference:g})"
        f" = {float(product['gamma0_phi_c_reference']):.3g}"
    )
    return 0


def _cmd_cluster_snapshot(args: argparse.Namespace) -> int:
    from sheared.analysis.snapshot import cluster_snapshot_product

    product = cluster_snapshot_product(args.run, frame=args.frame)
    _write(product, args.output, {"frame": args.frame}, [args.run])
    return 0


def _cmd_protocol_effects(args: argparse.Namespace) -> int:
    from sheared.analysis.protocol_effects import protocol_effects_product

    product = protocol_effects_product(args.inertia, args.pre_shear)
    inputs = [p for p in (args.inertia, args.pre_shear) if p]
    settings = {"inertia": str(args.inertia or ""), "pre_shear": str(args.pre_shear or "")}
    _write(product, args.output, settings, inputs)
    for tag in ("inertia", "pre_shear"):
        path = product.attrs.get(f"{tag}_file") or "not given"
        print(f"{tag}: {path}")
    return 0


def _guard(func):
    """Bad input ends the command with status 2 and the reason on stderr."""

    def run(args: argparse.Namespace) -> int:
        try:
            return func(args)
        except AnalysisError as exc:
            print(f"sheared {args.command}: error: {exc}", file=sys.stderr)
            return 2

    return run


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``aggregate``, ``fit``, ``hamaker``, ``run-length``, ``phase-diagram``,
    ``cluster-snapshot`` and ``protocol-effects``."""
    p = sub.add_parser("aggregate", help="tables over runs from per-run analysis products")
    kinds = p.add_subparsers(dest="kind", metavar="TABLE", required=True)
    q = kinds.add_parser("viscosity", help="oscillatory and steady viscosity tables")
    q.add_argument("products", type=Path, nargs="*", help="products of 'sheared analyse'")
    q.add_argument("--oscillatory-out", type=Path, required=True, help="oscillatory table")
    q.add_argument("--steady-out", type=Path, required=True, help="steady table")
    q = kinds.add_parser("microstructure", help="D, f_a and pooled clusters (Fig. 4)")
    q.add_argument("products", type=Path, nargs="+", help="products of 'sheared analyse'")
    q.add_argument("-o", "--output", type=Path, required=True)
    q = kinds.add_parser("budget", help="stress budget of the given runs (Fig. 3)")
    q.add_argument("products", type=Path, nargs="+", help="products of 'sheared analyse'")
    q.add_argument("-o", "--output", type=Path, required=True)
    p.set_defaults(func=_guard(_cmd_aggregate))

    p = sub.add_parser("fit", help="fits over the tables (Sr_c, alpha; D/D^inf, beta, P(n))")
    kinds = p.add_subparsers(dest="kind", metavar="FITS", required=True)
    q = kinds.add_parser("rheology", help="Sr_c, alpha per phi, steady-shear slope")
    q.add_argument("--oscillatory", type=Path, required=True, help="oscillatory table")
    q.add_argument("--steady", type=Path, required=True, help="steady table")
    q.add_argument("--n-boot", type=int, default=1000, help="bootstrap resamples of Sr_c")
    q.add_argument("--seed", type=int, default=0, help="bootstrap seed")
    q.add_argument("-o", "--output", type=Path, required=True)
    q = kinds.add_parser("microstructure", help="D/D^inf, beta, P(n) exponent")
    q.add_argument("--microstructure", type=Path, required=True, help="microstructure table")
    q.add_argument("--rheology", type=Path, required=True, help="rheology fits (for Sr_c)")
    q.add_argument("-o", "--output", type=Path, required=True)
    p.set_defaults(func=_guard(_cmd_fit))

    p = sub.add_parser("hamaker", help="Hamaker constant from the experimental onset and Sr_c")
    p.add_argument("--master-curve", type=Path, required=True, help="ingested master_curve.nc")
    p.add_argument("--rheology", type=Path, required=True, help="rheology fits (Sr_c)")
    p.add_argument("--n-boot", type=int, default=1000, help="bootstrap resamples of the onset")
    p.add_argument("--seed", type=int, default=0, help="bootstrap seed")
    p.add_argument("-o", "--output", type=Path, required=True)
    p.set_defaults(func=_guard(_cmd_hamaker))

    p = sub.add_parser("run-length", help="onset-period law and Sr_c against run length (Fig. 6)")
    p.add_argument("onsets", type=Path, nargs="+", help="onset-run JSON records to fit")
    p.add_argument(
        "--compare",
        type=Path,
        action="extend",
        nargs="*",
        default=[],
        help="onset records shown and fitted apart, one law per file (and per phi, N in it)",
    )
    p.add_argument("--default-periods", type=int, default=80, help="the default run length")
    p.add_argument("--authors-periods", type=int, default=5000, help="the authors' run length")
    p.add_argument("--gamma0-ref", type=float, default=0.05, help="gamma0 the law is quoted at")
    p.add_argument("-o", "--output", type=Path, required=True)
    p.set_defaults(func=_guard(_cmd_run_length))

    p = sub.add_parser("phase-diagram", help="critical amplitudes, regimes, reversible window")
    p.add_argument("--hamaker", type=Path, required=True, help="product of 'sheared hamaker'")
    for name, default, text in (
        ("phi", PHI_GRID, "phi grid MIN MAX N (linear)"),
        ("omega-tau-a", OMEGA_TAU_A_GRID, "omega tau_a grid MIN MAX N (logarithmic)"),
        ("gamma0", GAMMA0_GRID, "gamma0 grid MIN MAX N (logarithmic)"),
    ):
        p.add_argument(
            f"--{name}",
            type=float,
            nargs=3,
            default=list(default),
            metavar=("MIN", "MAX", "N"),
            help=f"{text} (default: %(default)s)",
        )
    p.add_argument(
        "--omega-reference",
        type=float,
        default=REFERENCE_OMEGA_RAD_S,
        help="omega (rad/s) of the reference gamma0_omega^c (default: %(default)s)",
    )
    p.add_argument(
        "--phi-reference",
        type=float,
        default=REFERENCE_PHI,
        help="phi of the reference gamma0_phi^c (default: %(default)s)",
    )
    p.add_argument("-o", "--output", type=Path, required=True)
    p.set_defaults(func=_guard(_cmd_phase_diagram))

    p = sub.add_parser("cluster-snapshot", help="clusters of one run at one frame (Fig. 4d)")
    p.add_argument("run", type=Path, help="run file with stroboscopic positions and contacts")
    p.add_argument("--frame", type=int, default=-1, help="stroboscopic frame (-1: the last)")
    p.add_argument("-o", "--output", type=Path, required=True)
    p.set_defaults(func=_guard(_cmd_cluster_snapshot))

    p = sub.add_parser(
        "protocol-effects",
        help="what inertia and pre-shear change in the onset (committed benchmark results)",
    )
    p.add_argument(
        "--inertia", type=Path, help="result of benchmarks/inertia_onset.py (omit: not measured)"
    )
    p.add_argument(
        "--pre-shear",
        type=Path,
        help="result of benchmarks/pre_shear.py, or the partial hand-made file (omit: not "
        "measured)",
    )
    p.add_argument("-o", "--output", type=Path, required=True)
    p.set_defaults(func=_guard(_cmd_protocol_effects))
