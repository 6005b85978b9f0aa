"""The shear protocol: imposed strain gamma(t), rate gdot(t), the Lees-Edwards shift, and the
equal-step schedule. Both integrators, the run driver and the run file read these, so the
imposed motion is written once.

Protocols (code units, time in 1/gdot_ref):
* steady: gamma(t) = rate t, gdot(t) = rate;
* oscillatory: gamma(t) = gamma0 sin(omega t), gdot(t) = gamma0 omega cos(omega t).

The ``shear`` vector the kernels take holds the protocol and, after it, the two pair-list
parameters the integrators carry along with it (list radius and skin, see neighbours.py).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from sheared.steps import equal_steps as _equal_steps

# Shear protocols (the value of shear[S_PROTOCOL]).
STEADY, OSCILLATORY = range(2)

# Indices of the shear/list parameter vector.
S_PROTOCOL, S_GAMMA0, S_OMEGA, S_RATE, S_R_LIST, S_SKIN = range(6)
N_SHEAR = 6


@nb.njit(cache=True, inline="always")
def box_strain(t, shear):
    """Imposed strain gamma(t): rate * t (steady) or gamma0 sin(omega t) (oscillatory)."""
    if shear[S_PROTOCOL] == OSCILLATORY:
        return shear[S_GAMMA0] * math.sin(shear[S_OMEGA] * t)
    return shear[S_RATE] * t


@nb.njit(cache=True, inline="always")
def shear_rate(t, shear):
    """Imposed rate gdot(t): rate (steady) or gamma0 omega cos(omega t) (oscillatory)."""
    if shear[S_PROTOCOL] == OSCILLATORY:
        return shear[S_GAMMA0] * shear[S_OMEGA] * math.cos(shear[S_OMEGA] * t)
    return shear[S_RATE]


@nb.njit(cache=True, inline="always")
def shear_acceleration(t, shear):
    """d gdot / dt: 0 (steady) or -gamma0 omega^2 sin(omega t) (oscillatory)."""
    if shear[S_PROTOCOL] == OSCILLATORY:
        w = shear[S_OMEGA]
        return -shear[S_GAMMA0] * w * w * math.sin(w * t)
    return 0.0


@nb.njit(cache=True, inline="always")
def lees_edwards_shift(t, box, shear):
    """Shift x_sh(t) = gamma(t) L mod L in [0, L) and image velocity u_sh(t) = gdot(t) L."""
    s = box_strain(t, shear) * box
    s -= box * math.floor(s / box)
    return s, shear_rate(t, shear) * box


@nb.njit(cache=True, inline="always")
def accumulated_strain(t, shear):
    """The integral of |gdot| from 0 to t: rate t (steady), or in oscillation 4 gamma0 per
    period, exact at the quarter periods."""
    if shear[S_PROTOCOL] != OSCILLATORY:
        return abs(shear[S_RATE]) * t
    phase = shear[S_OMEGA] * t
    quarter = float(math.floor(phase / (0.5 * np.pi)))
    rem = phase - quarter * 0.5 * np.pi
    partial = 1.0 - math.cos(rem) if quarter % 2 == 1.0 else math.sin(rem)
    return shear[S_GAMMA0] * (quarter + partial)


@nb.njit(cache=True)
def protocol_series(times, shear):
    """(gamma, gdot, accumulated strain) at each of ``times``, as the kernels evaluate them."""
    n = times.shape[0]
    strain = np.empty(n)
    rate = np.empty(n)
    total = np.empty(n)
    for k in range(n):
        strain[k] = box_strain(times[k], shear)
        rate[k] = shear_rate(times[k], shear)
        total[k] = accumulated_strain(times[k], shear)
    return strain, rate, total


#: :func:`sheared.steps.equal_steps` compiled for the kernels (one rule, one definition).
equal_steps = nb.njit(cache=True)(_equal_steps)


def shear_vector(
    oscillatory: bool, gamma0: float, omega: float, rate: float, r_list: float, skin: float
) -> np.ndarray:
    """The ``shear`` vector of the kernels (S_* entries): protocol, gamma0, omega, steady rate,
    and the pair-list radius and skin (0 where no pair list is kept)."""
    shear = np.zeros(N_SHEAR)
    shear[S_PROTOCOL] = OSCILLATORY if oscillatory else STEADY
    shear[S_GAMMA0] = gamma0
    shear[S_OMEGA] = omega
    shear[S_RATE] = rate
    shear[S_R_LIST] = r_list
    shear[S_SKIN] = skin
    return shear
