"""The manifest: its schema, validation messages and agreement with the files on disk."""

from __future__ import annotations

import re
import shutil

import jsonschema
import pytest
import yaml
from experiments_helpers import ARES, manifest_text
from test_config import is_constrained, leaf_properties

from sheared.config import ConfigError
from sheared.experiments import SYNTHETIC_LABEL
from sheared.experiments.errors import ManifestError
from sheared.experiments.manifest import listed_files, load_manifest, manifest_schema


@pytest.fixture(scope="module")
def schema():
    return manifest_schema()


def all_properties(schema):
    """Every property of the schema, descending into array items."""
    for path, sub in leaf_properties(schema):
        yield path, sub
        items = sub.get("items", {})
        if sub.get("type") == "array" and items.get("type") == "object":
            for sub_path, item in all_properties(items):
                yield f"{path}[].{sub_path}", item


def test_schema_is_valid_2020_12(schema):
    assert schema["$schema"].endswith("2020-12/schema")
    jsonschema.Draft202012Validator.check_schema(schema)


def constrained(sub):
    """Like the workflow-config rule, but free text may be limited by length instead."""
    if sub.get("type") == "string" and "maxLength" in sub:
        return True
    if sub.get("type") == "array" and isinstance(sub.get("items"), dict):
        return constrained(sub["items"])
    return is_constrained(sub)


def test_every_key_typed_described_constrained(schema):
    entry_required = set(schema["properties"]["exports"]["items"]["required"])
    problems = []
    for path, sub in all_properties(schema):
        for needed in ("type", "description"):
            if needed not in sub:
                problems.append(f"{path}: no {needed}")
        # required metadata (phi, eta0, ...) must never be defaulted: they are never guessed
        leaf = path.rsplit(".", 1)[-1]
        if ("[]" in path and leaf in entry_required) or path == "exports":
            if "default" in sub:
                problems.append(f"{path}: a required key has a default")
        elif "default" not in sub:
            problems.append(f"{path}: no default")
        if not constrained(sub):
            problems.append(f"{path}: no range, enum, pattern or length limit")
    assert not problems, problems
    assert schema["properties"]["data_label"]["default"] == SYNTHETIC_LABEL


def test_shipped_manifest_is_valid_and_complete(repo_root):
    manifest = load_manifest(repo_root / "data" / "experiments" / "manifest.yaml")
    assert [e.file for e in manifest.entries] == [
        "synthetic_phi20.txt",
        "synthetic_phi30.txt",
        "synthetic_phi40.txt",
    ]
    assert all(e.synthetic for e in manifest.entries)
    assert manifest.data_label == SYNTHETIC_LABEL
    model = yaml.safe_load(
        (repo_root / "data" / "experiments" / "synthetic_model.yaml").read_text()
    )
    assert [e.phi for e in manifest.entries] == model["volume_fractions"]
    for entry in manifest.entries:
        assert entry.eta0 == model["fluid"]["eta0"]
        assert entry.temperature == model["fluid"]["temperature"]
        assert entry.particle_radius == model["particles"]["radius"]


def test_listed_files_are_paths_from_the_working_directory(tmp_path, monkeypatch):
    shutil.copy(ARES, tmp_path / "ares.txt")
    (tmp_path / "m.yaml").write_text(manifest_text({"file": "ares.txt"}))
    monkeypatch.chdir(tmp_path.parent)
    assert listed_files(f"{tmp_path.name}/m.yaml") == [f"{tmp_path.name}/ares.txt"]


def test_defaults_filled_in_entries(tmp_path):
    shutil.copy(ARES, tmp_path / "ares.txt")
    (tmp_path / "m.yaml").write_text(manifest_text({"file": "ares.txt"}))
    (entry,) = load_manifest(tmp_path / "m.yaml").entries
    assert (entry.protocol, entry.layout, entry.steps, entry.synthetic) == (
        "auto",
        "auto",
        (),
        False,
    )
    assert entry.path == tmp_path / "ares.txt"


def test_file_missing_from_manifest(tmp_path):
    shutil.copy(ARES, tmp_path / "ares.txt")
    shutil.copy(ARES, tmp_path / "forgotten.txt")
    path = tmp_path / "m.yaml"
    path.write_text(manifest_text({"file": "ares.txt"}))
    with pytest.raises(
        ManifestError,
        match=re.escape(f"{path}:2: column 'exports': export file 'forgotten.txt' in ")
        + ".*missing from the manifest",
    ):
        load_manifest(path)
    # files that are not exports (by export_patterns) do not count
    (tmp_path / "forgotten.txt").rename(tmp_path / "forgotten.dat")
    load_manifest(path)


def test_manifest_entry_without_its_file(tmp_path):
    shutil.copy(ARES, tmp_path / "ares.txt")
    path = tmp_path / "m.yaml"
    path.write_text(manifest_text({"file": "ares.txt"}, {"file": "gone.txt"}))
    line = path.read_text().split("\n").index("  - file: gone.txt") + 1
    with pytest.raises(
        ManifestError,
        match=re.escape(f"{path}:{line}: column 'exports[1].file': manifest entry without its file")
        + ".*'gone.txt' does not exist",
    ):
        load_manifest(path)


def test_file_listed_twice(tmp_path):
    shutil.copy(ARES, tmp_path / "ares.txt")
    path = tmp_path / "m.yaml"
    path.write_text(manifest_text({"file": "ares.txt"}, {"file": "ares.txt"}))
    with pytest.raises(ManifestError, match=r"exports\[1\]\.file.*already listed as exports\[0\]"):
        load_manifest(path)


@pytest.mark.parametrize(
    ("entry", "expected"),
    [
        ({"phi": 0.9}, r"key 'exports\[0\]\.phi' = 0\.9.*\(line 5\)"),
        ({"eta0": "thick"}, r"key 'exports\[0\]\.eta0' = 'thick'.*\(line 6\)"),
        ({"protocol": "creep"}, r"one of 'auto', 'oscillation', 'steady_shear'"),
        ({"phii": 0.4}, r"unknown key 'exports\[0\]\.phii' \(did you mean 'phi'\?\)"),
    ],
)
def test_schema_errors_name_key_and_line(tmp_path, entry, expected):
    shutil.copy(ARES, tmp_path / "ares.txt")
    path = tmp_path / "m.yaml"
    path.write_text(manifest_text({"file": "ares.txt", **entry}))
    with pytest.raises(ConfigError, match=expected) as info:
        load_manifest(path)
    assert str(info.value).startswith(f"{path}:")


def test_required_metadata_is_never_guessed(tmp_path):
    shutil.copy(ARES, tmp_path / "phi40_eta15.8.txt")
    path = tmp_path / "m.yaml"
    path.write_text("manifest_version: 1\nexports:\n  - file: phi40_eta15.8.txt\n")
    with pytest.raises(ConfigError) as info:
        load_manifest(path)
    for key in ("sample", "phi", "eta0", "temperature", "particle_radius"):
        assert f"'{key}' is a required property" in str(info.value)


def test_paths_may_not_leave_the_folder(tmp_path):
    path = tmp_path / "m.yaml"
    path.write_text(manifest_text({"file": "/etc/passwd"}))
    with pytest.raises(ConfigError, match=r"exports\[0\]\.file"):
        load_manifest(path)
