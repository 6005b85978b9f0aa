"""The ``sheared`` command line. Subcommands hold no logic of their own: they parse arguments
and call the package."""

from __future__ import annotations

import argparse
import json
import os
import signal
import sys
from collections.abc import Sequence
from pathlib import Path

from sheared._version import full_version
from sheared.analysis import cli as analysis_cli
from sheared.analysis import workflow_cli as analysis_workflow_cli
from sheared.config import ConfigError, unflatten_settings
from sheared.errors import PackingError, SimulationError
from sheared.experiments import cli as experiments_cli
from sheared.figures import cli as figures_cli
from sheared.onset_runs import register as register_onset_run
from sheared.report import cli as report_cli


def _cmd_record_config(args: argparse.Namespace) -> int:
    import xarray as xr

    from sheared.netcdf import write_dataset
    from sheared.provenance import global_attributes

    if (args.config_json is None) == (not args.settings):
        raise ConfigError("give either --config-json or --settings KEY=JSON ..., not both")
    if args.config_json is not None:
        config = _json_argument(args.config_json, "--config-json")
    else:
        config = unflatten_settings(args.settings)
    ds = xr.Dataset(attrs=global_attributes(config, "sheared workflow configuration record"))
    write_dataset(ds, args.output)
    print(f"wrote {args.output} (config sha256 {ds.attrs['config_sha256']})")
    return 0


def _cmd_check_config(args: argparse.Namespace) -> int:
    import yaml

    from sheared.config import load_yaml, validate

    schema = load_yaml(args.schema)
    resolved = validate(load_yaml(args.config), schema, source=str(args.config))
    yaml.safe_dump(resolved, sys.stdout, sort_keys=False)
    return 0


def _json_argument(text: str, option: str):
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise ConfigError(f"{option}: not valid JSON: {exc}") from exc


def _cmd_simulate(args: argparse.Namespace) -> int:
    from sheared.simulation import checkpoint_path, simulate

    if (args.run_config is None) == (args.config_json is None):
        raise ConfigError("give either a run config file or --config-json, not both")
    source = args.run_config or _json_argument(args.config_json, "--config-json")
    checkpoint = checkpoint_path(args.output)
    if checkpoint.exists():
        # Said before the run starts, so that the log of a resumed run shows it.
        print(f"resuming from checkpoint {checkpoint}", flush=True)
    out = simulate(source, args.output)
    print(f"wrote {out}")
    return 0


def _cmd_pack(args: argparse.Namespace) -> int:
    from sheared.packing import DEFAULT_MIN_GAP, random_packing, write_seed_file

    packing = random_packing(
        args.N,
        args.phi,
        size_ratio=args.size_ratio,
        volume_ratio=args.volume_ratio,
        seed=args.seed,
        min_gap=DEFAULT_MIN_GAP if args.min_gap is None else args.min_gap,
    )
    write_seed_file(packing, args.output)
    print(
        f"wrote {args.output}: N = {packing.n_particles}, phi = {packing.volume_fraction:.6f}, "
        f"L = {packing.box_length:.6f}, min gap {packing.min_gap():.4g}"
    )
    return 0


def _cmd_info(args: argparse.Namespace) -> int:
    from sheared.runinfo import summary

    print(summary(args.run_file))
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``sheared`` command."""
    parser = argparse.ArgumentParser(
        prog="sheared",
        description="Reproducible pipeline for sheared adhesive suspensions "
        "(Ge, Martone, Brandt & Minale, PRF 6, L101301, 2021).",
    )
    parser.add_argument("--version", action="version", version=f"sheared {full_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    p = sub.add_parser(
        "simulate",
        help="run one simulation from a run config",
        description="Run one simulation from a run config (src/sheared/schemas/run.schema.yaml;"
        " missing keys take the schema's defaults). The default integrator.scheme is"
        " 'implicit', the overdamped scheme the project recommends and the workflow uses;"
        " 'verlet' (the authors' small-inertia explicit scheme, set St and dt) costs, at the"
        " same accuracy, about 90 times more in oscillation and 25 times more in steady"
        " shear (docs/parameters.md: setting St and dt). A run checkpoints to"
        " OUTPUT.checkpoint.npz and resumes from it when the same command is run again.",
    )
    p.add_argument(
        "run_config", type=Path, nargs="?", help="run config YAML (schemas/run.schema.yaml)"
    )
    p.add_argument("--config-json", help="the run config as JSON text instead of a file")
    p.add_argument("-o", "--output", type=Path, required=True, help="run file (netCDF) to write")
    p.set_defaults(func=_cmd_simulate)

    p = sub.add_parser("pack", help="write a random bidisperse packing as a seed file")
    p.add_argument("--phi", type=float, required=True, help="volume fraction")
    p.add_argument("-N", type=int, required=True, help="number of spheres")
    p.add_argument("--size-ratio", type=float, default=1.4, help="a_2/a_1 (default 1.4)")
    p.add_argument("--volume-ratio", type=float, default=1.0, help="phi_2/phi_1 (default 1)")
    p.add_argument("--seed", type=int, default=1, help="random seed (default 1)")
    p.add_argument(
        "--min-gap",
        type=float,
        default=None,
        help="smallest gap / a_1 (default: sheared.packing.DEFAULT_MIN_GAP, 0.01)",
    )
    p.add_argument("-o", "--output", type=Path, required=True, help="seed file to write")
    p.set_defaults(func=_cmd_pack)

    p = sub.add_parser("info", help="summarise a run file")
    p.add_argument("run_file", type=Path, help="run file (netCDF)")
    p.set_defaults(func=_cmd_info)

    p = sub.add_parser("check-config", help="validate a workflow config and print it resolved")
    p.add_argument("config", type=Path, help="workflow config YAML")
    p.add_argument(
        "--schema",
        type=Path,
        default=Path("workflow/schemas/config.schema.yaml"),
        help="JSON Schema (YAML) to validate against (default: %(default)s)",
    )
    p.set_defaults(func=_cmd_check_config)

    p = sub.add_parser(
        "record-config", help="write the resolved workflow config as a netCDF record"
    )
    p.add_argument("--config-json", help="the resolved config as JSON text")
    p.add_argument(
        "--settings",
        nargs="+",
        metavar="KEY=JSON",
        help="the resolved config as one dotted key and its JSON value per setting (as the"
        " workflow passes it, so that Snakemake's rerun reason names the changed keys)",
    )
    p.add_argument("-o", "--output", type=Path, required=True, help="netCDF file to write")
    p.set_defaults(func=_cmd_record_config)

    experiments_cli.register(sub)
    analysis_cli.register(sub)
    analysis_workflow_cli.register(sub)
    figures_cli.register(sub)
    report_cli.register(sub)
    register_onset_run(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the process exit status.

    A closed output pipe (``sheared check-config config.yaml | head``) ends the command
    quietly with the status of a process killed by SIGPIPE (141), as Unix tools do.
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help(sys.stderr)
        return 2
    try:
        status = args.func(args)
        # Flush inside the try: a pipe closed by the reader fails here, not at exit.
        sys.stdout.flush()
        return status
    except BrokenPipeError:
        # Python's own exit would flush stdout again and fail again; point it at /dev/null.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 128 + signal.SIGPIPE
    except (ConfigError, PackingError) as exc:
        print(f"sheared {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except SimulationError as exc:
        print(f"sheared {args.command}: simulation failed: {exc}", file=sys.stderr)
        return 3


if __name__ == "__main__":
    sys.exit(main())
