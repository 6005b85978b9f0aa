"""Configuration files: loading, default filling and JSON-Schema validation with clear errors.

The same machinery serves the workflow config (``config.yaml`` against
``workflow/schemas/config.schema.yaml``) and single-run configs (against the package's
``schemas/run.schema.yaml``). A failed validation raises :class:`ConfigError` whose message
names every offending key by its dotted path and says what is allowed there.
"""

from __future__ import annotations

import copy
import difflib
import functools
import json
import math
import os
import warnings
from collections.abc import Mapping, Sequence
from importlib import resources
from pathlib import Path
from typing import Any

import jsonschema
import yaml


class ConfigError(ValueError):
    """A configuration does not satisfy its schema, or cannot be read."""


class ConfigWarning(UserWarning):
    """A configuration value was accepted after a conversion the user should know about."""


_format_warning = warnings.formatwarning


def _format_config_warning(message, category, filename, lineno, line=None):
    # The message names the file and key; the Python source line would only distract.
    if issubclass(category, ConfigWarning):
        return f"warning: {message}\n"
    return _format_warning(message, category, filename, lineno, line)


warnings.formatwarning = _format_config_warning


#: Prefix of the ``$ref`` of a schema node defined in a package schema:
#: ``sheared:run.schema.yaml#/properties/N`` is node ``/properties/N`` of
#: ``src/sheared/schemas/run.schema.yaml``. The workflow schema takes its run defaults this way,
#: so that each default is written once, in the run schema.
PACKAGE_REF = "sheared:"
#: Keyword beside such a ``$ref``: take the node without its ``default``.
NO_DEFAULT = "x-no-default"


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
    return copy.deepcopy(_package_schema(name))


@functools.cache
def _package_schema(name: str) -> dict[str, Any]:
    text = resources.files("sheared").joinpath("schemas", f"{name}.schema.yaml").read_text()
    return yaml.safe_load(text)


def resolve_refs(schema: Any) -> Any:
    """A copy of ``schema`` with every ``$ref`` to a package schema replaced by the node it
    points to (see :data:`PACKAGE_REF`). Keywords beside the ``$ref`` (a workflow-specific
    ``description``, say) override the referenced node's; :data:`NO_DEFAULT` drops its default.
    Other references are left alone.
    """
    if isinstance(schema, list):
        return [resolve_refs(item) for item in schema]
    if not isinstance(schema, Mapping):
        return schema
    ref = schema.get("$ref")
    if isinstance(ref, str) and ref.startswith(PACKAGE_REF):
        node = resolve_refs(_package_node(ref))
        node.update({k: resolve_refs(v) for k, v in schema.items() if k != "$ref"})
        # an override of a run-schema key (sweeps.*.integrator) must not be filled with the
        # run schema's default: unset, it leaves run_defaults' value in force
        if node.pop(NO_DEFAULT, False):
            node.pop("default", None)
        return node
    return {key: resolve_refs(value) for key, value in schema.items()}


def _package_node(ref: str) -> dict[str, Any]:
    file_name, _, pointer = ref[len(PACKAGE_REF) :].partition("#")
    if not file_name.endswith(".schema.yaml"):
        raise ConfigError(f"schema $ref {ref!r}: expected sheared:<name>.schema.yaml#/pointer")
    try:
        node: Any = package_schema(file_name.removesuffix(".schema.yaml"))
    except FileNotFoundError as exc:
        raise ConfigError(f"schema $ref {ref!r}: no such package schema") from exc
    for part in [p for p in pointer.split("/") if p]:
        part = part.replace("~1", "/").replace("~0", "~")
        if not isinstance(node, Mapping) or part not in node:
            raise ConfigError(f"schema $ref {ref!r}: {part!r} not found")
        node = node[part]
    return copy.deepcopy(dict(node))


def load_schema(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Load a schema file (YAML) with its package references resolved (:func:`resolve_refs`)."""
    return resolve_refs(load_yaml(path))


def accept_numeric_strings(instance: Any, schema: Mapping[str, Any], *, source: str) -> Any:
    """A copy of ``instance`` in which strings that parse as finite numbers are numbers, where
    the schema wants a number or an integer and no string. PyYAML reads ``1e-6`` (no decimal
    point) as a string; each conversion warns (:class:`ConfigWarning`), naming the key."""
    result = copy.deepcopy(instance)
    return _coerce(result, resolve_refs(schema), [], source)


def _wants_number(schema: Mapping[str, Any]) -> str | None:
    kinds = schema.get("type")
    kinds = [kinds] if isinstance(kinds, str) else list(kinds or [])
    if "string" in kinds or "enum" in schema:
        return None
    if "number" in kinds:
        return "number"
    if "integer" in kinds:
        return "integer"
    return None


def _coerce(instance: Any, schema: Mapping[str, Any], path: list[Any], source: str) -> Any:
    if isinstance(instance, dict):
        for key, sub in schema.get("properties", {}).items():
            if key in instance:
                instance[key] = _coerce(instance[key], sub, [*path, key], source)
        return instance
    if isinstance(instance, list):
        items = schema.get("items")
        if isinstance(items, Mapping):
            return [_coerce(v, items, [*path, i], source) for i, v in enumerate(instance)]
        return instance
    kind = _wants_number(schema)
    if kind is None or not isinstance(instance, str):
        return instance
    try:
        number = float(instance.strip())
    except ValueError:
        return instance  # left for the validator to report
    if not math.isfinite(number):
        return instance
    if kind == "integer":
        if not number.is_integer():
            return instance
        value: int | float = int(number)
    else:
        value = number
    warnings.warn(
        f"{source}: key '{_key_path(path)}' = {instance!r} is a string (YAML reads a number only"
        f" with a decimal point, e.g. 1.0e-6); read as the number {value!r}",
        ConfigWarning,
        stacklevel=4,
    )
    return value


def path_list(setting: str | Sequence[str] | None, base: str | os.PathLike[str] = "") -> list[str]:
    """The files of a setting that takes one path or a list of paths (``run_length.compare``):
    ``""``, ``[]`` or None for none; each joined to ``base`` (the workflow folder) if given."""
    paths = [setting] if isinstance(setting, str) else list(setting or [])
    return [str(Path(base) / path) if base else str(path) for path in paths if path]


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

    ``schema`` may take nodes from the package schemas by ``$ref`` (:func:`resolve_refs`).
    Numeric strings are read as numbers where a number is expected, with a warning
    (:func:`accept_numeric_strings`).

    Raises
    ------
    ConfigError
        Listing every violation as ``source: key 'a.b[0]': problem (allowed: ...)``.
    """
    if instance is None:
        instance = {}
    schema = resolve_refs(schema)
    instance = accept_numeric_strings(instance, schema, source=source)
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


def flatten_settings(config: Mapping[str, Any], prefix: str = "") -> list[str]:
    """``['a.b=JSON', ...]``: one dotted key and its canonical JSON value per leaf of the
    nested mappings of ``config`` (lists are leaves), sorted by key.

    The workflow passes its config to ``record-config`` this way, one Snakemake param per
    setting: Snakemake's reason for rerunning a job whose params changed lists the params that
    differ, so it names the changed keys instead of printing two whole configs.
    """
    from sheared.provenance import canonical_json

    out: list[str] = []
    for key in sorted(config):
        if "." in str(key) or "=" in str(key):
            raise ConfigError(f"config key {prefix}{key!r}: '.' and '=' cannot be flattened")
        value = config[key]
        if isinstance(value, Mapping) and value:
            out += flatten_settings(value, f"{prefix}{key}.")
        else:
            out.append(f"{prefix}{key}={canonical_json(value)}")
    return out


def unflatten_settings(settings: Sequence[str]) -> dict[str, Any]:
    """The nested config of :func:`flatten_settings`'s ``KEY=JSON`` strings."""
    config: dict[str, Any] = {}
    for item in settings:
        key, sep, text = item.partition("=")
        if not sep or not key:
            raise ConfigError(f"--settings: {item!r} is not KEY=JSON")
        try:
            value = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ConfigError(f"--settings: {key}: not valid JSON: {exc}") from exc
        *parents, leaf = key.split(".")
        node = config
        for part in parents:
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise ConfigError(f"--settings: {key}: {part!r} is both a value and a section")
        if leaf in node:
            raise ConfigError(f"--settings: {key} given twice")
        node[leaf] = value
    return config
