"""Shared test fixtures."""

from __future__ import annotations

from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parents[1]
FIXTURES = Path(__file__).resolve().parent / "fixtures"


@pytest.fixture(scope="session")
def repo_root() -> Path:
    """The repository checkout holding this test suite."""
    return REPO_ROOT


@pytest.fixture(scope="session")
def products(tmp_path_factory):
    """A synthetic sweep with every product of the workflow (tests/pipeline_helpers.py)."""
    from pipeline_helpers import build_products

    return build_products(tmp_path_factory.mktemp("products"))
