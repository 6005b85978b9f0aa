"""The repository stands on its own: no tracked file points to a path outside it."""

from __future__ import annotations

import shutil
import subprocess

import pytest

# Spelled in pieces, so that this file does not match itself.
OUTSIDE = ("../" + "shared", "/work/" + "shared", "shared/" + "spec")


def tracked_files(repo_root):
    if shutil.which("git") is None or not (repo_root / ".git").exists():
        pytest.skip("not a git checkout")
    listing = subprocess.run(
        ["git", "ls-files", "-z"], cwd=repo_root, capture_output=True, check=True
    ).stdout.decode()
    return [repo_root / name for name in listing.split("\0") if name]


def test_no_tracked_file_refers_outside_the_repository(repo_root):
    files = tracked_files(repo_root)
    assert len(files) > 100
    hits = []
    for path in files:
        if not path.is_file():
            continue  # deleted in the work tree, not yet committed
        text = path.read_bytes().decode("utf-8", errors="replace")
        for number, line in enumerate(text.splitlines(), 1):
            hits += [
                f"{path.relative_to(repo_root)}:{number}: {line.strip()}"
                for s in OUTSIDE
                if s in line
            ]
    assert not hits, "\n".join(hits)


def test_the_model_and_the_claims_are_documented_in_the_repository(repo_root):
    model = " ".join((repo_root / "docs" / "model.md").read_text().split())
    for needed in (
        "Lubrication",
        "Lees–Edwards",
        "Sr = 6 eta_0 eps^2 a gamma0 omega / A",
        "column 2",
    ):
        assert needed in model, needed
    claims = " ".join((repo_root / "docs" / "claims.md").read_text().split())
    for needed in ("Sr_c ~ 100", "beta = -0.40", "n^-3.33", "4e-19 J", "18.8", "0.82"):
        assert needed in claims, needed
