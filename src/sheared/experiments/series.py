"""The series of an ingestion: the steps of the manifest's exports to use, with their protocol.

Every export is read (identities checked on load), each step is classified as oscillation or
steady shear from the columns it carries and its required columns are checked; rows lacking a
needed value are left out with an IngestWarning naming their lines (:func:`usable_rows`).
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from sheared.experiments import DEFAULT_RTOL, quantities
from sheared.experiments.errors import IngestWarning, MissingColumnError
from sheared.experiments.export_model import Export, Step
from sheared.experiments.exports import read_export
from sheared.experiments.manifest import ExportEntry, Manifest


@dataclass
class Series:
    """One selected step of one export, with its manifest entry and protocol."""

    entry: ExportEntry
    export: Export
    step: Step
    protocol: str
    display: str


def classify_step(step: Step) -> str | None:
    """``"oscillation"``, ``"steady_shear"`` or None, from the columns a step carries."""
    if any(step.column(v) is not None for v in ("strain_amplitude", "storage_modulus")):
        return "oscillation"
    if step.column("shear_rate") is not None and (
        step.column("viscosity") is not None or step.column("shear_stress") is not None
    ):
        return "steady_shear"
    return None


def require_columns(step: Step, protocol: str, display: str, why: str = "") -> None:
    """Raise MissingColumnError naming the first column ``protocol`` needs and ``step`` lacks."""
    for alternatives in quantities.REQUIRED[protocol]:
        if not any(step.column(v) is not None for v in alternatives):
            wanted = quantities.TRIOS_NAME[alternatives[0]]
            others = [quantities.TRIOS_NAME[v] for v in alternatives[1:]]
            alt = f" (or '{others[0]}')" if others else ""
            raise MissingColumnError(
                display,
                step.names_line,
                wanted,
                f"required column missing: step '{step.name}' has no '{wanted}'{alt} column, "
                f"needed for {protocol.replace('_', '-')} data{why}",
            )


def read_exports(manifest: Manifest, *, rtol: float = DEFAULT_RTOL) -> dict[int, Export]:
    """Parse every export of the manifest (identity warnings on load), keyed by entry index."""
    exports = {}
    for entry in manifest.entries:
        display = os.path.normpath(str(entry.path))
        export = read_export(entry.path, entry.layout, rtol=rtol, display_name=display)
        labelled = export.header_mentions("synthetic demonstration data")
        if labelled and not entry.synthetic:
            warnings.warn(
                IngestWarning(
                    f"{manifest.path}:{manifest.line_of('exports', entry.index)}: column "
                    f"'{entry.key}.synthetic': the header of {entry.file} says it is synthetic "
                    "demonstration data but the manifest entry has synthetic: false"
                ),
                stacklevel=2,
            )
        exports[entry.index] = export
    return exports


def select_series(manifest: Manifest, exports: Mapping[int, Export]) -> list[Series]:
    """The steps to use, with their protocol; required columns checked.

    Steps named in an entry's ``steps`` must exist. With ``protocol: auto``, a step that is
    neither oscillation nor steady shear is skipped with an IngestWarning naming it (or is an
    error if the entry listed it explicitly).
    """
    selected: list[Series] = []
    for entry in manifest.entries:
        export = exports[entry.index]
        display = os.path.normpath(str(entry.path))
        names = [s.name for s in export.steps]
        for k, wanted in enumerate(entry.steps):
            if wanted not in names:
                raise manifest.error(
                    f"step '{wanted}' is not in {entry.file} (its steps: "
                    + ", ".join(f"'{n}'" for n in names)
                    + ")",
                    "exports",
                    entry.index,
                    "steps",
                    k,
                )
        for step in export.steps:
            if entry.steps and step.name not in entry.steps:
                continue
            protocol = entry.protocol if entry.protocol != "auto" else classify_step(step)
            why = f" (manifest {entry.key}.protocol: {entry.protocol})"
            if protocol is None:
                if entry.steps:
                    require_columns(step, "oscillation", display, f" ({entry.key}.steps)")
                warnings.warn(
                    IngestWarning(
                        f"{display}:{step.line}: column 'Step name': step '{step.name}' not "
                        "used: it has neither oscillation columns (Oscillation strain, Storage "
                        "modulus) nor a shear rate with a viscosity or stress"
                    ),
                    stacklevel=2,
                )
                continue
            require_columns(step, protocol, display, why if entry.protocol != "auto" else "")
            selected.append(Series(entry, export, step, protocol, display))
    return selected


def usable_rows(series: Series, needed: Mapping[str, np.ndarray]) -> np.ndarray:
    """Rows where every needed value is present; each gap is reported (never silent)."""
    keep = np.ones(series.step.n_points, dtype=bool)
    for variable, values in needed.items():
        missing = ~np.isfinite(values)
        if missing.any():
            col = series.step.column(variable)
            lines = ", ".join(str(int(x)) for x in series.step.row_lines[missing][:10])
            warnings.warn(
                IngestWarning(
                    f"{series.display}:{int(series.step.row_lines[missing][0])}: column "
                    f"'{col.name if col else variable}': {int(missing.sum())} empty or "
                    f"non-finite cell(s) in step '{series.step.name}'; those rows are left out "
                    f"of the derived products (lines {lines})"
                ),
                stacklevel=3,
            )
            keep &= ~missing
    return keep
