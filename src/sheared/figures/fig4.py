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
import textwrap

import numpy as np
import xarray as xr
from scipy.special import zeta

from sheared.figures.style import (
    decade_limits,
    headroom,
    note,
    panel_title,
    phi_colour,
    phi_marker,
    plain_log_ticks,
    sr_c_line,
    use_style,
)

INPUTS = {
    "microstructure": "microstructure_table",
    "fits": "microstructure_fits",
    "snapshot": "cluster_snapshot",
}
#: The P(n) fit is drawn only if it rests on enough data (config figures.pn_fit).
CONFIG_OPTIONS = ("pn_fit",)
DESCRIPTION = "D_x/D_x^inf (a), <f_a^inf> (b), P(n) (c) vs Sr; 3-D cluster snapshot (d)"


def _fit_line(ax, fits: xr.Dataset, prefix: str, x: np.ndarray, what: str) -> str:
    """Draw the fitted power law of ``prefix`` (dnorm, beta) over the Sr range of the points it
    was fitted to (positive values with Sr <= Sr_c); return a note if there is no fit."""
    slope_key = "beta" if prefix == "beta" else f"{prefix}_slope"
    if not int(fits[f"{prefix}_fitted"]):
        return f"no fit of {what}: {fits.attrs.get(f'{prefix}_note', '')}"
    slope = float(fits[slope_key])
    se = float(fits[f"{slope_key}_se"])
    c = float(fits[f"{prefix}_log10_prefactor"])
    fitted = x[x <= float(fits["fit_x_max"])]
    xs = np.geomspace(fitted.min(), fitted.max(), 20)
    ax.plot(xs, 10.0**c * xs**slope, "k--", lw=0.9, label=f"fit: slope {slope:.2f} ± {se:.2f}")
    return ""


def _by_phi(ax, sr, values, errors, phis, case_phi, *, ms: float = 3.5) -> None:
    """One series per volume fraction, in the project's phi colours and markers."""
    for phi in phis:
        sel = np.isclose(case_phi, phi)
        order = np.argsort(sr[sel])
        ax.errorbar(
            sr[sel][order],
            values[sel][order],
            yerr=None if errors is None else errors[sel][order],
            fmt=phi_marker(phi, phis),
            color=phi_colour(phi, phis),
            mfc="white",
            ms=ms,
            label=f"$\\phi$ = {100 * phi:g}%",
        )


def pn_fit_drawable(n: np.ndarray, counts: np.ndarray, n_min: int, pn_fit: dict) -> str:
    """Why the P(n) power law must not be drawn ('' if it may): the sizes ``n >= n_min`` seen
    (``counts > 0``) must span ``pn_fit["min_decades"]`` decades and number at least
    ``pn_fit["min_sizes"]``."""
    seen = n[(counts > 0) & (n >= n_min)]
    k = int(counts[n >= n_min].sum())
    sizes = ", ".join(str(int(v)) for v in seen)
    decades = float(np.log10(seen.max() / seen.min())) if seen.size else 0.0
    if seen.size < int(pn_fit["min_sizes"]) or decades < float(pn_fit["min_decades"]):
        return f"too few clusters to fit ({k} clusters, sizes n = {sizes})"
    return ""


def _snapshot(ax, path: str | os.PathLike[str]) -> None:
    """Panel (d) from the cluster-snapshot product (sheared.analysis.snapshot)."""
    import matplotlib as mpl
    from matplotlib.lines import Line2D

    from sheared.analysis.snapshot import CATEGORIES, CLUSTERED, INACTIVE, LOOSE

    snap = xr.load_dataset(path)
    pos = snap["position"].values
    radius = snap["radius"].values
    label = snap["label"].values
    category = snap["category"].values
    box = float(snap["box_length"])
    # Marker area (points^2) about a sphere's size on this small 3-D axes; inactive particles
    # drawn smaller and faint so that the clusters inside the box stay visible.
    size = (radius / box * 150.0) ** 2
    palette = mpl.colormaps["tab10"].colors
    styles = {
        INACTIVE: dict(s=0.5, c="0.6", alpha=0.35, edgecolors="none", linewidths=0.0),
        LOOSE: dict(s=0.7, c="white", alpha=0.6, edgecolors="0.3", linewidths=0.3),
        CLUSTERED: dict(s=1.0, edgecolors="black", linewidths=0.3),
    }
    handles = []
    for code, style in styles.items():
        sel = category == code
        kwargs = dict(style)
        scale = kwargs.pop("s")
        if code == CLUSTERED:
            kwargs["c"] = [palette[int(k) % len(palette)] for k in label[sel]] or "C0"
        if sel.any():
            ax.scatter(*pos[sel].T, s=scale * size[sel], **kwargs)
        # legend proxies drawn like the particles (same face, edge and transparency)
        face = palette[0] if code == CLUSTERED else kwargs["c"]
        handles.append(
            Line2D(
                [],
                [],
                ls="",
                marker="o",
                ms=5,
                mfc=face,
                mec=kwargs["edgecolors"],
                mew=kwargs["linewidths"],
                alpha=kwargs.get("alpha", 1.0),
                label=f"{CATEGORIES[code]} ({int(sel.sum())})",
            )
        )
    for lim in (ax.set_xlim, ax.set_ylim, ax.set_zlim):
        lim(0.0, box)
    ax.set_box_aspect((1, 1, 1))
    # two ticks per axis (none at the shared corner): a crowded 3-D axis reads badly
    ticks = [round(box / 2.0, 1), round(box, 1)]
    ax.set_xticks(ticks)
    ax.set_yticks(ticks)
    ax.set_zticks(ticks)
    ax.set_xlabel("x / $a_1$ (flow)", fontsize=6, labelpad=-6)
    ax.set_ylabel("y / $a_1$ (gradient)", fontsize=6, labelpad=-6)
    ax.set_zlabel("z / $a_1$ (vorticity)", fontsize=6, labelpad=-6)
    ax.tick_params(labelsize=5, pad=-2)
    sr = float(snap["Sr"])
    panel_title(
        ax,
        "d",
        f"$\\phi$ = {100 * float(snap['phi']):g}%, Sr = {sr:.3g}, frame {int(snap['frame'])}: "
        f"{int(snap['n_clusters'])} cluster(s)",
    )
    # the legend's markers are the drawn artists themselves, so they look as in the panel
    ax.legend(handles=handles, loc="upper left", fontsize=5.5, bbox_to_anchor=(-0.12, 1.02))


def build(
    *,
    microstructure: str | os.PathLike[str],
    fits: str | os.PathLike[str],
    snapshot: str | os.PathLike[str],
    pn_fit: dict | None = None,
):
    """The Fig. 4 figure from the microstructure table, its fits and the cluster snapshot;
    ``pn_fit`` (config ``figures.pn_fit``) says when the P(n) power law is drawn."""
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator

    pn_fit = {"min_decades": 1.0, "min_sizes": 4, **(pn_fit or {})}
    micro = xr.load_dataset(microstructure)
    fit = xr.load_dataset(fits)
    sr = micro["Sr"].values
    case_phi = micro["phi"].values
    phis = sorted(set(case_phi.tolist()))
    sr_c = float(fit["fit_x_max"])
    origin = str(fit.attrs.get("Sr_c_origin", ""))
    with use_style():
        fig = plt.figure(figsize=(6.6, 5.8), layout="constrained")
        grid = fig.add_gridspec(2, 2)
        ax_a = fig.add_subplot(grid[0, 0])
        ax_b = fig.add_subplot(grid[0, 1])
        ax_c = fig.add_subplot(grid[1, 0])
        ax_d = fig.add_subplot(grid[1, 1], projection="3d")

        # (a) diffusivity
        dn = fit["D_norm"].sel(xyz="x").values
        dn_se = fit["D_norm_se"].sel(xyz="x").values
        ok = np.isfinite(dn) & (dn > 0)
        ax_a.set_xscale("log")
        why = ""
        if ok.any():
            # error bars reaching below zero cannot be drawn on a log axis: left out
            err = np.where(dn_se < dn, dn_se, 0.0)
            _by_phi(ax_a, sr[ok], dn[ok], err[ok], phis, case_phi[ok])
            why = _fit_line(ax_a, fit, "dnorm", sr[ok], r"$D_x/D_x^\infty$")
            ax_a.set_yscale("log")
        else:
            why = f"no D/D^inf: {fit.attrs.get('dnorm_note', 'no positive value')}"
        ax_a.set_xlabel("Sr")
        ax_a.set_ylabel(r"$D_x / D_x^\infty$")
        panel_title(ax_a, "a", "diffusivity in the flow direction")
        headroom(ax_a, 0.38)
        sr_c_line(ax_a, sr_c, origin, ymax=0.6)
        plain_log_ticks(ax_a)
        ax_a.legend(loc="upper right", ncols=2, fontsize=5.5, columnspacing=0.8)
        if why:
            note(ax_a, why, y=0.7, width=50)

        # (b) active fraction, linear; inset (sharing Sr) log-log with the fit
        fa = micro["f_a_inf"].values
        fa_se = micro["f_a_inf_se"].values
        _by_phi(ax_b, sr, fa, fa_se, phis, case_phi)
        ax_b.set_xscale("log")
        top = max(0.05, float(np.nanmax(fa + fa_se)))
        ax_b.set_ylim(0.0, top / 0.5)  # the upper half holds the legend and the inset
        sr_c_line(ax_b, sr_c, origin, ymax=0.5)
        ax_b.set_xlabel("Sr")
        ax_b.set_ylabel(r"$\langle f_a^\infty \rangle$ (contact definition)")
        panel_title(ax_b, "b", "active fraction")
        plain_log_ticks(ax_b)
        ax_b.legend(loc="upper left", fontsize=5.5)
        inset = ax_b.inset_axes((0.55, 0.56, 0.42, 0.36), sharex=ax_b)
        inset.tick_params(labelbottom=False, labelsize=5)
        pos = fa > 0
        if pos.any():
            for phi in phis:
                sel = pos & np.isclose(case_phi, phi)
                inset.plot(
                    sr[sel],
                    fa[sel],
                    phi_marker(phi, phis),
                    color=phi_colour(phi, phis),
                    mfc="white",
                    ms=2.5,
                )
            inset.set_yscale("log")
            why = _fit_line(inset, fit, "beta", sr[pos], r"$f_a$")
            # whole decades around the points: none on the frame, two labels at least
            inset.set_ylim(*decade_limits(fa[pos]))
        else:
            why = "all f_a = 0"
        if int(fit["beta_fitted"]):
            beta_text = f"fit $\\beta$ = {float(fit['beta']):.2f} ± {float(fit['beta_se']):.2f}"
        else:
            beta_text = f"no fit: {int(pos.sum())} points > 0" if pos.any() else why
        inset.set_title(f"log-log; {beta_text}", fontsize=5.5, pad=2)
        plain_log_ticks(inset, minor_labels=False)

        # (c) cluster sizes
        p = fit["P"].values
        n = fit["n"].values
        counts = fit["P_count"].values
        has = p > 0
        n_min = int(fit["pn_n_min"])
        title_c = "cluster sizes, pooled over runs and frames"
        if has.any():
            ax_c.plot(n[has], p[has], "o", color="k", mfc="white", label="simulations, pooled")
            why = (
                f"no P(n) fit: {fit.attrs.get('pn_note', '')}"
                if not int(fit["pn_fitted"])
                else pn_fit_drawable(n, counts, n_min, pn_fit)
            )
            if not why:
                s = -float(fit["pn_exponent"])
                se = float(fit["pn_exponent_se"])
                ns = np.arange(n_min, int(n[has].max()) + 1)
                ax_c.plot(
                    ns,
                    ns**-s / zeta(s, n_min),
                    "k-",
                    lw=0.9,
                    label=f"$n^{{-s}}$, s = {s:.2f} ± {se:.2f} ({int(fit['pn_n_tail'])} clusters)",
                )
                ax_c.legend(loc="upper right", fontsize=5.5)
            else:
                # said in the title: inside the panel it would sit on the points
                title_c += "\n" + "\n".join(textwrap.wrap(why, 58))
            ax_c.set_yscale("log")
            if float(np.log10(n[has].max() / max(n[has].min(), 1))) >= 1.0:
                ax_c.set_xscale("log")
            else:
                # less than a decade of integer sizes: a linear axis with integer ticks
                ax_c.xaxis.set_major_locator(MaxNLocator(integer=True))
                ax_c.margins(x=0.08)
            lo, _ = ax_c.get_ylim()
            ax_c.set_ylim(lo, 1.0)  # a probability
        else:
            note(ax_c, "no cluster of two or more particles in any run")
            ax_c.set_xticks([])
            ax_c.set_yticks([])
        ax_c.set_xlabel("cluster size n (particles)")
        ax_c.set_ylabel("P(n)")
        panel_title(ax_c, "c", title_c)
        plain_log_ticks(ax_c)

        _snapshot(ax_d, snapshot)
    return fig
