"""Fig. 4: the microstructure in oscillatory shear.

(a) ``D_x / D_x^inf`` against Sr, the volume fractions in one symbol set (as in the paper),
    with the dashed power-law fit below Sr_c; ``D_x^inf`` is the mean of the largest-Sr runs of
    each phi.
(b) ``<f_a^inf>``, the mean fraction of particles with a contact during a period (contact
    definition), against Sr on a linear axis; inset: the same on log-log axes with the dashed
    fit ``Sr^beta`` (points with ``f_a = 0`` cannot appear there).
(c) The cluster-size distribution ``P(n)`` pooled over the runs, with the discrete
    maximum-likelihood power law ``n^-s / zeta(s, 2)``.
(d) A 3-D snapshot of one run at its last stroboscopic frame: particles in a contact cluster
    coloured by cluster, active particles outside a cluster white, inactive particles grey.
"""

from __future__ import annotations

import os

import numpy as np
import xarray as xr
from scipy.special import zeta

from sheared.figures.style import note, plain_log_ticks, use_style

INPUTS = {
    "microstructure": "microstructure table (sheared aggregate microstructure)",
    "fits": "microstructure fits (sheared fit microstructure)",
    "snapshot": "run file of the snapshot (results/runs/osc/...nc, stroboscopic data)",
}
DESCRIPTION = "D_x/D_x^inf (a), <f_a^inf> (b), P(n) (c) vs Sr; 3-D cluster snapshot (d)"


def _fit_line(ax, fits: xr.Dataset, prefix: str, x: np.ndarray, what: str) -> None:
    slope_key = "beta" if prefix == "beta" else f"{prefix}_slope"
    if not int(fits[f"{prefix}_fitted"]):
        note(ax, f"no fit of {what}: {fits.attrs.get(f'{prefix}_note', '')}", y=0.12, width=40)
        return
    slope = float(fits[slope_key])
    se = float(fits[f"{slope_key}_se" if prefix == "beta" else f"{prefix}_slope_se"])
    c = float(fits[f"{prefix}_log10_prefactor"])
    x_max = float(fits["fit_x_max"])
    xs = np.geomspace(x[x <= x_max].min(), x_max, 20)
    ax.plot(xs, 10.0**c * xs**slope, "k--", lw=0.9, label=f"slope {slope:.2f} ± {se:.2f}")


def _sr_c_line(ax, fits: xr.Dataset) -> None:
    sr_c = float(fits["fit_x_max"])
    origin = str(fits.attrs.get("Sr_c_origin", ""))
    ax.axvline(sr_c, color="0.5", ls=":", lw=0.8)
    ax.text(
        sr_c,
        0.98,
        f"Sr$_c$ = {sr_c:.3g}" + (" (assumed) " if "assumed" in origin else " "),
        transform=ax.get_xaxis_transform(),
        fontsize=6,
        va="top",
        ha="right",
        color="0.3",
    )


def _snapshot(ax, run: str | os.PathLike[str]) -> None:
    import matplotlib as mpl

    from sheared.analysis.clusters import cluster_snapshot

    snap = cluster_snapshot(run, frame=-1)
    pos = snap["position"].values
    radius = snap["radius"].values
    label = snap["label"].values
    active = snap["active"].values.astype(bool)
    box = float(snap["box_length"])
    with xr.open_dataset(run) as ds:
        phi, sr = float(ds.attrs["phi"]), float(ds.attrs["Sr"])
    # Marker area (points^2) about a sphere's size on this small 3-D axes; inactive particles
    # drawn smaller and faint so that the clusters inside the box stay visible.
    size = (radius / box * 150.0) ** 2
    palette = mpl.colormaps["tab10"].colors
    inactive = ~active & (label < 0)
    loose = active & (label < 0)
    clustered = label >= 0
    ax.scatter(*pos[inactive].T, s=0.5 * size[inactive], c="0.6", alpha=0.25, lw=0)
    ax.scatter(*pos[loose].T, s=0.7 * size[loose], c="white", edgecolors="0.3", lw=0.3, alpha=0.6)
    colours = [palette[int(k) % len(palette)] for k in label[clustered]]
    ax.scatter(*pos[clustered].T, s=size[clustered], c=colours, edgecolors="black", lw=0.3)
    from matplotlib.lines import Line2D

    handles = [
        Line2D([], [], ls="", marker="o", mfc="C0", mec="black", label="in a cluster (colour)"),
        Line2D([], [], ls="", marker="o", mfc="white", mec="0.3", label="active, no cluster"),
        Line2D([], [], ls="", marker="o", mfc="0.6", mec="none", alpha=0.5, label="inactive"),
    ]
    for lim in (ax.set_xlim, ax.set_ylim, ax.set_zlim):
        lim(0.0, box)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("x / $a_1$ (flow)", fontsize=6, labelpad=-8)
    ax.set_ylabel("y / $a_1$ (gradient)", fontsize=6, labelpad=-8)
    ax.set_zlabel("z / $a_1$", fontsize=6, labelpad=-8)
    ax.tick_params(labelsize=5, pad=-3)
    n_clusters = int(label.max()) + 1 if clustered.any() else 0
    ax.set_title(
        f"(d) $\\phi$ = {100 * phi:g}%, Sr = {sr:.3g}, frame {int(snap['frame'])}: "
        f"{n_clusters} cluster(s)",
        fontsize=7,
    )
    ax.legend(handles=handles, loc="upper left", fontsize=5.5, bbox_to_anchor=(-0.1, 1.02))


def build(
    *,
    microstructure: str | os.PathLike[str],
    fits: str | os.PathLike[str],
    snapshot: str | os.PathLike[str],
):
    """The Fig. 4 figure from the microstructure table, its fits and a run file."""
    import matplotlib.pyplot as plt

    micro = xr.load_dataset(microstructure)
    fit = xr.load_dataset(fits)
    sr = micro["Sr"].values
    phis = sorted(set(micro["phi"].values.tolist()))
    phi_text = ", ".join(f"{100 * p:g}%" for p in phis)
    with use_style():
        fig = plt.figure(figsize=(6.4, 5.4), layout="constrained")
        grid = fig.add_gridspec(2, 2)
        ax_a = fig.add_subplot(grid[0, 0])
        ax_b = fig.add_subplot(grid[0, 1])
        ax_c = fig.add_subplot(grid[1, 0])
        ax_d = fig.add_subplot(grid[1, 1], projection="3d")

        dn = fit["D_norm"].sel(xyz="x").values
        dn_se = fit["D_norm_se"].sel(xyz="x").values
        ok = np.isfinite(dn) & (dn > 0)
        if ok.any():
            ax_a.errorbar(
                sr[ok],
                dn[ok],
                yerr=np.where(dn_se[ok] < dn[ok], dn_se[ok], 0.0),
                fmt="o",
                color="k",
                mfc="white",
                label=f"$\\phi$ = {phi_text}",
            )
            _fit_line(ax_a, fit, "dnorm", sr[ok], r"$D_x/D_x^\infty$")
            ax_a.set_yscale("log")
        else:
            note(ax_a, f"no D/D^inf: {fit.attrs.get('dnorm_note', 'no positive value')}")
        ax_a.set_xscale("log")
        _sr_c_line(ax_a, fit)
        ax_a.set_xlabel("Sr")
        ax_a.set_ylabel(r"$D_x / D_x^\infty$")
        ax_a.set_title("(a) diffusivity", fontsize=7)
        plain_log_ticks(ax_a)
        ax_a.legend(loc="lower left")

        fa = micro["f_a_inf"].values
        fa_se = micro["f_a_inf_se"].values
        ax_b.errorbar(
            sr,
            fa,
            yerr=fa_se,
            fmt="s",
            color="k",
            mfc="white",
            ms=3.5,
            label=f"$\\phi$ = {phi_text}",
        )
        ax_b.set_xscale("log")
        # Headroom above the data for the log-log inset.
        ax_b.set_ylim(bottom=0.0, top=max(0.05, 1.7 * float(np.nanmax(fa + fa_se))))
        _sr_c_line(ax_b, fit)
        ax_b.set_xlabel("Sr")
        ax_b.set_ylabel(r"$\langle f_a^\infty \rangle$ (contact definition)")
        ax_b.set_title(f"(b) active fraction, $\\phi$ = {phi_text}", fontsize=7)
        plain_log_ticks(ax_b)
        inset = ax_b.inset_axes((0.5, 0.62, 0.46, 0.30))
        pos = fa > 0
        if pos.any():
            inset.plot(sr[pos], fa[pos], "s", color="k", mfc="white", ms=2.5)
            inset.set_yscale("log")
            if int(fit["beta_fitted"]):
                _fit_line(inset, fit, "beta", sr[pos], r"$f_a$")
        else:
            note(inset, "all f_a = 0", width=20)
        inset.set_xscale("log")
        inset.tick_params(labelsize=5)
        beta_text = (
            f"; $\\beta$ = {float(fit['beta']):.2f} ± {float(fit['beta_se']):.2f}"
            if int(fit["beta_fitted"])
            else ""
        )
        inset.set_title(f"log-log{beta_text}", fontsize=5.5, pad=1)
        plain_log_ticks(inset)

        p = fit["P"].values
        n = fit["n"].values
        has = p > 0
        if has.any():
            ax_c.plot(n[has], p[has], "o", color="k", mfc="white", label="simulations")
            if int(fit["pn_fitted"]):
                s = -float(fit["pn_exponent"])
                se = float(fit["pn_exponent_se"])
                ns = np.arange(2, max(int(n.max()), 3) + 1)
                ax_c.plot(
                    ns,
                    ns**-s / zeta(s, 2),
                    "k-",
                    lw=0.9,
                    label=f"$n^{{{-s:.2f}}}$ (± {se:.2f}), {int(fit['pn_n_tail'])} clusters",
                )
            else:
                note(ax_c, f"no P(n) fit: {fit.attrs.get('pn_note', '')}", y=0.15)
            ax_c.set_xscale("log")
            ax_c.set_yscale("log")
            ax_c.legend(loc="lower left")
        else:
            note(ax_c, "no cluster of two or more particles in any run")
        ax_c.set_xlabel("cluster size n")
        ax_c.set_ylabel("P(n)")
        ax_c.set_title("(c) cluster sizes, pooled", fontsize=7)
        plain_log_ticks(ax_c)

        _snapshot(ax_d, snapshot)
    return fig
