"""The ``sheared`` command line. Subcommands hold no logic of their own: they parse arguments
and call the package."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path

from sheared._version import full_version
from sheared.config import ConfigError
from sheared.experiments import cli as experiments_cli


def _cmd_record_config(args: argparse.Namespace) -> int:
    import xarray as xr

    from sheared.netcdf import write_dataset
    from sheared.provenance import global_attributes

    try:
        config = json.loads(args.config_json)
    except json.JSONDecodeError as exc:
        raise ConfigError(f"--config-json: not valid JSON: {exc}") from exc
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


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``sheared`` command."""
    parser = argparse.ArgumentParser(
        prog="sheared",
        description="Reproducible pipeline for sheared adhesive suspensions "
        "(Ge, Martone, Brandt & Minale, PRF 6, L101301, 2021).",
    )
    parser.add_argument("--version", action="version", version=f"sheared {full_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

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
    p.add_argument("--config-json", required=True, help="the resolved config as JSON text")
    p.add_argument("-o", "--output", type=Path, required=True, help="netCDF file to write")
    p.set_defaults(func=_cmd_record_config)

    experiments_cli.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the process exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help(sys.stderr)
        return 2
    try:
        return args.func(args)
    except ConfigError as exc:
        print(f"sheared {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
