"""The microstructure fits (``sheared fit microstructure``, fits/microstructure.nc; Fig. 4).

* **D^inf** (:func:`diffusivity_inf`): the mean ``D`` of the runs at the largest Sr of each
  phi; **D/D^inf** (:func:`normalised_diffusivity`) per case.
* **D/D^inf** and **beta** (:func:`microstructure_fits`): log-log least squares of
  ``D_x / D_x^inf`` and of ``<f_a^inf>`` against Sr for ``Sr <= Sr_c``, pooled over phi
  (the paper does not distinguish them). Points with a non-positive value (no activity)
  cannot enter a log fit and are counted in ``<name>_n_excluded``.
* **P(n)**: discrete maximum-likelihood power law of the cluster sizes ``n >= 2`` pooled over
  every microstructure run; ``pn_exponent`` is the slope ``-s`` of ``P(n) ~ n^-s``.

The tables are those of :mod:`sheared.analysis.tables`. A fit the data cannot support is NaN
with a note (:mod:`sheared.analysis._products`).
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from sheared.analysis._common import AXES, AnalysisError, coordinate, finish, variable
from sheared.analysis._products import attempt, flag, scalar
from sheared.analysis.fits import power_law_fit
from sheared.analysis.powerlaw import fit_discrete_power_law


def _groups(table: xr.Dataset, by: str | None) -> list[tuple[float | None, np.ndarray]]:
    if by is None:
        return [(None, np.arange(table.sizes["case"]))]
    values = np.asarray(table[by].values)
    return [(float(v), np.flatnonzero(values == v)) for v in np.unique(values)]


def diffusivity_inf(
    table: xr.Dataset, *, by: str | None = "phi", sr_min: float | None = None
) -> xr.Dataset:
    """``D^inf``: mean ``D`` of the large-Sr runs of each ``by`` group.

    The runs used are those with ``Sr >= sr_min`` or, by default, those at the largest ``Sr`` of
    the group. The standard error combines the runs' errors, ``sqrt(sum se_i^2) / n``.
    """
    if "D" not in table:
        raise AnalysisError("D^inf: the table has no diffusivities (built with diffusion=False?)")
    rows = []
    keys = []
    for key, idx in _groups(table, by):
        sr = table["Sr"].values[idx]
        chosen = idx[sr >= sr_min] if sr_min is not None else idx[sr == sr.max()]
        if chosen.size == 0:
            raise AnalysisError(f"D^inf: no run with Sr >= {sr_min} for {by} = {key}")
        d = table["D"].values[chosen]
        se = table["D_se"].values[chosen]
        rows.append(
            (
                d.mean(axis=0),
                np.sqrt((se**2).sum(axis=0)) / chosen.size,
                chosen.size,
                float(table["Sr"].values[chosen].min()),
            )
        )
        keys.append(key)
    dim = by or "group"
    out = xr.Dataset(
        {
            "D_inf": variable(
                np.stack([r[0] for r in rows]),
                (dim, "xyz"),
                units=table["D"].attrs["units"],
                long_name="D in the large-Sr limit (mean of the largest-Sr runs)",
            ),
            "D_inf_se": variable(
                np.stack([r[1] for r in rows]),
                (dim, "xyz"),
                units=table["D"].attrs["units"],
                long_name="standard error of D_inf",
            ),
            "n_runs": variable([r[2] for r in rows], dim, units="1", long_name="runs averaged"),
            "Sr_min_used": variable(
                [r[3] for r in rows], dim, units="1", long_name="smallest Sr among them"
            ),
        },
        coords={
            dim: coordinate(
                [k if k is not None else 0 for k in keys], dim, units="1", long_name=dim
            ),
            "xyz": ("xyz", list(AXES)),
        },
    )
    rule = f"runs with Sr >= {sr_min}" if sr_min is not None else "runs at the largest Sr"
    return finish(out, table, title="large-Sr diffusivity D^inf", rule=rule)


def normalised_diffusivity(table: xr.Dataset, d_inf: xr.Dataset) -> xr.Dataset:
    """``D / D^inf`` per case (Fig. 4a), with relative errors added in quadrature."""
    dim = next(d for d in d_inf["D_inf"].dims if d != "xyz")
    if dim == "group":
        ref = np.broadcast_to(d_inf["D_inf"].values[0], table["D"].shape)
        ref_se = np.broadcast_to(d_inf["D_inf_se"].values[0], table["D"].shape)
    else:
        keys = np.asarray(d_inf[dim].values)
        pos = [int(np.flatnonzero(keys == v)[0]) if v in keys else -1 for v in table[dim].values]
        if min(pos) < 0:
            raise AnalysisError(f"D/D^inf: a case has a {dim} without a D^inf")
        ref = d_inf["D_inf"].values[pos]
        ref_se = d_inf["D_inf_se"].values[pos]
    if np.any(ref <= 0):
        raise AnalysisError("D/D^inf: D^inf is not positive")
    ratio = table["D"].values / ref
    rel = np.hypot(table["D_se"].values / np.abs(table["D"].values).clip(1e-300), ref_se / ref)
    out = xr.Dataset(
        {
            "D_norm": variable(ratio, ("case", "xyz"), units="1", long_name="D / D^inf"),
            "D_norm_se": variable(
                np.abs(ratio) * rel, ("case", "xyz"), units="1", long_name="standard error"
            ),
        },
        coords={k: table[k] for k in ("case", "label", "phi", "Sr", "source")}
        | {"xyz": ("xyz", list(AXES))},
    )
    return finish(out, table, d_inf, title="normalised diffusivity D / D^inf (Fig. 4a)")


def _positive_fit(
    x: np.ndarray, y: np.ndarray, x_max: float, name: str
) -> tuple[xr.Dataset | None, str, int]:
    """Power-law fit of the points with ``x <= x_max`` and ``y > 0``; excluded count."""
    keep = np.isfinite(y) & (x <= x_max)
    positive = keep & (y > 0)
    fit, note = attempt(power_law_fit, x[positive], y[positive], name=name)
    return fit, note, int(keep.sum() - positive.sum())


def microstructure_fits(micro: xr.Dataset, rheology: xr.Dataset) -> xr.Dataset:
    """``D/D^inf``, its slope below Sr_c, beta and the P(n) exponent (module docstring).

    Returns
    -------
    xarray.Dataset
        Over ``case``: ``D_norm``, ``D_norm_se`` (case, xyz); over ``phi``: ``D_inf``,
        ``D_inf_se`` (phi, xyz; a_1^2); scalars ``dnorm_slope``, ``dnorm_slope_se``,
        ``dnorm_log10_prefactor``, ``dnorm_n_points``, ``dnorm_n_excluded``, ``dnorm_fitted``;
        the same with prefix ``beta``; ``pn_exponent`` (``-s``), ``pn_exponent_se``,
        ``pn_n_tail``, ``pn_n_min``, ``pn_ks_distance``, ``pn_fitted``; over ``n``: ``P`` and
        ``P_count``; ``fit_x_max`` (the Sr_c used as the upper end of the fits).
    """
    x_max = float(rheology["Sr_c_used"])
    sr = micro["Sr"].values
    n_case = micro.sizes["case"]
    notes: dict[str, str] = {}
    d_inf, note = attempt(diffusivity_inf, micro, by="phi")
    d_norm = None
    if d_inf is not None:
        d_norm, note = attempt(normalised_diffusivity, micro, d_inf)
    phis = np.unique(micro["phi"].values)
    if d_norm is None:
        notes["dnorm"] = note
        norm = norm_se = np.full((n_case, 3), np.nan)
    else:
        norm, norm_se = d_norm["D_norm"].values, d_norm["D_norm_se"].values
    if d_inf is None:
        inf = inf_se = np.full((phis.size, 3), np.nan)
    else:
        inf, inf_se = d_inf["D_inf"].values, d_inf["D_inf_se"].values

    data: dict[str, xr.DataArray] = {
        "D_norm": variable(norm, ("case", "xyz"), units="1", long_name="D / D^inf"),
        "D_norm_se": variable(norm_se, ("case", "xyz"), units="1", long_name="standard error"),
        "D_inf": variable(
            inf,
            ("phi", "xyz"),
            units=micro["D"].attrs["units"],
            long_name="D^inf: mean D of the largest-Sr runs of each phi",
        ),
        "D_inf_se": variable(
            inf_se, ("phi", "xyz"), units=micro["D"].attrs["units"], long_name="standard error"
        ),
        "fit_x_max": scalar(x_max, "1", "largest Sr in the fits (Sr_c_used)"),
    }
    # carried for the report's table of when contacts appeared (tables.microstructure_table)
    for name in ("contact_free_period", "contact_onset_period", "periods_run"):
        if name in micro:
            data[name] = micro[name].copy()
    for prefix, values, what in (
        ("dnorm", norm[:, 0], "D_x / D_x^inf"),
        ("beta", micro["f_a_inf"].values, "<f_a^inf>"),
    ):
        if prefix == "dnorm" and d_norm is None:
            fit, excluded = None, 0
        else:
            fit, note, excluded = _positive_fit(sr, values, x_max, what)
            if fit is None:
                notes[prefix] = note
        ok = fit is not None
        get = (lambda k, f=fit: float(f[k])) if ok else (lambda k: np.nan)
        data[prefix if prefix == "beta" else f"{prefix}_slope"] = scalar(
            get("exponent"), "1", f"log-log slope of {what} against Sr for Sr <= Sr_c"
        )
        data[f"{prefix}_se" if prefix == "beta" else f"{prefix}_slope_se"] = scalar(
            get("exponent_se"), "1", "standard error of the slope"
        )
        data[f"{prefix}_log10_prefactor"] = scalar(
            get("log10_prefactor"), "1", "log10 of the prefactor of the fit"
        )
        data[f"{prefix}_n_points"] = variable(
            int(fit["n_points"]) if ok else 0, (), units="1", long_name="points in the fit"
        )
        data[f"{prefix}_n_excluded"] = variable(
            excluded, (), units="1", long_name="points in range left out: value <= 0 (no log)"
        )
        data[f"{prefix}_fitted"] = flag(ok, what=what)

    sizes = np.asarray(micro["cluster_size"].values, dtype=np.int64)
    sizes = sizes[sizes >= 2]
    n_max = int(sizes.max()) if sizes.size else 2
    n_values = np.arange(2, n_max + 1)
    counts = np.bincount(sizes - 2, minlength=n_values.size) if sizes.size else np.zeros(1, int)
    data["P_count"] = variable(counts, "n", units="1", long_name="clusters of size n, pooled")
    data["P"] = variable(
        counts / max(sizes.size, 1), "n", units="1", long_name="cluster size distribution P(n)"
    )
    pn, note = attempt(fit_discrete_power_law, sizes, n_min=2)
    if pn is None:
        notes["pn"] = note
    for key, src, text in (
        ("pn_exponent", "exponent", "slope -s of P(n) ~ n^-s (discrete MLE, n >= 2)"),
        ("pn_exponent_se", "exponent_se", "standard error of the slope"),
        ("pn_ks_distance", "ks_distance", "KS distance data vs fit"),
    ):
        value = np.nan if pn is None else float(pn[src]) * (-1.0 if key == "pn_exponent" else 1.0)
        data[key] = scalar(value, "1", text)
    data["pn_n_tail"] = variable(
        int(sizes.size), (), units="1", long_name="clusters of size >= 2 pooled over the runs"
    )
    data["pn_n_min"] = variable(2, (), units="1", long_name="smallest cluster size in the fit")
    data["pn_fitted"] = flag(pn is not None, what="the P(n) exponent")
    # The tables' per-case phi becomes case_phi: phi here is the dimension of D_inf.
    coords = {
        name: micro[name]
        for name in ("case", "label", "source", "Sr", "gamma0")
        if name in micro.coords
    }
    coords["case_phi"] = coordinate(
        micro["phi"].values, "case", units="1", long_name="volume fraction of the case"
    )
    coords["phi"] = coordinate(phis, "phi", units="1", long_name="volume fraction")
    coords["n"] = coordinate(n_values, "n", units="1", long_name="cluster size")
    coords["xyz"] = ("xyz", list(AXES))
    out = xr.Dataset(data, coords=coords)
    return finish(
        out,
        micro,
        rheology,
        title="microstructure fits: D/D^inf, beta, P(n)",
        fit_rule=(
            "log-log least squares against Sr for Sr <= Sr_c_used, pooled over phi; "
            "non-positive values left out (counted in *_n_excluded)"
        ),
        D_inf_rule="mean D of the runs at the largest Sr of each phi",
        pn_rule="discrete MLE, n_min = 2, clusters pooled over frames and runs",
        Sr_c_origin=str(rheology.attrs.get("Sr_c_origin", "")),
        **{f"{k}_note": v for k, v in notes.items()},
    )
