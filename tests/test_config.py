"""Config schemas: their completeness, default filling, and the wording of errors."""

from __future__ import annotations

import re
from collections.abc import Iterator
from typing import Any

import jsonschema
import pytest

from sheared.config import (
    ConfigError,
    ConfigWarning,
    load_schema,
    load_yaml,
    merge_configs,
    package_schema,
    validate,
)
from sheared.simulation import load_run_config

#: Workflow keys without a default: absent unless the user sets them (with everything below
#: them: the sweeps' integrator overrides, whose unset keys leave run_defaults' in force).
OPTIONAL = {"run_defaults.checkpoint", "sweeps.oscillatory.integrator", "sweeps.steady.integrator"}


def optional(path: str) -> bool:
    return any(path == key or path.startswith(key + ".") for key in OPTIONAL)


@pytest.fixture(scope="module")
def workflow_schema(repo_root):
    """The workflow schema with its references to the run schema resolved."""
    return load_schema(repo_root / "workflow" / "schemas" / "config.schema.yaml")


def leaf_properties(schema: dict[str, Any], path: str = "") -> Iterator[tuple[str, dict]]:
    """Every property of the schema, objects included, with its dotted path."""
    for key, sub in schema.get("properties", {}).items():
        here = f"{path}.{key}" if path else key
        yield here, sub
        if sub.get("type") == "object":
            yield from leaf_properties(sub, here)


def is_constrained(sub: dict[str, Any]) -> bool:
    kind = sub.get("type")
    if isinstance(kind, list):  # e.g. [string, array]: each kind constrained
        return bool(kind) and all(is_constrained({**sub, "type": k}) for k in kind)
    if "enum" in sub or "const" in sub or kind in ("boolean", "object"):
        return True
    if kind in ("number", "integer"):
        has_lo = "minimum" in sub or "exclusiveMinimum" in sub
        has_hi = "maximum" in sub or "exclusiveMaximum" in sub
        return has_lo and has_hi
    if kind == "string":
        return "pattern" in sub
    if kind == "array":
        return isinstance(sub.get("items"), dict) and is_constrained(sub["items"])
    return False


def test_workflow_schema_is_valid_2020_12(workflow_schema):
    assert workflow_schema["$schema"].endswith("2020-12/schema")
    jsonschema.Draft202012Validator.check_schema(workflow_schema)


def test_every_key_typed_described_defaulted_and_constrained(workflow_schema):
    problems = []
    for path, sub in leaf_properties(workflow_schema):
        for needed in ("type", "description", "default"):
            if needed not in sub and not (needed == "default" and optional(path)):
                problems.append(f"{path}: no {needed}")
        if not is_constrained(sub):
            problems.append(f"{path}: no range, enum or pattern")
        if sub.get("type") == "object" and sub.get("additionalProperties") is not False:
            problems.append(f"{path}: unknown keys would be accepted")
    assert not problems, problems


def test_schema_defaults_are_themselves_valid(workflow_schema):
    resolved = validate({}, workflow_schema)
    assert resolved["run_defaults"]["N"] == 500
    assert resolved["sweeps"]["oscillatory"]["gamma0"] == [0.05]


def test_default_config_file_is_valid_and_complete(repo_root, workflow_schema):
    raw = load_yaml(repo_root / "config.yaml")
    resolved = validate(raw, workflow_schema, source="config.yaml")
    assert resolved == validate(resolved, workflow_schema)
    # Every schema key appears in the shipped default config, so each is commented there: the
    # run defaults by name in comments (their values are the run schema's), the rest as keys.
    text = (repo_root / "config.yaml").read_text()
    comments = " ".join(line.split("#", 1)[1] for line in text.splitlines() if "#" in line)
    words = comments.replace(",", " ").replace(":", " ").split()
    for path, _ in leaf_properties(workflow_schema):
        if path.startswith("run_defaults.") or optional(path):
            # named in a comment, or set (config.yaml sets few of these)
            assert path.rsplit(".", 1)[1] in words + list(_keys_at(raw, path)), (
                f"config.yaml lacks {path}"
            )
            continue
        node: Any = raw
        for part in path.split("."):
            assert part in node, f"config.yaml lacks {path}"
            node = node[part]


def _keys_at(raw: Any, path: str) -> Iterator[str]:
    """The keys config.yaml sets in the mapping that holds ``path`` (none if it is absent)."""
    node = raw
    for part in path.split(".")[:-1]:
        if not isinstance(node, dict) or part not in node:
            return iter(())
        node = node[part]
    return iter(node) if isinstance(node, dict) else iter(())


def test_run_defaults_are_written_once_in_the_run_schema(repo_root):
    """The workflow schema's run defaults are $refs into the run schema, never values of its
    own, and config.yaml sets none of them."""
    raw = load_yaml(repo_root / "workflow" / "schemas" / "config.schema.yaml")
    run_defaults = raw["properties"]["run_defaults"]
    leaves = [
        (name, node)
        for name, node in run_defaults["properties"].items()
        if "properties" not in node
    ]
    leaves += [
        (f"{name}.{sub}", leaf)
        for name, node in run_defaults["properties"].items()
        for sub, leaf in node.get("properties", {}).items()
    ]
    assert len(leaves) >= 17
    for name, node in leaves:
        assert node["$ref"].startswith("sheared:run.schema.yaml#/properties/"), name
        assert "default" not in node, name
    assert load_yaml(repo_root / "config.yaml")["run_defaults"] == {}
    resolved = validate({}, load_schema(repo_root / "workflow" / "schemas" / "config.schema.yaml"))
    run_schema = package_schema("run")["properties"]
    assert resolved["run_defaults"]["integrator"]["scheme"] == "implicit"
    assert resolved["run_defaults"]["N"] == run_schema["N"]["default"]
    assert (
        resolved["run_defaults"]["packing_min_gap"]
        == (run_schema["initial"]["properties"]["min_gap"]["default"])
    )


def test_unknown_package_reference_is_named():
    with pytest.raises(ConfigError, match="'nope' not found"):
        validate({}, {"properties": {"a": {"$ref": "sheared:run.schema.yaml#/properties/nope"}}})


@pytest.mark.parametrize(
    ("raw", "key", "value"),
    [
        ({"run_defaults": {"eps2": "1e-6"}}, "run_defaults.eps2", 1e-6),
        ({"run_defaults": {"N": "50"}}, "run_defaults.N", 50),
        ({"sweeps": {"oscillatory": {"Sr": [1.0, "1e3"]}}}, "sweeps.oscillatory.Sr[1]", 1000.0),
    ],
)
def test_numeric_strings_are_read_as_numbers_with_a_warning(workflow_schema, raw, key, value):
    with pytest.warns(ConfigWarning, match=rf"key '{re.escape(key)}' = '[0-9e.-]+' is a string"):
        resolved = validate(raw, workflow_schema, source="my.yaml")
    node: Any = resolved
    for part in re.split(r"\.|\[", key):
        node = node[int(part[:-1])] if part.endswith("]") else node[part]
    assert node == value and type(node) is type(value)


def test_run_schema_reads_numeric_strings_too():
    with pytest.warns(ConfigWarning, match="key 'integrator.cg_tolerance'"):
        run = load_run_config({"integrator": {"cg_tolerance": "1e-7"}})
    assert run["integrator"]["cg_tolerance"] == 1e-7
    # Sr admits the string "inf": it stays a string; a non-number stays an error
    assert load_run_config({"Sr": "inf"})["Sr"] == "inf"
    with pytest.raises(ConfigError, match=r"key 'N' = '1\.5'"):
        load_run_config({"N": "1.5"})


def test_shipped_default_config_keys_all_carry_a_comment(repo_root):
    for number, line in enumerate((repo_root / "config.yaml").read_text().splitlines(), 1):
        stripped = line.strip()
        if stripped and not stripped.startswith("#"):
            assert "#" in line or stripped.endswith(":"), f"config.yaml:{number} has no comment"


@pytest.mark.parametrize(
    ("bad", "expected"),
    [
        ({"sweeps": {"oscillatory": {"phii": [0.4]}}}, "unknown key 'sweeps.oscillatory.phii'"),
        ({"sweeps": {"oscillatory": {"phii": [0.4]}}}, "did you mean 'phi'"),
        ({"run_defaults": {"mu_c": "high"}}, "key 'run_defaults.mu_c' = 'high'"),
        ({"run_defaults": {"N": 1}}, "integer in [2, 1000000]"),
        ({"sweeps": {"steady": {"phi": [0.4, 0.7]}}}, "key 'sweeps.steady.phi[1]' = 0.7"),
        ({"figures": {"formats": ["gif"]}}, "one of 'pdf', 'png', 'svg'"),
        ({"colour": "blue"}, "unknown key 'colour'"),
    ],
)
def test_errors_name_the_key_and_what_is_allowed(workflow_schema, bad, expected):
    with pytest.raises(ConfigError) as info:
        validate(bad, workflow_schema, source="bad.yaml")
    message = str(info.value)
    assert message.startswith("bad.yaml:")
    assert expected in message


def test_all_errors_reported_at_once(workflow_schema):
    bad = {"run_defaults": {"N": 0, "mu_c": -1}, "typo": 1}
    with pytest.raises(ConfigError, match="3 invalid setting"):
        validate(bad, workflow_schema)


def test_yaml_syntax_error_names_file_and_line(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("a: 1\nb: [1, 2\nc: 3\n")
    with pytest.raises(ConfigError, match=r"broken\.yaml: line \d+, column \d+"):
        load_yaml(path)


def test_missing_file_is_a_config_error(tmp_path):
    with pytest.raises(ConfigError, match="cannot read"):
        load_yaml(tmp_path / "absent.yaml")


@pytest.mark.parametrize(
    "compare",
    ["", "data/simulations/run_length_N500.json", [], ["a.json", "b/c.json"]],
)
def test_run_length_compare_takes_one_file_or_a_list(workflow_schema, compare):
    filled = validate({"run_length": {"compare": compare}}, workflow_schema)
    assert filled["run_length"]["compare"] == compare


@pytest.mark.parametrize(
    ("compare", "expected"),
    [
        (["a.json", ""], "key 'run_length.compare[1]' = ''"),
        (["a.json", "a.json"], "non-unique"),
        (["a b.json"], "key 'run_length.compare[0]' = 'a b.json'"),
        ("a b.json", "key 'run_length.compare' = 'a b.json'"),
        (3, "string or array"),
    ],
)
def test_run_length_compare_rejects_bad_files(workflow_schema, compare, expected):
    with pytest.raises(ConfigError) as info:
        validate({"run_length": {"compare": compare}}, workflow_schema)
    assert expected in str(info.value)


@pytest.mark.parametrize("name", ["ci.yaml", "authors.yaml", "paper.yaml"])
def test_shipped_configs_name_existing_compare_files(repo_root, workflow_schema, name):
    config = merge_configs(
        load_yaml(repo_root / "config.yaml"), load_yaml(repo_root / "workflow" / "configs" / name)
    )
    compare = validate(config, workflow_schema)["run_length"]["compare"]
    files = [compare] if isinstance(compare, str) else compare
    assert all((repo_root / f).is_file() for f in files if f), files
