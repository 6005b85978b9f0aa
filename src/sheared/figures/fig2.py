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
import textwrap

import numpy as np
import xarray as xr

from sheared.figures.style import (
    note,
    panel_title,
    phi_colour,
    phi_marker,
    plain_log_ticks,
    use_style,
)

INPUTS = {
    "oscillatory": "oscillatory_table",
    "steady": "steady_table",
    "rheology": "rheology_fits",
    "hamaker": "hamaker",
    "master_curve": "master_curve",
}
CONFIG_OPTIONS: tuple[str, ...] = ()
DESCRIPTION = "|eta*_R| vs Sr: simulations, experiments on Sr, power-law fits; SS inset"


def _load(path: str | os.PathLike[str]) -> xr.Dataset:
    return xr.load_dataset(path)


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

    data_label = ""
    with use_style():
        fig = plt.figure(figsize=(6.6, 3.9), layout="constrained")
        grid = fig.add_gridspec(2, 2, width_ratios=(2.3, 1.0), height_ratios=(1.0, 1.25))
        ax = fig.add_subplot(grid[:, 0])
        inset = fig.add_subplot(grid[0, 1])
        key = fig.add_subplot(grid[1, 1])
        key.set_axis_off()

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
                alpha_se = float(fits["alpha_se"].values[k])
                c = float(fits["alpha_log10_prefactor"].values[k])
                # over the Sr of the points the fit rests on (Sr <= Sr_c), no further
                sr_fit = osc["Sr"].values[(osc["phi"].values == phi) & (osc["Sr"].values <= sr_c)]
                xs = np.geomspace(sr_fit.min(), sr_fit.max(), 20)
                ax.plot(
                    xs,
                    10.0**c * xs**-alpha,
                    "--",
                    color=colour,
                    lw=1.1,
                    label=f"fit sim. {100 * phi:g}%: slope {-alpha:.2g} ± {alpha_se:.1g}",
                )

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
                    slope_se = float(ham["exp_exponent_se"].values[q[0]])
                    plateau = float(ham["exp_plateau"].values[q[0]])
                    x_c = float(ham["onset_rate"]) * t_a  # = Sr_c by the construction of A
                    below = sr_exp[sel][sr_exp[sel] <= x_c]
                    if below.size >= 2:
                        xs = np.geomspace(below.min(), below.max(), 20)
                        ax.plot(
                            xs,
                            plateau * (xs / x_c) ** slope,
                            "-.",
                            color=colour,
                            lw=0.7,
                            label=f"fit exp. {100 * phi:g}%: slope {slope:.2g} ± {slope_se:.1g}",
                        )
            data_label = str(ham.attrs.get("data_label", ""))
        else:
            note(ax, "experiments not placed on Sr: no Hamaker constant (onset not fitted)", y=0.1)

        ax.axvline(
            sr_c,
            color="0.4",
            ls=":",
            lw=0.9,
            zorder=0,
            label=f"Sr$_c$ = {sr_c:.3g}" + (" (fitted)" if fitted else " (paper value; no fit)"),
        )
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(r"Sr $= 6\eta_0\epsilon^2 a\gamma_0\omega/A$")
        ax.set_ylabel(r"$|\eta^*_R|$ (relative to $\eta_0$)")
        # the synthetic-data label in the panel's title: inside, it would sit on data
        wrapped = "\n".join(textwrap.wrap(f"open symbols: {data_label}", 60))
        title = "oscillatory shear" + (f"\n{wrapped}" if data_label else "")
        panel_title(ax, "a", title)
        if data_label:
            ax._left_title.set_gid("data-label")
        plain_log_ticks(ax)
        handles, labels = ax.get_legend_handles_labels()
        key.legend(handles, labels, loc="upper left", fontsize=6, borderaxespad=0.0)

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
                label=f"sim. $\\phi$ = {100 * phi:g}%",
            )
        if not ss_phi:
            note(inset, "no steady-shear run")
        inset.set_xscale("log")
        inset.set_xlabel(r"Sr (SS) $= 12\pi\eta_0\epsilon^2 a\dot\gamma/A$")
        inset.set_ylabel(r"$\eta_R$ (SS)")
        if eta_r.size:
            top = float(np.nanmax(eta_r + np.nan_to_num(eta_r_se)))
            inset.set_ylim(0.0, 1.3 * top)
        panel_title(inset, "b", "steady shear")
        inset.margins(x=0.1)
        plain_log_ticks(inset)
    return fig
