"""Fig. 6 (not in the paper): what sets Sr_c in the overdamped model.

(a) The period of the first attraction-driven contact against Sr: the workflow's onset runs
    (filled; one marker per gamma0), the comparison runs (open; the N = 500 benchmark on the
    authors' seed), censored runs as triangles at their cap (onset above it), and the fitted
    law at each amplitude. Sr = inf controls are not drawn (no onset to plot); their counts
    are in the caption of the product.
(b) Sr_c against the run length M: the Sr whose predicted onset is M, with its log10 interval
    (band), the paper's Sr_c ~ 100, the authors' run length and the default run length marked,
    with the product's Sr_c and interval at both.
"""

from __future__ import annotations

import math
import os

import numpy as np
import xarray as xr

from sheared.figures.style import decade_limits, panel_title, plain_log_ticks, use_style

INPUTS = {"run_length": "run_length"}
CONFIG_OPTIONS: tuple[str, ...] = ()
DESCRIPTION = "onset period against Sr (a), Sr_c against run length (b)"
GAMMA0_MARKERS = ("o", "s", "D", "v")
GAMMA0_COLOURS = ("#1b9e77", "#d95f02", "#7570b3", "#e7298a")


def build(*, run_length: str | os.PathLike[str]):
    """The Fig. 6 figure from the run-length product (sheared run-length)."""
    import matplotlib.pyplot as plt

    ds = xr.load_dataset(run_length)
    sr = ds["Sr"].values
    g0 = ds["gamma0"].values
    onset = ds["onset_period"].values
    cap = ds["cap_periods"].values
    censored = ds["censored"].values.astype(bool)
    in_fit = ds["in_fit"].values.astype(bool)
    n = ds["N"].values
    gammas = sorted(set(g0.tolist()))
    fitted = bool(int(ds["law_fitted"]))
    # whole decades of Sr, so that the axis carries two labelled powers of ten
    sr_lo, sr_hi = decade_limits(sr)
    with use_style():
        fig, (ax, bx) = plt.subplots(1, 2, figsize=(6.6, 3.3), layout="constrained")
        for i, g in enumerate(gammas):
            colour, marker = GAMMA0_COLOURS[i % 4], GAMMA0_MARKERS[i % 4]
            for fit_set, fill in ((True, colour), (False, "white")):
                sel = (g0 == g) & (in_fit == fit_set)
                if not sel.any():
                    continue
                ns = sorted(set(n[sel].tolist()))
                tag = f"N = {', '.join(str(int(k)) for k in ns)}"
                seen = sel & ~censored
                if seen.any():
                    ax.plot(
                        sr[seen],
                        onset[seen],
                        ls="none",
                        marker=marker,
                        mfc=fill,
                        mec=colour,
                        ms=4.5,
                        label=f"$\\gamma_0$ = {g:g}, {tag}",
                    )
                cut = sel & censored
                if cut.any():
                    ax.plot(
                        sr[cut],
                        cap[cut],
                        ls="none",
                        marker="^",
                        mfc=fill,
                        mec=colour,
                        ms=5,
                        label=f"no contact by the cap ($\\gamma_0$ = {g:g}, {tag})",
                    )
            if fitted:
                xs = np.geomspace(sr_lo, sr_hi, 50)
                q = float(ds["exponent_gamma0"])
                ratio = 0.0 if math.isnan(q) else q * math.log10(g / float(ds.attrs["gamma0_ref"]))
                ys = 10 ** (
                    float(ds["log10_prefactor"]) + float(ds["exponent_sr"]) * np.log10(xs) - ratio
                )
                ax.plot(xs, ys, color=colour, lw=0.9, ls="-" if i == 0 else "--")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlim(sr_lo, sr_hi)
        ax.set_xlabel("Sr")
        ax.set_ylabel("onset $M_{on}$ (period of first contact)")
        if fitted:
            p, p_se = float(ds["exponent_sr"]), float(ds["exponent_sr_se"])
            q, q_se = float(ds["exponent_gamma0"]), float(ds["exponent_gamma0_se"])
            law = f"$M_{{on}} \\propto$ Sr$^{{{p:.2f} \\pm {p_se:.2f}}}$"
            if not math.isnan(q):
                law += f" $\\gamma_0^{{-({q:.2f} \\pm {q_se:.2f})}}$"
        else:
            law = "no law fitted"
        panel_title(ax, "a", law)
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), fontsize=5.5, ncol=1)
        plain_log_ticks(ax, "both", minor_labels=False)

        m = ds["run_length"].values
        sr_c = ds["Sr_c"].values
        authors = float(ds["periods_authors"])
        default = float(ds["periods_default"])
        paper = float(ds.attrs.get("paper_Sr_c", 100.0))
        if fitted:
            bx.fill_between(
                m,
                ds["Sr_c_low"].values,
                ds["Sr_c_high"].values,
                color="0.85",
                lw=0,
                label=f"{float(ds.attrs['confidence']):.0%} interval (log10)",
            )
            bx.plot(m, sr_c, "k-", lw=1.0, label="Sr$_c$(M) from the law")
            for tag, periods, marker in (("default", default, "o"), ("authors", authors, "s")):
                value = float(ds[f"Sr_c_{tag}"])
                lo, hi = float(ds[f"Sr_c_{tag}_low"]), float(ds[f"Sr_c_{tag}_high"])
                bx.errorbar(
                    [periods],
                    [value],
                    yerr=[[value - lo], [hi - value]],
                    fmt=marker,
                    color="k",
                    mfc="white",
                    ms=4.5,
                    label=f"M = {periods:g} ({tag}): Sr$_c$ = {value:.2g} [{lo:.2g}, {hi:.2g}]",
                )
        bx.axhline(paper, color="#d95f02", ls=":", lw=1.0, label=f"paper: Sr$_c$ ≈ {paper:g}")
        bx.axvline(authors, color="0.4", ls="--", lw=0.8, label=f"authors' run, M ≈ {authors:g}")
        bx.axvline(default, color="0.4", ls="-.", lw=0.8, label=f"default run, M = {default:g}")
        bx.set_xscale("log")
        bx.set_yscale("log")
        bx.set_xlim(float(m.min()), float(m.max()))
        g_ref = float(ds.attrs["gamma0_ref"])
        bx.set_xlabel(f"run length M (periods); $\\gamma_{{tot}}$ = {4 * g_ref:g} M")
        bx.set_ylabel("Sr$_c$ (onset within M periods)")
        panel_title(bx, "b", f"Sr$_c$ against run length, $\\gamma_0$ = {g_ref:g}")
        bx.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), fontsize=5.5, ncol=1)
        plain_log_ticks(bx, "both", minor_labels=False)
    return fig
