"""Exceptions and warnings of the experimental-data ingestion.

Every error raised while reading an instrument export or its manifest names the file, the line
(1-based) and the column, so that a bad cell can be found with an editor:

    data/experiments/run.txt:118: column 'Storage modulus': cannot parse '1.2.3' as a number

For manifest problems the "column" is the key path inside the YAML document
(e.g. ``exports[2].file``).
"""

from __future__ import annotations

import os

from sheared.config import ConfigError


class ExperimentDataError(ValueError):
    """Base class: a problem with an export or manifest at a known file, line and column.

    Attributes
    ----------
    path, line, column, problem:
        Where the problem is and what it is; ``str(error)`` is
        ``"<path>:<line>: column '<column>': <problem>"``.
    """

    def __init__(self, path: str | os.PathLike[str], line: int, column: str, problem: str) -> None:
        self.path = str(path)
        self.line = int(line)
        self.column = str(column)
        self.problem = problem
        super().__init__(f"{self.path}:{self.line}: column '{self.column}': {problem}")


class ExportFormatError(ExperimentDataError):
    """The file is not one of the supported layouts, or its layout is broken."""


class MissingColumnError(ExperimentDataError):
    """A column the pipeline needs is absent from a step."""


class ExportValueError(ExperimentDataError):
    """A cell cannot be converted (unparseable number, malformed status word)."""


class UnknownUnitError(ExperimentDataError):
    """A unit is not known, or does not fit the quantity of its column."""


class PointCountError(ExperimentDataError):
    """A step's "Number of points" disagrees with the data rows that follow."""


class DuplicateStepError(ExperimentDataError):
    """Two steps of one export have the same name."""


class ManifestError(ExperimentDataError, ConfigError):
    """The manifest disagrees with the files on disk or names something that does not exist.

    Also a :class:`sheared.config.ConfigError`, so the command line reports it like any other
    configuration problem (exit status 2).
    """


class IdentityWarning(UserWarning):
    """A row of an export violates one of the rheometric identities within the tolerance."""


class IngestWarning(UserWarning):
    """Something in an export was not used, or metadata disagree; the message says what."""
