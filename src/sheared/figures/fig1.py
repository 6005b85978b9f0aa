"""Fig. 1: the experiments at phi = 40 % (drawn by :mod:`sheared.experiments.figures`).

(a) steady-shear eta_R against the shear rate, inset N1; (b, c) eta'_R and eta''_R against the
accumulated strain at gamma0 = 1 % and 10 %, one curve per omega. Every panel carries the
synthetic-data label when the ingested products are synthetic.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

from sheared.figures.style import use_style

#: Input products: option name -> what it is.
INPUTS = {
    "oscillatory": "ingested oscillatory.nc (sheared ingest)",
    "steady": "ingested steady.nc, in the same folder",
}
DESCRIPTION = "experiments: steady eta_R and N1 (a); eta'_R, eta''_R vs gamma_tot (b, c)"


def build(
    *,
    oscillatory: str | os.PathLike[str],
    steady: str | os.PathLike[str],
    phi: float = 0.4,
    gamma0: Sequence[float] = (0.01, 0.1),
):
    """The Fig. 1 figure from the two ingested products (which must share a folder, the
    layout ``sheared ingest`` writes)."""
    from sheared.experiments.figures import build_fig1

    folder = Path(oscillatory).parent
    if Path(steady).resolve() != (folder / "steady.nc").resolve() or Path(oscillatory).name != (
        "oscillatory.nc"
    ):
        raise ValueError("fig1 reads oscillatory.nc and steady.nc from one ingest folder")
    with use_style():
        return build_fig1(folder, phi=phi, gamma0=gamma0)
