"""Fig. 5: the irreversibility phase diagram.

(a) The critical amplitudes: left, ``gamma0_phi^c = C phi^-1.93`` (collisions, Pine et al.
    2005, 0.82 at phi = 0.4); right, ``gamma0_omega^c = Sr_c / (omega tau_a)`` (attraction),
    with the paper's reference point (omega = 5 rad/s through the fitted A).
(b) The irreversibility map on the (phi, omega tau_a) plane: where a reversible window
    ``gamma0_omega^c < gamma0 < gamma0_phi^c`` exists, and where every amplitude is irreversible;
    the boundary is ``omega tau_a = Sr_c / gamma0_phi^c(phi)``.
(c) The size of the reversible window ``(gamma0_phi^c - gamma0_omega^c)^+`` over
    (phi, omega tau_a), i.e. the extent in gamma0 of the reversible states; its integral over
    the plane (the volume in (phi, log10 omega tau_a, gamma0)) is printed.
"""

from __future__ import annotations

import os

import numpy as np
import xarray as xr

from sheared.figures.style import use_style

INPUTS = {"phase_diagram": "phase-diagram product (sheared phase-diagram)"}
DESCRIPTION = "critical amplitudes (a), irreversibility map (b), reversible window (c)"


def build(*, phase_diagram: str | os.PathLike[str]):
    """The Fig. 5 figure from the phase-diagram product."""
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap, LogNorm

    pd = xr.load_dataset(phase_diagram)
    phi = pd["phi"].values
    w = pd["omega_tau_a"].values
    g_phi = pd["gamma0_phi_c"].values
    g_w = pd["gamma0_omega_c"].values
    sr_c = float(pd.attrs["Sr_c"])
    assumed = "assumed" in str(pd.attrs.get("Sr_c_origin", ""))
    sr_text = f"Sr$_c$ = {sr_c:.3g}" + (" (assumed)" if assumed else "")
    with use_style():
        fig = plt.figure(figsize=(6.4, 5.0), layout="constrained")
        grid = fig.add_gridspec(2, 2)
        top = grid[0, :].subgridspec(1, 2, wspace=0.0)
        ax_l = fig.add_subplot(top[0, 0])
        ax_r = fig.add_subplot(top[0, 1], sharey=ax_l)
        ax_b = fig.add_subplot(grid[1, 0])
        ax_c = fig.add_subplot(grid[1, 1])

        ax_l.plot(phi, g_phi, "k-")
        ref_phi = float(pd.attrs.get("phi_reference", 0.4))
        g_ref = float(pd["gamma0_phi_c_reference"])
        ax_l.plot([ref_phi], [g_ref], "ko", mfc="white")
        ax_l.annotate(
            f"{g_ref:.2f} at $\\phi$ = {ref_phi:g}",
            (ref_phi, g_ref),
            xytext=(4, 6),
            textcoords="offset points",
            fontsize=6.5,
        )
        ax_l.set_yscale("log")
        ax_l.set_xlabel(r"$\phi$")
        ax_l.set_ylabel(r"critical amplitude $\gamma_0^c$")
        ax_l.set_title(r"(a) collisions: $\gamma^c_{0,\phi} = C\phi^{-1.93}$", fontsize=7)

        ax_r.plot(w, g_w, "k-")
        if "gamma0_omega_c_se" in pd:
            se = pd["gamma0_omega_c_se"].values
            ax_r.fill_between(w, np.clip(g_w - se, 1e-12, None), g_w + se, color="0.85", lw=0)
        w_ref = float(pd["omega_tau_a_reference"])
        if np.isfinite(w_ref):
            g5 = float(pd["gamma0_omega_c_reference"])
            g5_se = float(pd["gamma0_omega_c_reference_se"])
            ax_r.errorbar([w_ref], [g5], yerr=[g5_se], fmt="ko", mfc="white")
            ax_r.annotate(
                f"{pd.attrs.get('omega_reference', 5.0):g} rad/s: {g5:.3g}",
                (w_ref, g5),
                xytext=(5, 4),
                textcoords="offset points",
                fontsize=6.5,
            )
        ax_r.set_xscale("log")
        ax_r.set_xlabel(r"$\omega\tau_a$, $\tau_a = 6\eta_0\epsilon^2 a/A$")
        ax_r.set_title(
            f"attraction: $\\gamma^c_{{0,\\omega}}$ = Sr$_c/\\omega\\tau_a$, {sr_text}", fontsize=7
        )
        ax_r.tick_params(labelleft=False)
        ax_l.set_ylim(max(1e-3, float(g_w.min())), 2.0 * float(max(g_phi.max(), g_w.max())))

        has = pd["has_reversible_window"].values
        ax_b.pcolormesh(
            phi,
            w,
            has.T,
            cmap=ListedColormap(["#fdd0a2", "#c6dbef"]),
            vmin=0,
            vmax=1,
            shading="nearest",
            rasterized=True,
        )
        ax_b.plot(phi, sr_c / g_phi, "k-", lw=0.9)
        ax_b.text(0.05, 0.9, "reversible window exists", transform=ax_b.transAxes, fontsize=6.5)
        ax_b.text(
            0.45, 0.1, "irreversible for every $\\gamma_0$", transform=ax_b.transAxes, fontsize=6.5
        )
        ax_b.set_yscale("log")
        ax_b.set_ylim(w.min(), w.max())
        ax_b.set_xlabel(r"$\phi$")
        ax_b.set_ylabel(r"$\omega\tau_a$")
        ax_b.set_title("(b) irreversibility map", fontsize=7)

        window = pd["window"].values
        positive = window[window > 0]
        if positive.size:
            mesh = ax_c.pcolormesh(
                phi,
                w,
                np.where(window > 0, window, np.nan).T,
                shading="nearest",
                norm=LogNorm(vmin=max(positive.min(), 1e-3), vmax=positive.max()),
                cmap="viridis",
                rasterized=True,
            )
            fig.colorbar(mesh, ax=ax_c, label=r"$(\gamma^c_{0,\phi}-\gamma^c_{0,\omega})^+$")
        ax_c.set_facecolor("0.9")
        ax_c.set_yscale("log")
        ax_c.set_ylim(w.min(), w.max())
        ax_c.set_xlabel(r"$\phi$")
        ax_c.set_ylabel(r"$\omega\tau_a$")
        ax_c.set_title(
            f"(c) reversible window; volume {float(pd['window_volume']):.3g} "
            r"($\int\!\!\int d\phi\, d\log_{10}\omega\tau_a$)",
            fontsize=7,
        )
    return fig
