"""Fig. 1 of the seed paper from the ingested experimental products.

(a) steady-shear relative viscosity eta_R against the shear rate, inset N1 against the rate;
(b, c) eta'_R and eta''_R against the accumulated strain gamma_tot at two strain amplitudes
(1 % and 10 % in the paper), one curve per angular frequency.

When the data are synthetic, every panel (and the inset) carries the product's ``data_label``
("synthetic demonstration data, not the seed paper's measurements").
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import xarray as xr

LABEL_STYLE = {"fontsize": 6.5, "color": "0.25", "style": "italic"}


def _wrap(label: str, width: int = 34) -> str:
    """The label on two or more short lines, so it stays inside a panel."""
    import textwrap

    return "\n".join(textwrap.wrap(label, width))


def _label_axes(ax, label: str, *, short: bool = False, y: float = 0.02) -> None:
    if label:
        ax.text(
            0.02,
            y,
            "synthetic" if short else _wrap(label),
            transform=ax.transAxes,
            ha="left",
            va="bottom",
            gid="data-label",
            **LABEL_STYLE,
        )


def build_fig1(
    input_dir: str | os.PathLike[str],
    *,
    phi: float = 0.4,
    gamma0: Sequence[float] = (0.01, 0.1),
):
    """The Fig. 1 matplotlib figure from ``oscillatory.nc`` and ``steady.nc`` in ``input_dir``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder = Path(input_dir)
    with xr.open_dataset(folder / "steady.nc") as ds:
        steady = ds.load()
    with xr.open_dataset(folder / "oscillatory.nc") as ds:
        osc = ds.load()

    fig, axes = plt.subplots(1, 3, figsize=(10.5, 3.4), layout="constrained")
    ax = axes[0]
    label_a = steady.attrs.get("data_label", "")
    sel = np.isclose(steady["phi"].values, phi)
    rate, eta_r, n1 = (steady[v].values[sel] for v in ("shear_rate", "eta_R", "N1"))
    ax.plot(rate, eta_r, "o", ms=4, color="k")
    ax.set_xscale("log")
    ax.set_xlabel(r"$\dot\gamma$ (1/s)")
    ax.set_ylabel(r"$\eta_R$")
    # headroom above the points for the N1 inset
    ax.set_ylim(0, max(1.0, 2.0 * float(np.nanmax(eta_r)) if eta_r.size else 1.0))
    ax.set_title(f"(a) steady shear, $\\phi$ = {100 * phi:g}%", fontsize=9)
    _label_axes(ax, label_a)
    inset = ax.inset_axes((0.56, 0.62, 0.4, 0.33))
    inset.plot(rate, n1, "s", ms=2.5, color="C3")
    inset.set_xlabel(r"$\dot\gamma$ (1/s)", fontsize=6, labelpad=1)
    inset.set_ylabel(r"$N_1$ (Pa)", fontsize=6, labelpad=1)
    inset.tick_params(labelsize=5.5)
    _label_axes(inset, label_a, short=True)
    if not eta_r.size:
        ax.text(0.5, 0.5, f"no steady-shear data at phi = {phi:g}", transform=ax.transAxes)

    label_osc = osc.attrs.get("data_label", "")
    kinds = osc["series_kind"].values
    for ax, g0, letter in zip(axes[1:], gamma0, "bc", strict=False):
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
            color = f"C{k}"
            ax.plot(g, osc["eta_prime_R"].values[pts], "o-", ms=3, lw=0.8, color=color)
            ax.plot(g, osc["eta_double_prime_R"].values[pts], "s--", ms=3, lw=0.8, mfc="none")
            ax.lines[-1].set_color(color)
            ax.plot([], [], "o", color=color, label=f"$\\omega$ = {omega:g} rad/s")
        ax.plot([], [], "ko-", ms=3, lw=0.8, label=r"$\eta'_R$")
        ax.plot([], [], "ks--", ms=3, lw=0.8, mfc="none", label=r"$\eta''_R$")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(r"$\gamma_{tot} = 4\gamma_0 n_{cyc}$")
        ax.set_ylabel(r"$\eta'_R$, $\eta''_R$")
        ax.set_title(
            f"({letter}) $\\gamma_0$ = {100 * g0:g}%, $\\phi$ = {100 * phi:g}%", fontsize=9
        )
        ax.legend(fontsize=6, loc="center right", frameon=False)
        if not chosen:
            ax.text(0.5, 0.5, "no time sweep", transform=ax.transAxes, ha="center")
        # between the eta'_R and eta''_R curves, which lie two decades apart
        _label_axes(ax, label_osc, y=0.45)
    return fig


def plot_fig1(
    input_dir: str | os.PathLike[str],
    output: str | os.PathLike[str],
    *,
    phi: float = 0.4,
    gamma0: Sequence[float] = (0.01, 0.1),
    formats: Sequence[str] = ("pdf", "png"),
    dpi: int = 200,
) -> list[Path]:
    """Write Fig. 1 as ``<output>.<format>`` for every format; return the paths."""
    import matplotlib.pyplot as plt

    from sheared.netcdf import atomic_path

    fig = build_fig1(input_dir, phi=phi, gamma0=gamma0)
    paths = []
    try:
        for fmt in formats:
            path = Path(f"{output}.{fmt}")
            with atomic_path(path) as tmp:
                fig.savefig(tmp, format=fmt, dpi=dpi)
            paths.append(path)
    finally:
        plt.close(fig)
    return paths
