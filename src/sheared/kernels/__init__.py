"""Numba-compiled kernels over plain arrays. No Python objects enter the hot loops.

Conventions shared by every kernel (see docs/run_file.md):
x = flow, y = velocity gradient, z = vorticity; box [0, L)^3; code units a_1 = mu = 1 and
time in 1/gdot_ref. Pair vectors point from i to j (r_ij = x_j - x_i, nearest Lees-Edwards image).
"""
