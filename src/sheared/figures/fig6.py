"""Fig. 6 (not in the paper): what sets Sr_c in the overdamped model.

(a) The period of the first attraction-driven contact against Sr: the workflow's onset runs
    (filled, black and grey: one marker per gamma0) with their fitted law at each amplitude,
    and each comparison group of the product (open; one marker and line style per group,
    coloured by its phi with the shared palette; e.g. the N = 500 benchmarks on the authors'
    phi = 0.40 and 0.50 seeds and a fresh phi = 0.50 packing) with its own law over its Sr
    range; censored runs as triangles at their cap (onset above it). Sr = inf controls are
    not drawn (no onset to plot); their counts are in the product.
(b) Sr_c against the run length M: the Sr whose predicted onset is M, with its log10 interval
    (band), the paper's Sr_c ~ 100, the authors' run length and the default run length marked,
    with the product's Sr_c and interval at both; each comparison group's Sr_c(M) (its line
    style and colour) and its Sr_c at the authors' run length with its own interval.
"""

from __future__ import annotations

import math
import os

import numpy as np
import xarray as xr

from sheared.figures.style import (
    decade_limits,
    panel_title,
    phi_colour,
    plain_log_ticks,
    use_style,
)

INPUTS = {"run_length": "run_length"}
CONFIG_OPTIONS: tuple[str, ...] = ()
DESCRIPTION = "onset period against Sr (a), Sr_c against run length (b)"
GAMMA0_MARKERS = ("o", "s", "D", "v")
#: the workflow's own runs: black for the reference amplitude, greys for the others
GAMMA0_COLOURS = ("black", "0.45", "0.65", "0.3")
#: marker and line style of each comparison group, in the product's order (the triangle is
#: the censored runs'; dotted the paper's Sr_c line)
GROUP_MARKERS = ("s", "D", "v", "P", "X", "h")
GROUP_LINES = ("--", "-.", (0, (3, 1, 1, 1, 1, 1)), (0, (5, 1)), (0, (1, 1)), (0, (8, 2)))


def _tex_label(label: str) -> str:
    """A product label (``phi = 0.50, N = 500, authors' seed``) for the legend."""
    return label.replace("phi", "$\\phi$")


def _groups(ds: xr.Dataset) -> list[dict]:
    """The comparison groups of the product with their drawing style."""
    if "compare_group" not in ds.dims:
        return []
    phis = [float(p) for p in ds["compare_phi"].values if math.isfinite(float(p))]
    out = []
    for k in range(ds.sizes["compare_group"]):
        g = ds.isel(compare_group=k)
        phi = float(g["compare_phi"])
        out.append(
            {
                "index": k,
                "label": _tex_label(str(g["compare_label"].values)),
                "colour": phi_colour(phi, phis) if math.isfinite(phi) else "0.3",
                "marker": GROUP_MARKERS[k % len(GROUP_MARKERS)],
                "ls": GROUP_LINES[k % len(GROUP_LINES)],
                "fitted": bool(int(g["compare_law_fitted"])),
                "log10_c": float(g["compare_log10_prefactor"]),
                "p": float(g["compare_exponent_sr"]),
                "q": float(g["compare_exponent_gamma0"]),
                "sr_c_curve": g["compare_Sr_c"].values,
                "sr_c": float(g["compare_Sr_c_authors"]),
                "low": float(g["compare_Sr_c_authors_low"]),
                "high": float(g["compare_Sr_c_authors_high"]),
            }
        )
    return out


def _interval_text(value: float, lo: float, hi: float) -> str:
    from sheared.report.claims import format_significant, interval_digits

    d = interval_digits(value, lo, hi)
    return (
        f"{format_significant(value, d)} [{format_significant(lo, d)}, {format_significant(hi, d)}]"
    )


def _plot_onsets(ax, runs, sel, marker: str, labels: tuple[str, str], **style) -> None:
    """The measured onsets of the runs ``sel`` (``marker``) and the caps of its censored ones
    (triangles); ``runs`` = (Sr, onset, cap, censored), ``labels`` = (onsets' label, what the
    censored label names)."""
    sr, onset, cap, censored = runs
    seen = sel & ~censored
    if seen.any():
        ax.plot(sr[seen], onset[seen], ls="none", marker=marker, ms=4.5, label=labels[0], **style)
    cut = sel & censored
    if cut.any():
        ax.plot(
            sr[cut], cap[cut], ls="none", marker="^", ms=5,
            label=f"no contact by the cap ({labels[1]})", **style,
        )  # fmt: skip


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
    run_group = (ds["run_group"].values if "run_group" in ds else np.where(in_fit, -1, 0)).astype(
        int
    )
    n = ds["N"].values
    gammas = sorted(set(g0[in_fit].tolist()))
    fitted = bool(int(ds["law_fitted"]))
    groups = _groups(ds)
    # whole decades of Sr, so that the axis carries two labelled powers of ten
    sr_lo, sr_hi = decade_limits(sr)
    with use_style():
        fig, (ax, bx) = plt.subplots(1, 2, figsize=(6.6, 3.6), layout="constrained")
        # the workflow's own runs and law, one marker per gamma0
        for i, g in enumerate(gammas):
            colour, marker = GAMMA0_COLOURS[i % 4], GAMMA0_MARKERS[i % 4]
            sel = (g0 == g) & in_fit
            tag = f"N = {', '.join(str(int(k)) for k in sorted(set(n[sel].tolist())))}"
            _plot_onsets(
                ax, (sr, onset, cap, censored), sel, marker,
                (f"this run: $\\gamma_0$ = {g:g}, {tag}", f"$\\gamma_0$ = {g:g}, {tag}"),
                color=colour,
            )  # fmt: skip
            if fitted:
                xs = np.geomspace(sr_lo, sr_hi, 50)
                q = float(ds["exponent_gamma0"])
                ratio = 0.0 if math.isnan(q) else q * math.log10(g / float(ds.attrs["gamma0_ref"]))
                ys = 10 ** (
                    float(ds["log10_prefactor"]) + float(ds["exponent_sr"]) * np.log10(xs) - ratio
                )
                ax.plot(xs, ys, color=colour, lw=0.9, ls="-" if i == 0 else "--")
        # each comparison group: open markers, its own law over its Sr range
        for grp in groups:
            sel = run_group == grp["index"]
            # open and see-through: a run under a comparison run of the same onset shows
            style = {"mfc": "none", "mec": grp["colour"], "color": grp["colour"]}
            _plot_onsets(
                ax, (sr, onset, cap, censored), sel, grp["marker"], (grp["label"], grp["label"]),
                **style,
            )  # fmt: skip
            if grp["fitted"] and sel.any():
                lo = max(sr_lo, float(sr[sel].min()) / 2)
                hi = min(sr_hi, float(sr[sel].max()) * 2)
                xs = np.geomspace(lo, hi, 30)
                ys = 10 ** (grp["log10_c"] + grp["p"] * np.log10(xs))
                ax.plot(xs, ys, color=grp["colour"], lw=0.9, ls=grp["ls"])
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
            bx.plot(m, sr_c, "k-", lw=1.0, label="Sr$_c$(M) from this run's law")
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
        for grp in groups:
            if not grp["fitted"]:
                continue
            bx.plot(m, grp["sr_c_curve"], color=grp["colour"], lw=0.9, ls=grp["ls"])
            value, lo, hi = grp["sr_c"], grp["low"], grp["high"]
            bx.errorbar(
                [authors],
                [value],
                yerr=[[value - lo], [hi - value]],
                fmt=grp["marker"],
                color=grp["colour"],
                mfc="none",
                ms=4,
                label=f"{grp['label']}: Sr$_c$ = {_interval_text(value, lo, hi)}",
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
