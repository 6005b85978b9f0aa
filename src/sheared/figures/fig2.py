"""Fig. 2: the relative complex viscosity against Sr in oscillatory shear; steady shear inset.

* Simulations (filled symbols): the total ``|eta*|`` of every oscillatory run (units of the
  solvent viscosity mu, i.e. the relative viscosity), one colour per phi, with standard errors.
* Experiments (open symbols): the master curve's steady-state ``eta*_R`` of each phi, placed on
  Sr through the fitted Hamaker constant, ``Sr = gamma0 omega tau_a``, with the synthetic-data
  label when the data are synthetic.
* Dashed lines: the least-squares power laws below Sr_c (simulations: ``Sr^-alpha`` per phi;
  experiments: the slope below the onset of the two-regime fit), the slopes printed.
* Dotted vertical line: the Sr_c used (fitted, or the paper's value when no fit was possible).
* Inset: the steady-shear ``eta_R`` against Sr.
"""

from __future__ import annotations

import os

import numpy as np
import xarray as xr

from sheared.figures.style import (
    mark_synthetic,
    note,
    phi_colour,
    phi_marker,
    plain_log_ticks,
    use_style,
)

INPUTS = {
    "oscillatory": "oscillatory viscosity table (sheared aggregate viscosity)",
    "steady": "steady viscosity table (sheared aggregate viscosity)",
    "rheology": "rheology fits (sheared fit rheology)",
    "hamaker": "Hamaker product (sheared hamaker)",
    "master_curve": "experimental master curve (sheared ingest)",
}
DESCRIPTION = "|eta*_R| vs Sr: simulations, experiments on Sr, power-law fits; SS inset"


def _load(path: str | os.PathLike[str]) -> xr.Dataset:
    return xr.load_dataset(path)


def _slope_label(ax, x: np.ndarray, y: np.ndarray, slope: float, colour: str) -> None:
    """Print the slope next to the middle of a fit line."""
    k = x.size // 2
    ax.text(x[k], y[k] * 1.12, f"{slope:.2g}", color=colour, fontsize=6.5, ha="center")


def build(
    *,
    oscillatory: str | os.PathLike[str],
    steady: str | os.PathLike[str],
    rheology: str | os.PathLike[str],
    hamaker: str | os.PathLike[str],
    master_curve: str | os.PathLike[str],
):
    """The Fig. 2 figure (module docstring) from the five products."""
    import matplotlib.pyplot as plt

    osc, ss, fits, ham, master = (
        _load(p) for p in (oscillatory, steady, rheology, hamaker, master_curve)
    )
    sim_phi = sorted(set(osc["phi"].values.tolist()))
    exp_phi = sorted(set(master["phi"].values.tolist()))
    all_phi = sorted(set(sim_phi) | set(exp_phi) | set(ss["phi"].values.tolist()))
    sr_c = float(fits["Sr_c_used"])
    fitted = bool(int(fits["Sr_c_fitted"]))

    with use_style():
        fig, ax = plt.subplots(figsize=(5.2, 3.9), layout="constrained")
        eta = osc["eta_abs"].sel(contribution="total").values
        eta_se = osc["eta_abs_se"].sel(contribution="total").values
        gammas = sorted(set(osc["gamma0"].values.tolist()))
        for phi in sim_phi:
            colour, marker = phi_colour(phi, all_phi), phi_marker(phi, all_phi)
            for g0 in gammas:
                sel = (osc["phi"].values == phi) & (osc["gamma0"].values == g0)
                if not sel.any():
                    continue
                order = np.argsort(osc["Sr"].values[sel])
                label = f"sim. $\\phi$ = {100 * phi:g}%"
                if len(gammas) > 1:
                    label += f", $\\gamma_0$ = {g0:g}"
                ax.errorbar(
                    osc["Sr"].values[sel][order],
                    eta[sel][order],
                    yerr=eta_se[sel][order],
                    fmt=marker + "-",
                    lw=0.6,
                    color=colour,
                    label=label,
                )
            k = sim_phi.index(phi)
            if int(fits["alpha_fitted"].values[k]):
                alpha = float(fits["alpha"].values[k])
                c = float(fits["alpha_log10_prefactor"].values[k])
                sr_fit = osc["Sr"].values[(osc["phi"].values == phi) & (osc["Sr"].values <= sr_c)]
                xs = np.geomspace(sr_fit.min(), sr_c, 20)
                ys = 10.0**c * xs**-alpha
                ax.plot(xs, ys, "--", color=colour, lw=0.9)
                _slope_label(ax, xs, ys, -alpha, colour)

        if int(ham["hamaker_ok"]):
            t_a = float(ham["tau_a"])
            rate = master["rate"].values
            sr_exp = rate * t_a
            for phi in exp_phi:
                colour, marker = phi_colour(phi, all_phi), phi_marker(phi, all_phi)
                sel = master["phi"].values == phi
                order = np.argsort(sr_exp[sel])
                ax.errorbar(
                    sr_exp[sel][order],
                    master["eta_star_R"].values[sel][order],
                    yerr=master["eta_star_R_uncertainty"].values[sel][order],
                    fmt=marker,
                    mfc="white",
                    ms=3.5,
                    color=colour,
                    label=f"exp. $\\phi$ = {100 * phi:g}%",
                )
                q = [i for i, p in enumerate(ham["exp_phi"].values.tolist()) if np.isclose(p, phi)]
                if q:
                    slope = float(ham["exp_exponent"].values[q[0]])
                    plateau = float(ham["exp_plateau"].values[q[0]])
                    x_c = float(ham["onset_rate"]) * t_a  # = Sr_c by the construction of A
                    xs = np.geomspace(sr_exp[sel].min(), x_c, 20)
                    ys = plateau * (xs / x_c) ** slope
                    ax.plot(xs, ys, "--", color=colour, lw=0.7, alpha=0.8)
                    _slope_label(ax, xs, ys * 0.75, slope, colour)
            # Top left: above the experimental points, left of the inset.
            label = str(ham.attrs.get("data_label", ""))
            mark_synthetic(ax, f"experiments: {label}" if label else "", y=0.98, width=34, va="top")
        else:
            note(ax, "experiments not placed on Sr: no Hamaker constant (onset not fitted)", y=0.1)

        ax.axvline(sr_c, color="0.4", ls=":", lw=0.8)
        ax.text(
            sr_c,
            0.45,
            f"Sr$_c$ = {sr_c:.3g}" + ("" if fitted else " (paper value; no fit)"),
            transform=ax.get_xaxis_transform(),
            va="center",
            ha="right",
            rotation=90,
            fontsize=6.5,
            color="0.3",
        )
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(r"Sr $= 6\eta_0\epsilon^2 a\gamma_0\omega/A$")
        ax.set_ylabel(r"$|\eta^*_R|$ (relative to $\eta_0$)")
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
        # Headroom above the data (a factor 4 on the log axis) for the steady-shear inset.
        lo, hi = ax.get_ylim()
        ax.set_ylim(lo, hi * 4.0)
        plain_log_ticks(ax)

        inset = ax.inset_axes((0.56, 0.72, 0.41, 0.25))
        ss_phi = sorted(set(ss["phi"].values.tolist()))
        eta_r = ss["eta_r"].sel(contribution="total").values
        eta_r_se = ss["eta_r_se"].sel(contribution="total").values
        for phi in ss_phi:
            sel = ss["phi"].values == phi
            order = np.argsort(ss["Sr"].values[sel])
            inset.errorbar(
                ss["Sr"].values[sel][order],
                eta_r[sel][order],
                yerr=eta_r_se[sel][order],
                fmt=phi_marker(phi, all_phi) + "-",
                ms=3,
                lw=0.6,
                color=phi_colour(phi, all_phi),
            )
        if not ss_phi:
            note(inset, "no steady-shear run")
        inset.set_xscale("log")
        inset.set_xlabel(r"Sr (SS) $= 12\pi\eta_0\epsilon^2 a\dot\gamma/A$", fontsize=6, labelpad=1)
        inset.set_ylabel(r"$\eta_R$ (SS)", fontsize=6, labelpad=1)
        inset.tick_params(labelsize=5.5)
        if eta_r.size:
            top = float(np.nanmax(eta_r + np.nan_to_num(eta_r_se)))
            inset.set_ylim(0.0, 1.3 * top)
        inset.set_title("steady shear", fontsize=6, pad=2)
        plain_log_ticks(inset)
    return fig
