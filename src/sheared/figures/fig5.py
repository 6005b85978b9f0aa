"""Fig. 5: the irreversibility phase diagram.

(a) The collision critical amplitude ``gamma0_phi^c = C phi^-1.93`` (Pine et al. 2005, 0.82
    at phi = 0.4, which fixes C).
(b) The attraction critical amplitude ``gamma0_omega^c = Sr_c / (omega tau_a)`` over the whole
    plotted range, with the paper's reference point (omega = 5 rad/s through the fitted A);
    when A rests on synthetic data, the panel says so.
(c) The irreversibility map on the (phi, omega tau_a) plane: where a reversible window
    ``gamma0_omega^c < gamma0 < gamma0_phi^c`` exists, and where every amplitude is irreversible;
    the boundary is ``omega tau_a = Sr_c / gamma0_phi^c(phi)``.
(d) The size of the reversible window ``(gamma0_phi^c - gamma0_omega^c)^+`` over
    (phi, omega tau_a), i.e. the extent in gamma0 of the reversible states; its integral over
    the plane (the volume in (phi, log10 omega tau_a, gamma0)) is printed.
"""

from __future__ import annotations

import os
import textwrap

import numpy as np
import xarray as xr

from sheared.figures.style import panel_title, plain_log_ticks, use_style

INPUTS = {"phase_diagram": "phase_diagram", "hamaker": "hamaker"}
CONFIG_OPTIONS: tuple[str, ...] = ()
DESCRIPTION = "critical amplitudes (a, b), irreversibility map (c), reversible window (d)"
#: Colours of the irreversibility map: irreversible for every gamma0, reversible window.
MAP_COLOURS = ("#fdd0a2", "#c6dbef")


def build(
    *,
    phase_diagram: str | os.PathLike[str],
    hamaker: str | os.PathLike[str],
):
    """The Fig. 5 figure from the phase-diagram product; the Hamaker product says whether A
    (and so the omega axis and the 5 rad/s point) rests on synthetic data."""
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    from matplotlib.ticker import FuncFormatter

    pd = xr.load_dataset(phase_diagram)
    ham = xr.load_dataset(hamaker)
    data_label = str(ham.attrs.get("data_label", "")) if int(ham["experiment_synthetic"]) else ""
    phi = pd["phi"].values
    w = pd["omega_tau_a"].values
    g_phi = pd["gamma0_phi_c"].values
    g_w = pd["gamma0_omega_c"].values
    sr_c = float(pd.attrs["Sr_c"])
    assumed = "assumed" in str(pd.attrs.get("Sr_c_origin", ""))
    sr_text = f"Sr$_c$ = {sr_c:.3g}" + (" (assumed)" if assumed else "")
    boundary = sr_c / g_phi  # omega tau_a below which no reversible window exists
    with use_style():
        fig = plt.figure(figsize=(6.6, 5.4), layout="constrained")
        grid = fig.add_gridspec(2, 2)
        ax_l = fig.add_subplot(grid[0, 0])
        ax_r = fig.add_subplot(grid[0, 1], sharey=ax_l)
        ax_b = fig.add_subplot(grid[1, 0])
        ax_c = fig.add_subplot(grid[1, 1])

        ax_l.plot(phi, g_phi, "k-", label=r"$\gamma^c_{0,\phi} = C\phi^{-1.93}$")
        ref_phi = float(pd.attrs.get("phi_reference", 0.4))
        g_ref = float(pd["gamma0_phi_c_reference"])
        ax_l.plot(
            [ref_phi],
            [g_ref],
            "ko",
            mfc="white",
            label=f"{g_ref:.2f} at $\\phi$ = {ref_phi:g} (fixes C)",
        )
        ax_l.set_yscale("log")
        ax_l.set_xlabel(r"$\phi$")
        ax_l.set_ylabel(r"critical amplitude $\gamma_0^c$")
        panel_title(ax_l, "a", "collisions (Pine et al. 2005)")
        ax_l.legend(loc="lower left", fontsize=6)

        # gamma0_omega^c = Sr_c / (omega tau_a) is exact: drawn over the whole axis, which
        # includes the reference point, with the product's relative standard error as band
        w_ref = float(pd["omega_tau_a_reference"])
        lo_w = min(float(w.min()), w_ref / 3.0) if np.isfinite(w_ref) else float(w.min())
        xs = np.geomspace(lo_w, float(w.max()), 200)
        ys = sr_c / xs
        ax_r.plot(xs, ys, "k-", label=r"$\gamma^c_{0,\omega}$ = Sr$_c/\omega\tau_a$")
        if "gamma0_omega_c_se" in pd:
            rel = float(np.nanmedian(pd["gamma0_omega_c_se"].values / g_w))
            ax_r.fill_between(
                xs,
                ys * max(1.0 - rel, 1e-6),
                ys * (1.0 + rel),
                color="0.85",
                lw=0,
                label=f"± s.e. of Sr$_c$ ({100 * rel:.2g}%)",
            )
        if np.isfinite(w_ref):
            g5 = float(pd["gamma0_omega_c_reference"])
            g5_se = float(pd["gamma0_omega_c_reference_se"])
            ax_r.errorbar(
                [w_ref],
                [g5],
                yerr=[g5_se],
                fmt="ko",
                mfc="white",
                label=f"{pd.attrs.get('omega_reference', 5.0):g} rad/s: {g5:.3g} ± {g5_se:.2g}",
            )
        ax_r.set_xscale("log")
        ax_r.set_xlim(lo_w, float(w.max()))
        ax_r.set_xlabel(r"$\omega\tau_a$, $\tau_a = 6\eta_0\epsilon^2 a/A$")
        wrapped = "\n".join(textwrap.wrap(f"A from {data_label}", 46))
        title = f"attraction, {sr_text}" + (f"\n{wrapped}" if data_label else "")
        panel_title(ax_r, "b", title)
        if data_label:
            ax_r._left_title.set_gid("data-label")
        ax_r.tick_params(labelleft=False)
        ax_l.set_ylim(max(1e-3, float(g_w.min())), 30.0 * float(max(g_phi.max(), g_w.max())))
        ax_r.legend(loc="upper right", fontsize=6)
        plain_log_ticks(ax_l, "y", minor_labels=False)
        plain_log_ticks(ax_r, "x", minor_labels=False)

        # (c) the map: the boundary omega tau_a = Sr_c / gamma0_phi^c drawn as a line and the
        # two regions filled on either side of it (no grid staircase)
        top = float(w.max())
        bottom = float(w.min())
        edge = np.clip(boundary, bottom, top)
        ax_b.fill_between(phi, bottom, edge, color=MAP_COLOURS[0], lw=0)
        ax_b.fill_between(phi, edge, top, color=MAP_COLOURS[1], lw=0)
        ax_b.plot(phi, boundary, "k-", lw=0.9)
        ax_b.set_yscale("log")
        ax_b.set_ylim(bottom, top)
        ax_b.set_xlim(float(phi.min()), float(phi.max()))
        ax_b.set_xlabel(r"$\phi$")
        ax_b.set_ylabel(r"$\omega\tau_a$")
        panel_title(ax_b, "c", "irreversibility map")
        ax_b.legend(
            handles=[
                Patch(color=MAP_COLOURS[1], label="a reversible window exists"),
                Patch(color=MAP_COLOURS[0], label="irreversible for every $\\gamma_0$"),
                Line2D(
                    [], [], color="k", lw=0.9, label=r"$\omega\tau_a$ = Sr$_c/\gamma^c_{0,\phi}$"
                ),
            ],
            loc="upper center",
            bbox_to_anchor=(0.5, -0.2),
            ncols=2,
            fontsize=6,
        )
        plain_log_ticks(ax_b, "y", minor_labels=False)

        # (d) the window size: filled contours (smooth edges), nothing drawn where it is 0
        window = pd["window"].values
        positive = window[window > 0]
        ax_c.set_facecolor("0.9")
        if positive.size:
            vmin = max(float(positive.min()), 1e-3)
            levels = np.geomspace(vmin, float(positive.max()), 13)
            filled = ax_c.contourf(
                phi,
                w,
                np.where(window >= vmin, window, np.nan).T,
                levels=levels,
                norm=LogNorm(vmin=vmin, vmax=float(positive.max())),
                cmap="viridis",
            )
            vmax = float(positive.max())
            ticks = [10.0**k for k in range(-6, 7) if vmin <= 10.0**k <= vmax]
            if len(ticks) < 2:
                ticks = sorted({float(f"{vmin:.2g}"), *ticks, float(f"{vmax:.2g}")})
            bar = fig.colorbar(
                filled,
                ax=ax_c,
                ticks=ticks,
                label=r"$(\gamma^c_{0,\phi}-\gamma^c_{0,\omega})^+$",
            )
            bar.ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _p: f"{v:g}"))
            bar.ax.yaxis.set_minor_formatter(FuncFormatter(lambda v, _p: ""))
        ax_c.plot(phi, boundary, "k-", lw=0.9)
        ax_c.set_yscale("log")
        ax_c.set_ylim(bottom, top)
        ax_c.set_xlim(float(phi.min()), float(phi.max()))
        ax_c.set_xlabel(r"$\phi$")
        ax_c.set_ylabel(r"$\omega\tau_a$")
        panel_title(
            ax_c,
            "d",
            f"reversible window; volume {float(pd['window_volume']):.3g}\n"
            r"($\int\!\!\int d\phi\, d\log_{10}\omega\tau_a$; grey: no window)",
        )
        plain_log_ticks(ax_c, "y", minor_labels=False)
    return fig
