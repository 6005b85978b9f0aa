"""Compare two directories of run files (and claims tables) bit for bit.

Usage: python benchmarks/compare_runs.py BEFORE_DIR AFTER_DIR [--claims BEFORE.csv AFTER.csv]

Every data variable and coordinate of every ``*.nc`` file found under BEFORE_DIR must exist in
the file of the same relative path under AFTER_DIR with equal dtype, shape and values
(``np.array_equal`` with NaN equal to NaN). Global attributes are compared too, except the
provenance ones that change from run to run (wall time, versions, dates, config hashes).
Exits 1 and lists every difference if anything differs.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import xarray as xr

#: Global attributes that record when, where and with what code a file was made.
PROVENANCE_ATTRS = {
    "wall_time_s",
    "sheared_version",
    "package_version",
    "library_versions",
    "created",
    "history",
    "date_created",
    "git_describe",
    "source",
    "platform",
}


def _equal(a: np.ndarray, b: np.ndarray) -> bool:
    if a.dtype != b.dtype or a.shape != b.shape:
        return False
    if a.dtype.kind in "fc":
        return bool(np.array_equal(a, b, equal_nan=True))
    return bool(np.array_equal(a, b))


def compare_files(before: Path, after: Path) -> list[str]:
    """Differences between two run files (empty if identical up to provenance)."""
    problems = []
    with xr.open_dataset(before) as a, xr.open_dataset(after) as b:
        names_a = set(a.variables)
        names_b = set(b.variables)
        for name in sorted(names_a - names_b):
            problems.append(f"{after}: variable {name} missing")
        for name in sorted(names_b - names_a):
            problems.append(f"{after}: new variable {name}")
        for name in sorted(names_a & names_b):
            va, vb = a[name].values, b[name].values
            if not _equal(va, vb):
                detail = ""
                if va.shape == vb.shape and va.dtype.kind in "fc":
                    detail = f" (max |diff| {np.nanmax(np.abs(va - vb)):.3g})"
                problems.append(f"{after}: variable {name} differs{detail}")
        for key in sorted(set(a.attrs) | set(b.attrs)):
            if key in PROVENANCE_ATTRS:
                continue
            if key not in b.attrs:
                problems.append(f"{after}: attribute {key} missing")
            elif key not in a.attrs:
                continue  # a new attribute (recorded in addition) is not a change of results
            elif str(a.attrs[key]) != str(b.attrs[key]):
                problems.append(
                    f"{after}: attribute {key} = {b.attrs[key]!r}, before {a.attrs[key]!r}"
                )
    return problems


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("before", type=Path)
    parser.add_argument("after", type=Path)
    parser.add_argument("--claims", nargs=2, type=Path, metavar=("BEFORE", "AFTER"))
    args = parser.parse_args(argv)
    problems: list[str] = []
    files = sorted(args.before.rglob("*.nc"))
    for path in files:
        other = args.after / path.relative_to(args.before)
        if not other.exists():
            problems.append(f"{other}: missing")
            continue
        problems += compare_files(path, other)
    if args.claims:
        a, b = (p.read_text() for p in args.claims)
        if a != b:
            problems.append(f"{args.claims[1]} differs from {args.claims[0]}")
    for line in problems:
        print(line)
    print(f"compared {len(files)} run files: {len(problems)} differences")
    return 1 if problems or not files else 0


if __name__ == "__main__":
    sys.exit(main())
