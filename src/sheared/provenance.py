"""Provenance: the global attributes every netCDF product of the pipeline carries.

netCDF attributes hold only strings, numbers and 1-D numeric arrays. Everything else is
encoded here so that nothing is silently dropped:

* ``dict`` (and lists that are not purely numeric) -> JSON text;
* ``bool`` -> the strings ``"true"`` / ``"false"`` (netCDF has no boolean; an integer would be
  indistinguishable from a genuine count);
* ``None`` -> the string ``"null"``.

:func:`decode_attribute` inverts this for JSON-encoded attributes such as ``config_json``.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import json
import platform
import sys
from collections.abc import Mapping, Sequence
from importlib import metadata
from typing import Any

import numpy as np

from sheared._version import full_version

PAPER_DOI = "10.1103/PhysRevFluids.6.L101301"
PAPER_REFERENCE = (
    "Z. Ge, R. Martone, L. Brandt and M. Minale, 'Irreversibility and rate dependence in "
    f"sheared adhesive suspensions', Phys. Rev. Fluids 6, L101301 (2021), doi:{PAPER_DOI}"
)
CONVENTIONS = "CF-1.10"

#: Libraries whose versions are recorded in every product.
TRACKED_LIBRARIES = (
    "numpy",
    "scipy",
    "numba",
    "xarray",
    "netCDF4",
    "pandas",
    "matplotlib",
    "snakemake",
)

AttributeValue = str | int | float | np.ndarray


def canonical_json(value: Any) -> str:
    """JSON text with sorted keys and no whitespace, so equal configs hash equally."""
    return json.dumps(value, sort_keys=True, separators=(",", ":"), default=_json_default)


def config_sha256(config: Mapping[str, Any]) -> str:
    """Hex sha256 of the canonical JSON of ``config``."""
    return hashlib.sha256(canonical_json(config).encode("utf-8")).hexdigest()


def library_versions() -> dict[str, str]:
    """Installed versions of the tracked libraries plus Python itself."""
    versions = {"python": platform.python_version()}
    for name in TRACKED_LIBRARIES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = "not installed"
    return versions


def utc_timestamp() -> str:
    """Current UTC time in ISO 8601 with seconds, e.g. ``2026-12-14T03:15:02Z``."""
    return _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")


def global_attributes(
    config: Mapping[str, Any],
    title: str,
    *,
    action: str | None = None,
    extra: Mapping[str, Any] | None = None,
) -> dict[str, AttributeValue]:
    """Global attributes for a netCDF product made from ``config``.

    Parameters
    ----------
    config:
        The (resolved) configuration the product was made from. Stored as canonical JSON in
        ``config_json`` together with its ``config_sha256``.
    title:
        Short human-readable description of the product.
    action:
        What produced it (e.g. ``"sheared simulate run.yaml"``); defaults to the command line.
    extra:
        Further attributes (seeds, wall time, ...). Encoded with :func:`encode_attribute`;
        they may not overwrite the standard keys.

    Returns
    -------
    dict
        Attribute name -> netCDF-compatible value.
    """
    version = full_version()
    if action is None:
        action = _command_line()
    attrs: dict[str, AttributeValue] = {
        "Conventions": CONVENTIONS,
        "title": title,
        "institution": "sheared reproduction project",
        "source": f"sheared {version}",
        "history": f"{utc_timestamp()}: {action} (sheared {version})",
        "references": PAPER_REFERENCE,
        "config_json": canonical_json(config),
        "config_sha256": config_sha256(config),
        "sheared_version": version,
        "library_versions": canonical_json(library_versions()),
        "platform": f"{platform.platform()}; {platform.machine()}; python {sys.version.split()[0]}",
    }
    for key, value in (extra or {}).items():
        if key in attrs:
            raise ValueError(f"extra provenance attribute {key!r} would overwrite a standard one")
        attrs[key] = encode_attribute(value)
    return attrs


def _command_line(max_arg: int = 120) -> str:
    """The current command line, with very long arguments (inline JSON) shortened."""
    words = [sys.argv[0].rsplit("/", 1)[-1], *sys.argv[1:]] if sys.argv else ["python"]
    return " ".join(w if len(w) <= max_arg else w[: max_arg - 3] + "..." for w in words)


def encode_attribute(value: Any) -> AttributeValue:
    """Convert ``value`` into something netCDF can store as an attribute (see module doc)."""
    if value is None:
        return "null"
    if isinstance(value, bool | np.bool_):
        return "true" if value else "false"
    if isinstance(value, str):
        return value
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        return float(value)
    if isinstance(value, np.ndarray):
        if value.ndim <= 1 and value.dtype.kind in "iuf" and value.size > 0:
            return value
        return canonical_json(value.tolist())
    if isinstance(value, Sequence) and not isinstance(value, bytes):
        items = list(value)
        numeric = all(
            isinstance(v, int | float | np.integer | np.floating)
            and not isinstance(v, bool | np.bool_)
            for v in items
        )
        if items and numeric:
            return np.asarray(items)
        return canonical_json(items)
    if isinstance(value, Mapping):
        return canonical_json(value)
    raise TypeError(f"cannot store a {type(value).__name__} as a netCDF attribute: {value!r}")


def decode_attribute(value: Any) -> Any:
    """Inverse of :func:`encode_attribute` for text attributes: parse JSON where it parses."""
    if isinstance(value, str):
        if value in ("true", "false"):
            return value == "true"
        if value == "null":
            return None
        if value[:1] in "[{":
            try:
                return json.loads(value)
            except json.JSONDecodeError:
                return value
    return value


def sanitize_attributes(attrs: Mapping[str, Any]) -> dict[str, AttributeValue]:
    """Encode every value of an attribute mapping (for variables as well as globals)."""
    return {str(k): encode_attribute(v) for k, v in attrs.items()}


def _json_default(value: Any) -> Any:
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return float(value)
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.bool_):
        return bool(value)
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")
