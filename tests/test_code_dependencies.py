"""The import graph behind the workflow's code inputs (sheared.code_dependencies), on a
made-up package with known answers and on the real one."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest

from sheared.code_dependencies import PACKAGE_DIR, module_file, module_files


def _write(root: Path, files: dict[str, str]) -> None:
    for name, text in files.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text))


@pytest.fixture()
def package(tmp_path) -> Path:
    """``sheared/`` with a subpackage whose ``__init__`` re-exports a module."""
    _write(
        tmp_path,
        {
            "sheared/__init__.py": "from sheared.version import VERSION\n",
            "sheared/version.py": "VERSION = '1'\n",
            "sheared/heavy.py": "import numpy\n",
            "sheared/pkg/__init__.py": "from sheared.pkg.reexported import helper\n",
            "sheared/pkg/reexported.py": "def helper(): ...\n",
            "sheared/pkg/a.py": """
                from typing import TYPE_CHECKING

                import numpy as np

                from sheared.pkg import sub
                from . import relative
                from .sibling import thing

                if TYPE_CHECKING:
                    from sheared.pkg.typing_only import T
                else:
                    from sheared.pkg.runtime_branch import R


                def lazy():
                    from sheared.pkg.lazy import g

                    return g
                """,
            "sheared/pkg/sub.py": "",
            "sheared/pkg/relative.py": "",
            "sheared/pkg/sibling.py": "thing = 1\n",
            "sheared/pkg/typing_only.py": "",
            "sheared/pkg/runtime_branch.py": "R = 1\n",
            "sheared/pkg/lazy.py": "import sheared.heavy\n",
            "sheared/pkg/by_name.py": "from sheared.pkg import helper\n",
            "scripts/run.py": "from _local import x\nimport sheared.pkg.sub\n",
            "scripts/_local.py": "from sheared.pkg.sibling import thing as x\n",
        },
    )
    return tmp_path / "sheared"


def _names(files: list[str], root: Path) -> set[str]:
    return {Path(f).relative_to(root.parent).as_posix() for f in files}


def test_module_file_resolves_modules_and_packages(package):
    assert module_file("sheared.pkg", package) == package / "pkg" / "__init__.py"
    assert module_file("sheared.pkg.a", package) == package / "pkg" / "a.py"
    assert module_file("sheared.pkg.missing", package) is None
    assert module_file("numpy", package) is None


def test_imports_are_followed_inside_functions_and_relative_ones_resolved(package):
    found = _names(module_files("sheared.pkg.a", package_dir=package), package)
    assert found == {
        "sheared/__init__.py",  # run on import: counted, its re-exports not followed
        "sheared/pkg/__init__.py",
        "sheared/pkg/a.py",
        "sheared/pkg/sub.py",  # from sheared.pkg import <submodule>
        "sheared/pkg/relative.py",  # from . import relative
        "sheared/pkg/sibling.py",  # from .sibling import thing
        "sheared/pkg/runtime_branch.py",  # the else of `if TYPE_CHECKING:` runs
        "sheared/pkg/lazy.py",  # imported inside a function
        "sheared/heavy.py",  # `import sheared.heavy` in lazy.py
        "sheared/version.py",  # `import sheared.heavy` runs sheared/__init__ by name
    }


def test_a_name_taken_from_a_package_follows_its_init(package):
    found = _names(module_files("sheared.pkg.by_name", package_dir=package), package)
    assert "sheared/pkg/reexported.py" in found
    # ... which a module importing only submodules of the package does not
    assert "sheared/pkg/reexported.py" not in _names(
        module_files("sheared.pkg.a", package_dir=package), package
    )


def test_a_script_counts_its_neighbours_and_the_package_modules_they_import(package):
    script = package.parent / "scripts" / "run.py"
    found = _names(module_files(script, package_dir=package), package)
    assert found == {
        "scripts/run.py",
        "scripts/_local.py",
        "sheared/__init__.py",
        "sheared/version.py",  # `import sheared.pkg.sub` binds `sheared`: its init runs
        "sheared/pkg/__init__.py",
        "sheared/pkg/reexported.py",
        "sheared/pkg/sub.py",
        "sheared/pkg/sibling.py",
    }


def test_bad_roots_are_named(package):
    with pytest.raises(ValueError, match=r"sheared\.nothing: not a module of the sheared package"):
        module_files("sheared.nothing", package_dir=package)
    with pytest.raises(FileNotFoundError, match=r"missing\.py: script not found"):
        module_files(package / "missing.py", package_dir=package)


def _real(*roots: str) -> set[str]:
    return {Path(f).relative_to(PACKAGE_DIR).as_posix() for f in module_files(*roots)}


def test_the_real_commands_reach_the_modules_the_lists_by_hand_missed():
    # The hand-written lists left these out: editing eta0 did not rerun `hamaker`.
    fits = _real("sheared.analysis.workflow_cli")
    assert {"analysis/parameters.py", "analysis/_common.py", "analysis/geometry.py"} <= fits
    assert {"analysis/hamaker_product.py", "analysis/tables.py"} <= fits
    per_run = _real("sheared.analysis.cli")
    assert {"analysis/run_analysis.py", "analysis/geometry.py", "analysis/stats.py"} <= per_run
    # the per-run analysis runs none of the fits, nor the engine
    assert not {"analysis/hamaker_product.py", "analysis/rheology_fits.py"} & per_run
    assert not any(f.startswith("kernels/") for f in per_run | fits)
    assert "analysis/parameters.py" in _real("sheared.experiments.cli")
