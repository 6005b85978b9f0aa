"""Configuration files: loading, default filling and JSON-Schema validation with clear errors.

The same machinery serves the workflow config (``config.yaml`` against
``workflow/schemas/config.schema.yaml``) and single-run configs (against the package's
``schemas/run.schema.yaml``). A failed validation raises :class:`ConfigError` whose message
names every offending key by its dotted path and says what is allowed there.
"""

from __future__ import annotations

import copy
import difflib
import os
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any

import jsonschema
import yaml


class ConfigError(ValueError):
    """A configuration does not satisfy its schema, or cannot be read."""


def load_yaml(path: str | os.PathLike[str]) -> Any:
    """Parse a YAML file, naming the file and line in any syntax error."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read: {exc.strerror}") from exc
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise ConfigError(f"{path}:{where}: invalid YAML: {exc}") from exc


def package_schema(name: str) -> dict[str, Any]:
    """Load a schema shipped inside the package (``sheared/schemas/<name>.schema.yaml``)."""
    text = resources.files("sheared").joinpath("schemas", f"{name}.schema.yaml").read_text()
    return yaml.safe_load(text)


def merge_configs(base: Mapping[str, Any], override: Mapping[str, Any] | None) -> dict[str, Any]:
    """``base`` updated by ``override`` recursively, as Snakemake's ``--configfile`` merges an
    override file into the embedded config: mappings merge key by key, anything else (lists
    included) is replaced."""
    result = copy.deepcopy(dict(base))
    for key, value in (override or {}).items():
        if isinstance(value, Mapping) and isinstance(result.get(key), Mapping):
            result[key] = merge_configs(result[key], value)
        else:
            result[key] = copy.deepcopy(value)
    return result


def fill_defaults(instance: Any, schema: Mapping[str, Any]) -> Any:
    """Return a copy of ``instance`` with missing object properties set to schema defaults.

    Only ``properties`` of objects are filled (recursively, including inside defaults that were
    just inserted), which is all the project's schemas use.
    """
    result = copy.deepcopy(instance)
    _fill(result, schema)
    return result


def _fill(instance: Any, schema: Mapping[str, Any]) -> None:
    if not isinstance(instance, dict):
        return
    for key, sub in schema.get("properties", {}).items():
        if key not in instance and "default" in sub:
            instance[key] = copy.deepcopy(sub["default"])
        if key in instance:
            _fill(instance[key], sub)


def validate(
    instance: Any, schema: Mapping[str, Any], *, source: str = "config", defaults: bool = True
) -> Any:
    """Validate ``instance`` against ``schema`` and return it with defaults filled in.

    Raises
    ------
    ConfigError
        Listing every violation as ``source: key 'a.b[0]': problem (allowed: ...)``.
    """
    if instance is None:
        instance = {}
    filled = fill_defaults(instance, schema) if defaults else copy.deepcopy(instance)
    validator = jsonschema.Draft202012Validator(schema)
    errors = sorted(validator.iter_errors(filled), key=lambda e: list(map(str, e.absolute_path)))
    if errors:
        lines = [f"{source}: {len(errors)} invalid setting(s):"]
        lines += [f"  - {_describe(err, schema)}" for err in errors]
        raise ConfigError("\n".join(lines))
    return filled


def _key_path(path: Any) -> str:
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out or "<top level>"


def allowed_text(schema: Mapping[str, Any]) -> str:
    """Human description of what a schema node admits."""
    parts: list[str] = []
    if "enum" in schema:
        parts.append("one of " + ", ".join(repr(v) for v in schema["enum"]))
    elif "const" in schema:
        parts.append(f"exactly {schema['const']!r}")
    else:
        kind = schema.get("type", "any")
        kind = " or ".join(kind) if isinstance(kind, list) else kind
        lo = schema.get("minimum", schema.get("exclusiveMinimum"))
        hi = schema.get("maximum", schema.get("exclusiveMaximum"))
        left = "(" if "exclusiveMinimum" in schema else "["
        right = ")" if "exclusiveMaximum" in schema else "]"
        if lo is not None or hi is not None:
            lo_txt = "-inf" if lo is None else lo
            hi_txt = "inf" if hi is None else hi
            parts.append(f"{kind} in {left}{lo_txt}, {hi_txt}{right}")
        else:
            parts.append(str(kind))
        if "pattern" in schema:
            parts.append(f"matching /{schema['pattern']}/")
        if kind == "array" and isinstance(schema.get("items"), Mapping):
            parts.append(f"of {allowed_text(schema['items'])}")
            if "minItems" in schema:
                parts.append(f"with at least {schema['minItems']} item(s)")
    if "description" in schema:
        parts.append(f"-- {schema['description']}")
    return " ".join(parts)


def _describe(error: jsonschema.ValidationError, root: Mapping[str, Any]) -> str:
    key = _key_path(error.absolute_path)
    if error.validator == "additionalProperties":
        allowed = sorted(error.schema.get("properties", {}))
        extra = [k for k in error.instance if k not in allowed]
        hints = []
        for name in extra:
            close = difflib.get_close_matches(name, allowed, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            prefix = f"{key}." if error.absolute_path else ""
            hints.append(f"unknown key '{prefix}{name}'{hint}")
        return "; ".join(hints) + f"; allowed keys here: {', '.join(allowed)}"
    if error.validator == "required":
        return f"key '{key}': {error.message}"
    allowed = allowed_text(error.schema)
    return f"key '{key}' = {error.instance!r}: {error.message} (allowed: {allowed})"
