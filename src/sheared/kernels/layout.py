"""The named state structures of the kernels: tuples of plain arrays with named indices.

Numba compiles ``tup[INDEX]`` with a module-level integer constant to a direct field access,
so these tuples cost nothing at run time and keep the kernels' argument lists short. The
Python driver (simulation.py) builds them once per run from the arrays of its ``State`` and
``Setup``; the arrays stay shared, so a checkpoint restored in place keeps the tuples valid.
"""

from __future__ import annotations

import numpy as np

# the names of the accumulators' entries, defined with the run file's coordinates
from sheared.labels import COMPONENTS, CONTRIBUTIONS, STORES

__all__ = ["COMPONENTS", "CONTRIBUTIONS", "STORES"]

#: The model: what fixes the forces of a run (``model`` tuple).
#: radius (N,), species (N,) int, lubrication table (S, S, resistance.N_TABLE),
#: params (forces.N_PARAMS), interaction flags (int, forces.USE_* bits).
MODEL_FIELDS = ("radius", "species", "lub_table", "params", "flags")
M_RADIUS, M_SPECIES, M_LUB_TABLE, M_PARAMS, M_FLAGS = range(len(MODEL_FIELDS))

#: The pair-list state (``plist`` tuple). Kernels that only read the pairs and their contact
#: history (forces.py) accept any tuple whose first four fields are these.
PAIR_LIST_FIELDS = (
    "pairs",  # (2, capacity) int64: i < j of every listed pair, sorted by (i, j)
    "n_pairs",  # (1,) int64: the number of listed pairs
    "stretch",  # (capacity, 3): tangential spring stretch of each pair
    "touching",  # (capacity,) int8: 1 if the pair touched at the last force evaluation
    "disp",  # (N, 3): non-affine displacement of each sphere since the last build
    "list_state",  # (2,): strain since the last build, number of builds (L_* below)
    "scratch_i",
    "scratch_j",
    "scratch_stretch",
    "scratch_touching",
)
(
    PL_PAIRS,
    PL_N_PAIRS,
    PL_STRETCH,
    PL_TOUCHING,
    PL_DISP,
    PL_LIST_STATE,
    PL_SCRATCH_I,
    PL_SCRATCH_J,
    PL_SCRATCH_STRETCH,
    PL_SCRATCH_TOUCHING,
) = range(len(PAIR_LIST_FIELDS))

# Indices of the neighbour-list bookkeeping vector ``list_state`` (float64).
L_STRAIN_SINCE_BUILD, L_N_BUILDS = range(2)

#: What a sample accumulates (``tally`` tuple): diagnostics (forces.N_DIAG), per-sphere
#: contact flags (N,) int8, energy integrals (forces.N_ENERGY) and integrator statistics
#: (implicit.N_ISTAT; unused by the Verlet scheme).
TALLY_FIELDS = ("diag", "closest", "energy", "stats")
T_DIAG, T_CLOSEST, T_ENERGY, T_STATS = range(len(TALLY_FIELDS))

#: Output of the force kernel (``out`` tuple): force (N, 3), torque (N, 3), stress (4, 6).
FORCE_OUT_FIELDS = ("force", "torque", "stress")
F_FORCE, F_TORQUE, F_STRESS = range(len(FORCE_OUT_FIELDS))

#: Inertial state of the Verlet scheme (``motion`` tuple): positions, velocities, spins,
#: accelerations and angular accelerations, each (N, 3), then the predicted velocities and
#: spins of the step (work arrays).
MOTION_FIELDS = ("pos", "vel", "spin", "acc", "ang_acc", "vel_pred", "spin_pred")
V_POS, V_VEL, V_SPIN, V_ACC, V_ANG_ACC, V_VEL_PRED, V_SPIN_PRED = range(len(MOTION_FIELDS))

#: Masses of the Verlet scheme (``inertia`` tuple), each (N,).
INERTIA_FIELDS = ("mass", "moment", "inv_mass", "inv_moment")
I_MASS, I_MOMENT, I_INV_MASS, I_INV_MOMENT = range(len(INERTIA_FIELDS))

#: Workspace of the implicit solver (``solver`` tuple): active-pair index (capacity,) and
#: table (capacity, active_set.N_ACOL), the preconditioner (PRECOND_FIELDS), CG vectors (4, N, 6)
#: (the residual b - A V of the last solve is work[0]), right-hand side (N, 6), net van der
#: Waals force per sphere (N, 3), the contact and cross-face rows (capacity + 1,) of the
#: energy balance, then the inertia of the implicit-inertia scheme (inertia.py): the
#: mass and moment of inertia of each sphere (N, 2; zeros = overdamped), those over the step
#: being solved (N, 2; the solver's diagonal M/dt) and the velocities at the start of the step
#: (N, 6; the M u_n / dt of the right-hand side).
SOLVER_FIELDS = (
    "act_k", "act", "precond", "work", "rhs", "attraction", "special",
    "masses", "mass_dt", "vel_old",
)  # fmt: skip
(
    SV_ACT_K,
    SV_ACT,
    SV_PRECOND,
    SV_WORK,
    SV_RHS,
    SV_ATTRACTION,
    SV_SPECIAL,
    SV_MASSES,
    SV_MASS_DT,
    SV_VEL_OLD,
) = range(len(SOLVER_FIELDS))

#: The preconditioner of the implicit solve (``precond`` tuple, solver.factor_preconditioner):
#: 6x6 pivot blocks (N, 6, 6; once factored, the inverses of their Cholesky factors), the
#: off-diagonal blocks of the active pairs (capacity, 6, 6),
#: their rows (capacity,) int64, each sphere's first pair (N + 1,) int64, ``built`` (2,)
#: int64: the kind built (-1: none yet) and the kind + 1 of a factorisation asked for and
#: not yet done (0: none; solver.solve_velocities' ``lazy``), and the weakest pair kept in
#: the incomplete factor, in Stokes drags (1,).
PRECOND_FIELDS = ("diag", "off", "col", "start", "built", "drop_below")
PC_DIAG, PC_OFF, PC_COL, PC_START, PC_BUILT, PC_DROP_BELOW = range(len(PRECOND_FIELDS))


def new_preconditioner(n: int, capacity: int, drop_below: float) -> tuple:
    """Zeroed preconditioner arrays for ``n`` spheres and ``capacity`` pairs that keep the
    pairs of at least ``drop_below`` Stokes drags in the incomplete factor."""
    return (
        np.zeros((n, 6, 6)),
        np.zeros((capacity, 6, 6)),
        np.zeros(capacity, dtype=np.int64),
        np.zeros(n + 1, dtype=np.int64),
        np.array([-1, 0], dtype=np.int64),
        np.full(1, float(drop_below)),
    )
