"""Fig. 3: the stress budget of (up to) ten representative cases at one volume fraction.

Stacked bars of the Stokes (stk), lubrication (lub), contact (ctt) and van der Waals (vdw) parts
of the relative viscosity (units of mu): ``eta'`` per contribution for oscillatory (OS) cases,
``eta_r`` for steady (SS) ones. Positive parts stack upwards from zero, negative parts
downwards; the black diamond is the total with its standard error. Cases: OS then SS, each by
increasing Sr; with more than ten, ten spread evenly over that order, and the axis label
names the cases left out. The largest vdW share ``|eta_vdw| / eta_total`` is printed, since
the paper's claim is that it is invisible; a part too small to show in any bar says so in the
legend.
"""

from __future__ import annotations

import os

import numpy as np
import xarray as xr

from sheared.figures.style import CONTRIBUTION_COLOURS, note, use_style

INPUTS = {"budget": "budget"}
CONFIG_OPTIONS: tuple[str, ...] = ()
DESCRIPTION = "stress budget (stk, lub, ctt, vdw) of ten OS and SS cases at one phi"
#: The paper shows ten cases.
MAX_CASES = 10
PARTS = ("stk", "lub", "ctt", "vdw")
#: Bars thinner than this fraction of the y range do not show on the page (~0.5 pt).
RESOLUTION = 0.004


def select_cases(budget: xr.Dataset, max_cases: int = MAX_CASES) -> np.ndarray:
    """Indices of the cases drawn: OS then SS, by increasing Sr, at most ``max_cases`` spread
    evenly over that order (the first and last always kept)."""
    protocol = budget["protocol"].values
    order = np.lexsort((budget["Sr"].values, protocol != "oscillatory"))
    if order.size <= max_cases:
        return order
    pick = np.unique(np.round(np.linspace(0, order.size - 1, max_cases)).astype(int))
    return order[pick]


def build(*, budget: str | os.PathLike[str]):
    """The Fig. 3 figure from the stress-budget product."""
    import matplotlib.pyplot as plt

    ds = xr.load_dataset(budget)
    with use_style():
        fig, ax = plt.subplots(figsize=(5.2, 3.0), layout="constrained")
        if ds.sizes.get("case", 0) == 0:
            note(ax, "no case in the stress budget")
            return fig
        cases = select_cases(ds)
        x = np.arange(cases.size)
        up = np.zeros(cases.size)
        down = np.zeros(cases.size)
        for part in PARTS:
            values = ds["eta"].sel(contribution=part).values[cases]
            base = np.where(values >= 0, up, down)
            ax.bar(
                x,
                values,
                0.7,
                bottom=base,
                color=CONTRIBUTION_COLOURS[part],
                label=part,
                edgecolor="white",
                linewidth=0.3,
            )
            up += np.where(values >= 0, values, 0.0)
            down += np.where(values < 0, values, 0.0)
        total = ds["eta"].sel(contribution="total").values[cases]
        total_se = ds["eta_se"].sel(contribution="total").values[cases]
        ax.errorbar(x, total, yerr=total_se, fmt="D", color="black", ms=3, label="total")
        labels = [
            f"{'OS' if p == 'oscillatory' else 'SS'}\n{sr:g}"
            for p, sr in zip(ds["protocol"].values[cases], ds["Sr"].values[cases], strict=True)
        ]
        ax.set_xticks(x, labels, fontsize=6.5)
        ax.axhline(0.0, color="black", lw=0.5)
        xlabel = "case: shear protocol (OS oscillatory, SS steady) above its Sr"
        left_out = np.setdiff1d(np.arange(ds.sizes["case"]), cases)
        if left_out.size:
            names = ", ".join(
                f"{'OS' if ds['protocol'].values[k] == 'oscillatory' else 'SS'} "
                f"Sr = {ds['Sr'].values[k]:.3g}"
                for k in left_out
            )
            xlabel += f"\n{cases.size} of {ds.sizes['case']} cases shown; not shown: {names}"
        ax.set_xlabel(xlabel)
        ax.set_ylabel(r"relative viscosity part ($\eta'$ in OS, $\eta_r$ in SS)")
        phis = sorted(set(ds["phi"].values[cases].tolist()))
        share = np.abs(ds["share"].sel(contribution="vdw").values[cases])
        ax.set_title(
            f"$\\phi$ = {', '.join(f'{100 * p:g}%' for p in phis)}; largest vdW share "
            f"|$\\eta_{{vdw}}$|/$\\eta$ = {100 * float(np.max(share)):.2g}%"
        )
        ax.set_ylim(min(0.0, 1.15 * float(down.min())), 1.15 * float(np.max(up)))
        # a part whose bars are all thinner than the drawing resolution gets no visible
        # colour: its legend entry says so instead of showing a colour that never appears
        lo, hi = ax.get_ylim()
        handles, labels = ax.get_legend_handles_labels()
        for k, part in enumerate(labels):
            if part not in PARTS:
                continue
            largest = float(np.max(np.abs(ds["eta"].sel(contribution=part).values[cases])))
            if largest < RESOLUTION * (hi - lo):
                share = float(np.max(np.abs(ds["share"].sel(contribution=part).values[cases])))
                labels[k] = f"{part}: below the drawing\nresolution (<= {100 * share:.2g}%)"
        ax.legend(handles, labels, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    return fig
