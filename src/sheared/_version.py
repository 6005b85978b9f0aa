"""The package version, from git when running from a checkout, else from the installed metadata."""

from __future__ import annotations

import functools
import subprocess
from importlib import metadata
from pathlib import Path

_PACKAGE_DIR = Path(__file__).resolve().parent


@functools.cache
def installed_version() -> str:
    """Version string recorded in the installed distribution metadata."""
    try:
        return metadata.version("sheared")
    except metadata.PackageNotFoundError:
        return "0+unknown"


@functools.cache
def git_describe() -> str | None:
    """``git describe --tags --always --dirty`` of the checkout holding this package, or None.

    None when the package is not inside a git work tree (an installed wheel) or git is missing.
    """
    try:
        top = subprocess.run(
            ["git", "-C", str(_PACKAGE_DIR), "rev-parse", "--show-toplevel"],
            capture_output=True,
            text=True,
            check=True,
            timeout=10,
        ).stdout.strip()
        if not top or not _PACKAGE_DIR.is_relative_to(Path(top).resolve()):
            return None
        described = subprocess.run(
            ["git", "-C", top, "describe", "--tags", "--always", "--dirty"],
            capture_output=True,
            text=True,
            check=True,
            timeout=10,
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return described or None


def full_version() -> str:
    """Installed version plus the git description when available, e.g. ``0.1.0+g1a2b3c4-dirty``."""
    described = git_describe()
    base = installed_version()
    return f"{base} (git {described})" if described else base


__version__ = installed_version()
