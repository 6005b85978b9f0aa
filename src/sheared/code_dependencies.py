"""Which of sheared's own source files a command can run: the workflow's code inputs.

Snakemake reruns a rule when an input is newer than its outputs, but it tracks only the rule's
own shell command, not the Python it calls. So each rule lists, as inputs, the source files of
the package modules its command imports, found here from the import statements (read with
:mod:`ast`, never executed, so the workflow's start stays fast) rather than from a list kept by
hand, which goes stale as soon as a module gains an import.

Rules followed, starting from one or more *roots* (dotted module names, or paths of scripts):

* ``import a.b`` and ``from a.b import c`` anywhere in a module count, inside functions too
  (the package imports heavy modules lazily); imports under ``if TYPE_CHECKING:`` do not.
* ``from a.b import c`` follows the submodule ``a.b.c`` if there is one, else the module
  ``a.b`` (``c`` is a name defined or re-exported there); ``import a.b`` follows ``a`` and
  ``a.b``; relative imports resolve against the importing module's package.
* The ``__init__.py`` of each enclosing package of a followed module counts as a file (Python
  runs it on import), but its own imports are followed only when a name is taken from it:
  ``sheared/analysis/__init__.py`` re-exports every analysis module, and a rule that runs
  :mod:`sheared.analysis.tables` computes nothing with the others.
* Only sheared's own modules count (and, for a script, modules beside it, such as the
  benchmarks' ``_common.py``); third-party and standard-library imports are skipped.
* A module imported by a computed name (``importlib.import_module(f"...{name}")``) cannot be
  seen: give it as a root (the figure rules do).
"""

from __future__ import annotations

import ast
import os
from collections.abc import Iterable
from pathlib import Path

#: The folder of the ``sheared`` package whose files are resolved (this one's).
PACKAGE_DIR = Path(__file__).resolve().parent
PACKAGE = "sheared"


def module_file(name: str, package_dir: Path = PACKAGE_DIR) -> Path | None:
    """Source file of the sheared module ``name`` (``__init__.py`` for a package), or None
    if ``name`` is not one of sheared's modules."""
    parts = name.split(".")
    if parts[0] != package_dir.name:
        return None
    base = package_dir.joinpath(*parts[1:])
    for candidate in (base / "__init__.py", base.with_suffix(".py")):
        if candidate.is_file():
            return candidate
    return None


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _import_nodes(tree: ast.AST) -> Iterable[ast.Import | ast.ImportFrom]:
    """Every import statement that can execute (``if TYPE_CHECKING:`` bodies left out)."""
    stack = [tree]
    while stack:
        node = stack.pop()
        if isinstance(node, ast.Import | ast.ImportFrom):
            yield node
            continue
        if isinstance(node, ast.If) and _is_type_checking(node.test):
            stack.extend(node.orelse)
            continue
        stack.extend(ast.iter_child_nodes(node))


def imported_names(path: Path, module: str | None) -> set[tuple[str, str | None]]:
    """``(module, name)`` pairs imported by the file: ``name`` is the name taken by
    ``from module import name`` and None for ``import module``. ``module`` is the file's own
    dotted name (None for a script), used to resolve relative imports."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    is_package = path.name == "__init__.py"
    out: set[tuple[str, str | None]] = set()
    for node in _import_nodes(tree):
        if isinstance(node, ast.Import):
            out.update((alias.name, None) for alias in node.names)
            continue
        base = node.module or ""
        if node.level:
            if module is None:
                raise ValueError(f"{path}: a relative import in a script")
            anchor = module.split(".")
            if not is_package:
                anchor = anchor[:-1]
            anchor = anchor[: len(anchor) - (node.level - 1)]
            base = ".".join([*anchor, *([base] if base else [])])
        out.update((base, alias.name) for alias in node.names)
    return out


def _parents(name: str) -> list[str]:
    parts = name.split(".")
    return [".".join(parts[:k]) for k in range(1, len(parts))]


def module_files(*roots: str | os.PathLike[str], package_dir: Path = PACKAGE_DIR) -> list[str]:
    """Sorted source files of ``roots`` and of every sheared module they import (module
    docstring). A root is a dotted module name (``"sheared.analysis.cli"``) or the path of a
    script (``"benchmarks/engine.py"``), whose neighbouring modules count as its own."""
    files: set[Path] = set()
    # (dotted name or None for a script, file, folder of a script's local modules)
    todo: list[tuple[str | None, Path, Path | None]] = []
    seen: set[Path] = set()

    def follow(name: str, local_dir: Path | None) -> None:
        if local_dir is not None and "." not in name and (local_dir / f"{name}.py").is_file():
            todo.append((None, local_dir / f"{name}.py", local_dir))
            return
        path = module_file(name, package_dir)
        if path is None:
            return
        for parent in _parents(name):
            init = module_file(parent, package_dir)
            if init is not None:
                files.add(init)
        todo.append((name, path, None))

    for root in roots:
        text = os.fspath(root)
        if text.endswith(".py"):
            path = Path(text).resolve()
            if not path.is_file():
                raise FileNotFoundError(f"{text}: script not found")
            todo.append((None, path, path.parent))
        else:
            if module_file(text, package_dir) is None:
                raise ValueError(f"{text}: not a module of the {package_dir.name} package")
            follow(text, None)
    while todo:
        name, path, local_dir = todo.pop()
        if path in seen:
            continue
        seen.add(path)
        files.add(path)
        for module, imported in imported_names(path, name):
            if imported is None:
                for parent in [*_parents(module), module]:
                    follow(parent, local_dir)
            elif module_file(f"{module}.{imported}", package_dir) is not None:
                follow(f"{module}.{imported}", None)
            else:
                follow(module, local_dir)
    return sorted(str(p) for p in files)
