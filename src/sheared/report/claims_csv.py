"""The claims table as CSV (results/report/claims.csv) and as plain text for logs.

Plain text throughout: the TeX of the claims (:data:`sheared.report.numbers.CLAIM_TEX`) is
the TeX writer's alone.
"""

from __future__ import annotations

import csv
import os
from collections.abc import Sequence
from pathlib import Path

from sheared.report.claims import Claim

CSV_FIELDS = (
    "key",
    "claim",
    "published",
    "reproduced",
    "value",
    "uncertainty",
    "status",
    "rule",
    "reason",
)


def write_claims_csv(claims: Sequence[Claim], path: str | os.PathLike[str]) -> Path:
    """The claims table as CSV (one row per claim, :data:`CSV_FIELDS`), written atomically."""
    from sheared.netcdf import atomic_path

    with atomic_path(path) as tmp, open(tmp, "w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=CSV_FIELDS)
        writer.writeheader()
        for c in claims:
            writer.writerow({k: getattr(c, k) for k in CSV_FIELDS})
    return Path(path)


def claims_text_table(claims: Sequence[Claim]) -> str:
    """A plain-text rendering of the claims table, for logs and reports."""
    rows = [("claim", "published", "reproduced", "status")]
    rows += [(c.claim, c.published, c.reproduced, c.status) for c in claims]
    widths = [min(60, max(len(r[i]) for r in rows)) for i in range(4)]
    lines = []
    for row in rows:
        lines.append("  ".join(cell[: widths[i]].ljust(widths[i]) for i, cell in enumerate(row)))
    return "\n".join(lines)
