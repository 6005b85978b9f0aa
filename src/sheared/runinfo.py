"""``sheared info``: a readable summary of a run file."""

from __future__ import annotations

import json
import os

import numpy as np
import xarray as xr


def mean_viscosity(ds: xr.Dataset) -> dict[str, float]:
    """Whole-run viscosities per contribution and in total (a quick look, not the analysis).

    Oscillatory: eta' and eta'' by projection over all recorded periods (rectangle rule over
    uniformly spaced samples; periods extrapolated by period skipping hold NaN and are left
    out, rather than counted as zero stress). Steady: eta_r averaged over the second half of
    the strain.
    """
    shear = ds.stress.sel(component="xy")
    total = shear.sum("contribution", skipna=False)
    out: dict[str, float] = {}
    if ds.attrs["protocol"] == "oscillatory":
        phase = float(ds.attrs["omega"]) * ds.time
        for name in [*ds.contribution.values.tolist(), "total"]:
            s = total if name == "total" else shear.sel(contribution=name)
            out[f"eta'_{name}"] = float(2 * (s * np.cos(phase)).mean())
            out[f"eta''_{name}"] = float(2 * (s * np.sin(phase)).mean())
    else:
        late = ds.strain >= 0.5 * float(ds.strain.max())
        for name in [*ds.contribution.values.tolist(), "total"]:
            s = total if name == "total" else shear.sel(contribution=name)
            out[f"eta_r_{name}"] = float((s / ds.gamma_dot).where(late).mean())
    return out


def summary(path: str | os.PathLike[str]) -> str:
    """Parameters, dimensionless groups, length, health and mean viscosity of a run file."""
    with xr.open_dataset(path) as ds:
        a = ds.attrs
        config = json.loads(a["config_json"])
        lines = [
            f"run file   {path}",
            f"made by    {a['source']}  ({a['history']})",
            f"config     sha256 {a['config_sha256']}",
            "",
            f"protocol   {a['protocol']}   integrator {a['integrator']}  St = {a['St']:g}",
            f"phi = {a['phi']:g}   N = {a['N']}   L = {a['box_length']:.4f} a_1   "
            f"size ratio {config['size_ratio']:g}   seed {a['seed']}",
            f"Sr = {a['Sr']}   ({a['Sr_definition']})   A = {a['hamaker']:.4g} mu a^3 gdot_ref",
            f"gamma0 = {a['gamma0']:g}   omega = {a['omega']:g} gdot_ref   mu_c = {a['mu_c']:g}   "
            f"k_n = {a['k_n']:.4g}   k_t = {a['k_t']:.4g}   "
            f"k_n/(6 pi mu a gdot_ref) = {config['stiffness']:.4g}",
            f"cutoffs    h_inner = {a['h_inner']:g}  h_outer = {a['h_outer']:g}  "
            f"eps^2 = {a['eps2']:g}",
            "",
            f"length     t = {float(ds.time[-1]):.6g} / gdot_ref, strain_total = "
            f"{float(ds.strain_total[-1]):.6g}, {a['n_steps']} steps "
            f"(dt = {float(ds.dt.min()):.3g}..{float(ds.dt.max()):.3g}), "
            f"{len(ds.time)} samples, wall {a['wall_time_s']:.1f} s",
            f"health     max overlap {float(ds.max_overlap.max()):.4g} a_1, min gap "
            f"{float(ds.min_gap.min()):.4g} a_1, max stretch "
            f"{float(ds.max_tangential_stretch.max()):.4g} a_1, "
            f"overlaps > limit counted {int(ds.n_large_overlaps.sum())}, "
            f"contacts mean {float(ds.n_contacts.mean()):.1f}",
        ]
        if "energy_imbalance" in a:
            lines.append(
                f"energy     worst period imbalance {float(a['energy_imbalance']):.3g} "
                "(input - dissipated - stored, relative; docs/energy_balance.md)"
            )
        lines += [
            "",
            "viscosity  (whole run, quick look; use the analysis for error bars)",
        ]
        for key, value in mean_viscosity(ds).items():
            lines.append(f"  {key:<14} {value: .5g}")
    return "\n".join(lines)
