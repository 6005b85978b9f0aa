"""Which linear solver for the implicit integrator: measured on a sheared N = 500 state.

The 6N x 6N system (Stokes drag + lubrication + implicit contact springs) of one implicit step
is assembled explicitly from the compiled operator (columns = responses to unit velocities)
for a pre-sheared phi = 0.40 state with contacts, then solved by
* SciPy SuperLU (factorisation + solve),
* SciPy conjugate gradients with a Jacobi preconditioner (cold start),
* the compiled matrix-free CG of the integrator with each of its preconditioners (6x6
  block incomplete Cholesky, 6x6 block Jacobi), cold and warm-started from the previous
  step's velocities, each solve including the build of its preconditioner,
to the same relative residual. Run benchmarks/work_precision.py first (it writes the state).

Usage: NUMBA_NUM_THREADS=1 python benchmarks/linear_solvers.py [--dt 0.003] [--seed-file F]
Writes results/benchmarks/linear_solvers.json.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from _common import RESULTS, SEED_FILE_PHI40, active_pairs, initialised_stepper, write_result

from sheared.kernels import forces as kf
from sheared.kernels import layout as kl
from sheared.kernels.active_set import set_spring_terms
from sheared.kernels.solver import (
    DROP_BELOW_DRAGS,
    apply_resistance,
    build_rhs,
    solve_velocities,
)
from sheared.simulation import (
    PRECONDITIONERS,
    load_run_config,
)


def best_of(fn, repeat=5):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - start)
    return min(times), out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dt", type=float, default=2 * np.pi * 0.05 / 200)
    parser.add_argument("--tol", type=float, default=1e-6)
    parser.add_argument(
        "--seed-file",
        type=Path,
        help="start from this seed file (the authors' format) instead of work_precision's",
    )
    args = parser.parse_args()
    start = RESULTS / "work_precision_start.dat"
    if args.seed_file is not None:
        start = args.seed_file
    elif not start.exists():
        start = SEED_FILE_PHI40
    run = load_run_config(
        {
            "phi": 0.4,
            "N": 500,
            "gamma0": 0.05,
            "Sr": 1.0,
            "mu_c": 0.5,
            "integrator": {"scheme": "implicit"},
            "progress": False,
            "initial": {"packing": "file", "file": str(start)},
        }
    )
    setup, state, _, stepper = initialised_stepper(run)
    # one step first, so that the warm start is a genuine previous solution
    stepper.advance(1, kf.new_diagnostics())
    diag = kf.new_diagnostics()
    m, _ = active_pairs(setup, state, stepper, 0.0, diag)
    set_spring_terms(
        stepper.act,
        stepper.act_k,
        m,
        args.dt,
        setup.params[kf.P_KT],
        (setup.flags & kf.USE_FRICTION) != 0,
        state.stretch,
    )
    rhs = np.zeros_like(state.vel6)
    build_rhs(
        state.pos, setup.radius, setup.box, 1.0, stepper.act_k, stepper.act, m, state.pairs, rhs
    )
    n6 = rhs.size
    # assemble the matrix column by column from the operator
    dense = np.zeros((n6, n6))
    unit = np.zeros_like(state.vel6)
    out = np.zeros_like(state.vel6)
    for col in range(n6):
        unit.flat[col] = 1.0
        apply_resistance(
            unit,
            setup.radius,
            stepper.solver[kl.SV_MASS_DT],
            stepper.act_k,
            stepper.act,
            m,
            state.pairs,
            out,
        )
        dense[:, col] = out.ravel()
        unit.flat[col] = 0.0
    asym = np.abs(dense - dense.T).max() / np.abs(dense).max()
    matrix = sp.csc_matrix(dense)
    b = rhs.ravel()
    exact = spla.spsolve(matrix, b)
    lam = np.linalg.eigvalsh(dense)

    def superlu():
        return spla.splu(matrix).solve(b)

    t_lu, x_lu = best_of(superlu)
    diag_inv = 1.0 / matrix.diagonal()
    jacobi = spla.LinearOperator(matrix.shape, matvec=lambda v: diag_inv * v)
    iters = []

    def scipy_cg():
        count = [0]
        x, _info = spla.cg(
            matrix.tocsr(),
            b,
            rtol=args.tol,
            M=jacobi,
            callback=lambda _x: count.__setitem__(0, count[0] + 1),
        )
        iters.append(count[0])
        return x

    t_cg, x_cg = best_of(scipy_cg)
    work = np.zeros((4, *state.vel6.shape))
    precond = kl.new_preconditioner(state.vel6.shape[0], stepper.act.shape[0], DROP_BELOW_DRAGS)
    warm_start = state.vel6.copy()

    def ours(warm, kind):
        x = warm_start.copy() if warm else np.zeros_like(state.vel6)
        it, _ = solve_velocities(
            setup.radius,
            stepper.solver[kl.SV_MASS_DT],
            stepper.act_k,
            stepper.act,
            m,
            state.pairs,
            rhs,
            x,
            precond,
            args.tol,
            100000,
            work,
            kind + 1,
            False,  # factor at once: the factorisation is part of the timed solve
        )
        return x.ravel(), it

    compiled = {}
    for name, kind in PRECONDITIONERS.items():
        ours(True, kind)
        t_cold, (x_cold, it_cold) = best_of(lambda kind=kind: ours(False, kind))
        t_warm, (x_warm, it_warm) = best_of(lambda kind=kind: ours(True, kind))
        compiled[name] = (t_cold, x_cold, it_cold, t_warm, x_warm, it_warm)

    def err(x):
        return float(np.linalg.norm(x - exact) / np.linalg.norm(exact))

    result = {
        "start": str(start),
        "unknowns": n6,
        "nonzeros": int(matrix.nnz),
        "active_pairs": int(m),
        "contacts": int(diag[kf.D_N_CONTACTS]),
        "dt": args.dt,
        "tolerance": args.tol,
        "relative_asymmetry": float(asym),
        "condition_number": float(lam.max() / lam.min()),
        "smallest_eigenvalue": float(lam.min()),
        "superlu_ms": 1e3 * t_lu,
        "superlu_error": err(x_lu),
        "scipy_cg_jacobi_ms": 1e3 * t_cg,
        "scipy_cg_iterations": iters[-1],
        "scipy_cg_error": err(x_cg),
        # ours, per preconditioner; each solve includes building its preconditioner
        **{
            f"compiled_{name}_{key}": value
            for name, (t_cold, x_cold, it_cold, t_warm, x_warm, it_warm) in compiled.items()
            for key, value in (
                ("cold_ms", 1e3 * t_cold),
                ("cold_iterations", int(it_cold)),
                ("cold_error", err(x_cold)),
                ("warm_ms", 1e3 * t_warm),
                ("warm_iterations", int(it_warm)),
                ("warm_error", err(x_warm)),
            )
        },
        "note": "pypardiso / CHOLMOD wheels not measured here (not installed)",
    }
    print(result)
    write_result("linear_solvers", result)


if __name__ == "__main__":
    main()
