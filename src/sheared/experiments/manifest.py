"""The manifest of experimental exports: which files exist and what their samples are.

``data/experiments/manifest.yaml`` lists every export with its sample metadata (volume
fraction phi, sample name, solvent viscosity eta0 in Pa s, temperature in degC, particle radius
in m). It is validated against ``sheared/schemas/manifest.schema.yaml``; schema errors name the
key path and its line. The folder and the manifest must agree: an export file that is not
listed, or an entry whose file is missing, is an error. Nothing is guessed from file names.
"""

from __future__ import annotations

import hashlib
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from sheared.config import ConfigError, fill_defaults, package_schema, validate
from sheared.experiments.errors import ManifestError

KeyPath = tuple[str | int, ...]


@dataclass(frozen=True)
class ExportEntry:
    """One manifest entry, resolved. Units: eta0 Pa s, temperature degC, particle_radius m."""

    index: int
    file: str
    path: Path
    sample: str
    phi: float
    eta0: float
    temperature: float
    particle_radius: float
    protocol: str
    layout: str
    steps: tuple[str, ...]
    synthetic: bool
    notes: str

    @property
    def key(self) -> str:
        """Key path of the entry in the manifest, e.g. ``exports[2]``."""
        return f"exports[{self.index}]"


@dataclass
class Manifest:
    """A validated manifest: its entries, resolved content, sha256 and key-path line numbers."""

    path: Path
    data: dict[str, Any]
    entries: list[ExportEntry]
    sha256: str
    lines: dict[KeyPath, int]

    @property
    def folder(self) -> Path:
        """The folder the entries' paths are relative to."""
        return self.path.parent

    @property
    def data_label(self) -> str:
        """Label of products made from synthetic entries."""
        return str(self.data["data_label"])

    def line_of(self, *keys: str | int) -> int:
        """Line (1-based) of the key path ``keys`` or of its closest listed parent."""
        path: KeyPath = tuple(keys)
        while path and path not in self.lines:
            path = path[:-1]
        return self.lines.get(path, 1)

    def error(self, problem: str, *keys: str | int) -> ManifestError:
        """A :class:`ManifestError` located at key path ``keys``."""
        return ManifestError(self.path, self.line_of(*keys), _dotted(keys), problem)


def manifest_schema() -> dict[str, Any]:
    """The manifest's JSON Schema (2020-12)."""
    return package_schema("manifest")


def load_manifest(path: str | os.PathLike[str], *, check_folder: bool = True) -> Manifest:
    """Read and validate a manifest, and check it against the files on disk.

    Parameters
    ----------
    path:
        The manifest YAML.
    check_folder:
        Also require every file matching ``export_patterns`` in the manifest's folder to be
        listed (set False to read a manifest whose folder holds other exports).

    Raises
    ------
    sheared.config.ConfigError
        For YAML or schema errors (key path and line named).
    ManifestError
        For an entry whose file does not exist, a file listed twice, or an unlisted export.
    """
    path = Path(path)
    try:
        raw_bytes = path.read_bytes()
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read: {exc.strerror}") from exc
    text = raw_bytes.decode("utf-8")
    try:
        raw = yaml.safe_load(text)
        lines = _line_map(yaml.compose(text))
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise ConfigError(f"{path}:{where}: invalid YAML: {exc}") from exc
    schema = manifest_schema()
    try:
        data = validate(raw, schema, source=str(path))
    except ConfigError as exc:
        raise ConfigError(_with_lines(str(exc), lines)) from None
    item_schema = schema["properties"]["exports"]["items"]
    data["exports"] = [fill_defaults(item, item_schema) for item in data["exports"]]
    manifest = Manifest(path, data, [], hashlib.sha256(raw_bytes).hexdigest(), lines)
    manifest.entries = [_entry(manifest, i, item) for i, item in enumerate(data["exports"])]
    _check_entries(manifest)
    if check_folder:
        _check_unlisted(manifest)
    return manifest


def resolve_manifest_path(
    path: str | os.PathLike[str], base: str | os.PathLike[str] | None = None
) -> str:
    """Where a configured manifest is: as given if it exists (or is absolute), else under
    ``base`` (the workflow's folder, where the shipped ``data/`` lives) if it exists there."""
    given = Path(path)
    if base is not None and not given.is_absolute() and not given.exists():
        shipped = Path(base) / given
        if shipped.exists():
            return str(shipped)
    return str(given)


def listed_files(path: str | os.PathLike[str]) -> list[str]:
    """Paths of every export the manifest lists (inputs of the workflow rule).

    Paths are as seen from the current directory (the manifest's folder joined with each
    entry's file). The manifest is fully validated, so a bad manifest stops the workflow at
    parse time with the same message as the ingestion would give.
    """
    manifest = load_manifest(path)
    folder = os.path.dirname(os.fspath(path))
    return [os.path.normpath(os.path.join(folder, e.file)) for e in manifest.entries]


def _entry(manifest: Manifest, index: int, item: Mapping[str, Any]) -> ExportEntry:
    return ExportEntry(
        index=index,
        file=item["file"],
        path=manifest.folder / item["file"],
        sample=item["sample"],
        phi=float(item["phi"]),
        eta0=float(item["eta0"]),
        temperature=float(item["temperature"]),
        particle_radius=float(item["particle_radius"]),
        protocol=item["protocol"],
        layout=item["layout"],
        steps=tuple(item["steps"]),
        synthetic=bool(item["synthetic"]),
        notes=item["notes"],
    )


def _check_entries(manifest: Manifest) -> None:
    seen: dict[str, int] = {}
    for entry in manifest.entries:
        if ".." in Path(entry.file).parts:
            raise manifest.error(
                "'..' is not allowed in file paths", "exports", entry.index, "file"
            )
        norm = os.path.normcase(os.path.normpath(entry.file))
        if norm in seen:
            raise manifest.error(
                f"file '{entry.file}' is already listed as exports[{seen[norm]}]",
                "exports",
                entry.index,
                "file",
            )
        seen[norm] = entry.index
        if not entry.path.is_file():
            raise manifest.error(
                f"manifest entry without its file: '{entry.file}' does not exist in "
                f"{manifest.folder}",
                "exports",
                entry.index,
                "file",
            )


def _check_unlisted(manifest: Manifest) -> None:
    listed = {os.path.normcase(os.path.normpath(e.file)) for e in manifest.entries}
    folder = manifest.folder
    for pattern in manifest.data["export_patterns"]:
        for candidate in sorted(folder.glob(pattern)):
            if not candidate.is_file() or candidate.resolve() == manifest.path.resolve():
                continue
            rel = candidate.relative_to(folder).as_posix()
            if os.path.normcase(os.path.normpath(rel)) not in listed:
                raise manifest.error(
                    f"export file '{rel}' in {folder} is missing from the manifest (it matches "
                    f"export_patterns '{pattern}'): add an entry with its sample, phi, eta0, "
                    "temperature and particle_radius, or move the file away",
                    "exports",
                )


def _line_map(node: yaml.Node | None, path: KeyPath = ()) -> dict[KeyPath, int]:
    lines: dict[KeyPath, int] = {}
    if node is None:
        return lines
    lines.setdefault(path, node.start_mark.line + 1)
    if isinstance(node, yaml.MappingNode):
        for key_node, value_node in node.value:
            sub = (*path, str(key_node.value))
            lines[sub] = key_node.start_mark.line + 1
            lines.update({k: v for k, v in _line_map(value_node, sub).items() if k != sub})
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            lines.update(_line_map(item, (*path, i)))
    return lines


def _dotted(keys: tuple[str | int, ...]) -> str:
    out = ""
    for part in keys:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out or "<top level>"


def _parse_dotted(text: str) -> KeyPath:
    parts: list[str | int] = []
    for name, index in re.findall(r"([^.\[\]]+)|\[(\d+)\]", text):
        parts.append(int(index) if index else name)
    return tuple(parts)


def _with_lines(message: str, lines: Mapping[KeyPath, int]) -> str:
    """Append ``(line N)`` to each schema-error line that names a key path."""
    out = []
    for row in message.splitlines():
        match = re.search(r"key '([^']*)'", row)
        if match:
            path = _parse_dotted(match.group(1))
            while path and path not in lines:
                path = path[:-1]
            if path in lines:
                row += f" (line {lines[path]})"
        out.append(row)
    return "\n".join(out)
