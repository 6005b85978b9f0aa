"""Names of the run file's coordinate values, shared by the kernels and the analysis.

The order of each tuple is the order of the kernels' accumulators (forces.C_* and forces.S_*
index them), so that a run file's ``contribution``, ``component`` and ``store`` coordinates and
the analysis read the same names. A leaf module: importing it pulls in no kernel.
"""

from __future__ import annotations

#: Stress contributions: solvent + Einstein, lubrication, contact, van der Waals.
CONTRIBUTIONS = ("stk", "lub", "ctt", "vdw")
#: Stress tensor components, in the order of the last axis (``xy = F_x r_y``).
COMPONENTS = ("xx", "yy", "zz", "xy", "xz", "yz")
#: Energy stores: normal and tangential springs, van der Waals potential, kinetic energy.
STORES = ("spring_normal", "spring_tangential", "vdw", "kinetic")
