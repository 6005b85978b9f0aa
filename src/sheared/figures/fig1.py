"""Fig. 1: the experiments at phi = 40 %.

(a) steady-shear ``eta_R`` against the shear rate; (b) the first normal-stress difference
``N1`` against the shear rate (the paper's inset, drawn as its own panel so that its axis
can be read; on log axes, as ``-N1`` when every N1 is negative); (c, d) ``eta'_R`` and
``eta''_R`` against the accumulated strain ``gamma_tot`` at ``gamma0`` = 1 % and 10 %, one
colour per omega, ``eta'_R`` filled circles and ``eta''_R`` open squares. Every panel
carries the synthetic-data label when the ingested products are synthetic.
"""

from __future__ import annotations

import os
from collections.abc import Sequence

import numpy as np

from sheared.figures.style import (
    decade_limits,
    mark_synthetic,
    note,
    panel_title,
    plain_log_ticks,
)

INPUTS = {"oscillatory": "experiments_oscillatory", "steady": "experiments_steady"}
CONFIG_OPTIONS: tuple[str, ...] = ()
DESCRIPTION = "experiments: steady eta_R (a) and N1 (b); eta'_R, eta''_R vs gamma_tot (c, d)"
#: Colours of the angular frequencies of panels (c, d), by rank.
OMEGA_COLOURS = ("#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e", "#e6ab02")


def build(
    *,
    oscillatory: str | os.PathLike[str],
    steady: str | os.PathLike[str],
    phi: float = 0.4,
    gamma0: Sequence[float] = (0.01, 0.1),
):
    """The Fig. 1 figure from the ingested oscillatory and steady-shear products."""
    import matplotlib.pyplot as plt
    import xarray as xr

    ss = xr.load_dataset(steady)
    osc = xr.load_dataset(oscillatory)
    fig, axes = plt.subplots(2, 2, figsize=(6.4, 5.0), layout="constrained")
    ax_a, ax_b, *ax_t = axes.flat

    label_ss = str(ss.attrs.get("data_label", ""))
    sel = np.isclose(ss["phi"].values, phi)
    rate, eta_r, n1 = (ss[v].values[sel] for v in ("shear_rate", "eta_R", "N1"))
    # (a) eta_R from zero; the label in the empty band below the points
    ax_a.set_xscale("log")
    ax_a.set_xlabel(r"shear rate $\dot\gamma$ (1/s)")
    ax_a.set_ylabel(r"$\eta_R$ (relative to $\eta_0$)")
    if eta_r.size:
        ax_a.plot(rate, eta_r, "o", color="k", ms=3.5)
        ax_a.set_ylim(0.0, 1.15 * float(np.nanmax(eta_r)))
        plain_log_ticks(ax_a)
    else:
        note(ax_a, f"no steady-shear data at phi = {phi:g}")
    mark_synthetic(ax_a, label_ss)

    # (b) N1 of one sign on log axes, so that the low-rate points do not pile up at zero
    ax_b.set_xscale("log")
    ax_b.set_xlabel(r"shear rate $\dot\gamma$ (1/s)")
    finite = n1[np.isfinite(n1)]
    sign = -1.0 if finite.size and np.all(finite < 0) else 1.0
    if finite.size and np.all(sign * finite > 0):
        ax_b.plot(rate, sign * n1, "o", color="k", ms=3.5)
        ax_b.set_yscale("log")
        ax_b.set_ylabel(r"$-N_1$ (Pa)" if sign < 0 else r"$N_1$ (Pa)")
        lo, hi = decade_limits(sign * finite)
        ax_b.set_ylim(lo / 10.0, hi)  # a decade below the points for the label
        plain_log_ticks(ax_b)
    elif finite.size:
        ax_b.plot(rate, n1, "o", color="k", ms=3.5)
        ax_b.axhline(0.0, color="0.6", lw=0.5, zorder=0)
        ax_b.set_ylabel(r"$N_1$ (Pa)")
        plain_log_ticks(ax_b)
    else:
        ax_b.set_ylabel(r"$N_1$ (Pa)")
        note(ax_b, f"no N1 data at phi = {phi:g}")
    mark_synthetic(ax_b, label_ss)
    panel_title(ax_a, "a", f"steady shear, $\\phi$ = {100 * phi:g}%")
    panel_title(ax_b, "b", f"first normal-stress difference, $\\phi$ = {100 * phi:g}%")

    label_osc = str(osc.attrs.get("data_label", ""))
    kinds = osc["series_kind"].values
    for ax, g0, letter in zip(ax_t, gamma0, "cd", strict=True):
        chosen = [
            int(i)
            for i in osc["series"].values
            if kinds[i] == "time_sweep"
            and np.isclose(osc["series_phi"].values[i], phi)
            and np.isclose(osc["series_gamma0"].values[i], g0, rtol=1e-6)
        ]
        chosen.sort(key=lambda i: float(osc["series_omega"].values[i]))
        for k, i in enumerate(chosen):
            pts = osc["series_id"].values == i
            omega = float(osc["series_omega"].values[i])
            g = osc["gamma_tot"].values[pts]
            colour = OMEGA_COLOURS[k % len(OMEGA_COLOURS)]
            ax.plot(g, osc["eta_prime_R"].values[pts], "o-", ms=2.5, lw=0.7, color=colour)
            ax.plot(
                g,
                osc["eta_double_prime_R"].values[pts],
                "s--",
                ms=2.5,
                lw=0.7,
                mfc="white",
                color=colour,
            )
            ax.plot([], [], "o", color=colour, label=f"$\\omega$ = {omega:g} rad/s")
        ax.plot([], [], "ko-", ms=2.5, lw=0.7, label=r"$\eta'_R$")
        ax.plot([], [], "ks--", ms=2.5, lw=0.7, mfc="white", label=r"$\eta''_R$")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(r"accumulated strain $\gamma_{tot} = 4\gamma_0 n_{cyc}$")
        ax.set_ylabel(r"$\eta'_R$, $\eta''_R$ (relative to $\eta_0$)")
        panel_title(ax, letter, f"$\\gamma_0$ = {100 * g0:g}%, $\\phi$ = {100 * phi:g}%")
        if chosen:
            # eta'_R and eta''_R lie decades apart: the legend and the label go outside the
            # data, above and below them, with the axis extended to make room.
            lo, hi = ax.get_ylim()
            ax.set_ylim(lo / 30.0, hi * 30.0)
            ax.legend(loc="upper center", ncols=2, fontsize=5.5, columnspacing=1.0)
            plain_log_ticks(ax)
        else:
            note(ax, "no time sweep")
        mark_synthetic(ax, label_osc, width=60)
    return fig
