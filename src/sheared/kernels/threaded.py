"""The CG product on numba's threads: measured for issue 15 (benchmarks/threads.py), not used.

Kept out of kernels/solver.py on purpose: no kernel of a run calls it, so no run compiles or
loads a parallel (``prange``) kernel. With it in the solver's call graph, a CI run crashed: a
simulate job (NUMBA_NUM_THREADS=1) died with SIGSEGV at start-up, loading the solver from a
cache that the test suite had written with 2 threads. Numba's cache does not handle a parallel
function called from a cached serial one (numba issue 8578, open) nor a change of thread count
(issue 7518; pynndescent removed cache=True from its parallel functions for it). So this one
is not cached: the benchmark and its test compile it afresh.
"""

from __future__ import annotations

import numba as nb

from sheared.kernels.solver import _add_pair_rows, _set_drag_rows


@nb.njit(cache=False, parallel=True)
def apply_resistance_threaded(x, radius, mass_dt, act_k, act, m, pairs, y, partial):
    """:func:`sheared.kernels.solver.apply_resistance` on numba's threads (``prange``).

    The active pairs are cut into ``partial.shape[0]`` contiguous chunks, one per thread,
    each summed into its own (N, 6) slice of ``partial`` (pairs share spheres, so a common
    output would race); a second parallel pass adds the drag rows and the slices. The sum
    runs in a different order from the serial kernel, so the two agree to rounding only.
    """
    chunks = partial.shape[0]
    for c in nb.prange(chunks):
        part = partial[c]
        part[:] = 0.0
        for p in range(c * m // chunks, (c + 1) * m // chunks):
            _add_pair_rows(x, radius, act_k, act, pairs, p, part)
    for i in nb.prange(x.shape[0]):
        _set_drag_rows(x, radius, mass_dt, i, y)
        for c in range(chunks):
            for col in range(6):
                y[i, col] += partial[c, i, col]
