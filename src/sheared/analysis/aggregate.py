"""Tables over runs and the products built on them (Figs. 2-4), and the per-run product.

A *table* has one entry per run along the dimension ``case`` with coordinates ``label``,
``source`` (the run file), ``config_sha256``, ``phi``, ``Sr`` (and ``gamma0`` for oscillatory
runs); its ``source_runs`` attribute lists every run. ``Sr`` is the run's own attribute: the
oscillatory definition ``6 mu eps^2 a gamma0 omega / A`` for oscillatory runs and
``12 pi mu eps^2 a gdot / A`` for steady ones (model.md §5).

* :func:`oscillatory_table`: ``eta'``, ``eta''``, ``|eta*|`` per contribution, ``D`` per
  direction, ``<f_a^inf>`` (contact and displacement definitions), with their errors.
* :func:`steady_table`: ``eta_r``, ``N1``, ``N2``, ``Pi`` per contribution.
* :func:`stress_budget`: Fig. 3, the stk/lub/ctt/vdw parts of the relative viscosity: ``eta'``
  (the part in phase with the rate, additive over contributions) for oscillatory cases,
  ``eta_r`` for steady cases.
* :func:`diffusivity_inf`, :func:`normalised_diffusivity`: Fig. 4a.
* :func:`power_law_fits`: alpha per phi (Fig. 2) and beta (Fig. 4b).
* :func:`critical_rate`: Sr_c from one or several quantities (two-regime fit).
* :func:`analyse_run`: everything about one run in one dataset (``sheared analyse``).
"""

from __future__ import annotations

import json
from collections.abc import Sequence

import numpy as np
import xarray as xr

from sheared.analysis._common import (
    AXES,
    CONTRIBUTIONS_WITH_TOTAL,
    SOURCE_RUNS_ATTR,
    AnalysisError,
    RunLike,
    coordinate,
    finish,
    open_run,
    protocol,
    run_float,
    run_record,
    variable,
)
from sheared.analysis.activity import DEFAULT_DISPLACEMENT_THRESHOLD, active_fraction
from sheared.analysis.clusters import clusters, size_distribution
from sheared.analysis.diffusion import diffusivity
from sheared.analysis.fits import power_law_fit, two_regime_fit
from sheared.analysis.powerlaw import fit_discrete_power_law
from sheared.analysis.rheology import oscillatory_rheology, steady_rheology


def _case_label(ds: xr.Dataset) -> str:
    proto = protocol(ds)
    parts = [
        "OS" if proto == "oscillatory" else "SS",
        f"phi={run_float(ds, 'phi', 'a case label'):g}",
        f"Sr={run_float(ds, 'Sr', 'a case label'):g}",
    ]
    if proto == "oscillatory":
        parts.append(f"gamma0={run_float(ds, 'gamma0', 'a case label'):g}")
    if "seed" in ds.attrs:
        parts.append(f"seed={ds.attrs['seed']}")
    return " ".join(parts)


def _case_coords(runs: list[xr.Dataset], with_gamma0: bool) -> dict[str, xr.DataArray]:
    n = len(runs)
    records = [run_record(ds) for ds in runs]
    coords = {
        "case": coordinate(np.arange(n), "case", units="1", long_name="case index"),
        "label": coordinate(
            [_case_label(ds) for ds in runs], "case", units="1", long_name="case label"
        ),
        "source": coordinate([r["path"] for r in records], "case", units="1", long_name="run file"),
        "config_sha256": coordinate(
            [r["config_sha256"] for r in records],
            "case",
            units="1",
            long_name="sha256 of the run's config",
        ),
        "phi": coordinate(
            [run_float(ds, "phi", "a table") for ds in runs],
            "case",
            units="1",
            long_name="volume fraction",
        ),
        "Sr": coordinate(
            [run_float(ds, "Sr", "a table") for ds in runs],
            "case",
            units="1",
            long_name="characteristic rate Sr (the run's own definition)",
        ),
    }
    if with_gamma0:
        coords["gamma0"] = coordinate(
            [run_float(ds, "gamma0", "a table") for ds in runs],
            "case",
            units="1",
            long_name="strain amplitude",
        )
    return coords


def _stack(results: list[xr.Dataset], names: Sequence[str]) -> dict[str, xr.DataArray]:
    out = {}
    for name in names:
        first = results[0][name]
        values = np.stack([np.asarray(r[name].values) for r in results])
        out[name] = variable(
            values,
            ("case", *first.dims),
            units=first.attrs["units"],
            long_name=first.attrs["long_name"],
        )
    return out


def _rename_estimates(ds: xr.Dataset, prefix: str, new: str) -> xr.Dataset:
    mapping = {f"{prefix}{s}": f"{new}{s}" for s in ("", "_se", "_ci95") if f"{prefix}{s}" in ds}
    return ds.rename(mapping)


def _load(runs: Sequence[RunLike], expected: str) -> list[xr.Dataset]:
    if not runs:
        raise AnalysisError(f"a {expected} table needs at least one run")
    loaded = [open_run(r) for r in runs]
    for ds in loaded:
        if protocol(ds) != expected:
            raise AnalysisError(
                f"{run_record(ds)['path']}: {protocol(ds)} run given to the {expected} table"
            )
    return loaded


def oscillatory_table(
    runs: Sequence[RunLike],
    *,
    diffusion: bool = True,
    activity: bool = True,
    displacement_threshold: float = DEFAULT_DISPLACEMENT_THRESHOLD,
    n_boot: int = 200,
    seed: int = 0,
) -> xr.Dataset:
    """Steady-state results of oscillatory runs, one ``case`` per run.

    Variables: ``eta_prime``, ``eta_double_prime``, ``eta_abs`` (case, contribution) with
    ``_se`` and ``_ci95``; with ``diffusion``: ``D``, ``D_se`` (case, xyz); with ``activity``:
    ``f_a_inf``, ``f_a_inf_se`` (contact definition) and ``f_a_disp_inf``, ``f_a_disp_inf_se``
    (displacement above ``displacement_threshold`` a_1). A run without stroboscopic data is an
    error when ``diffusion`` or ``activity`` is asked for.
    """
    loaded = _load(runs, "oscillatory")
    rheo = []
    for ds in loaded:
        r = oscillatory_rheology(ds)
        for q in ("eta_prime", "eta_double_prime", "eta_abs"):
            r = _rename_estimates(r.drop_vars(q), f"{q}_mean", q)
        rheo.append(r)
    names = [f"{q}{s}" for q in ("eta_prime", "eta_double_prime", "eta_abs") for s in ("", "_se")]
    names += [f"{q}_ci95" for q in ("eta_prime", "eta_double_prime", "eta_abs")]
    data = _stack(rheo, names)
    data["rheology_transient_periods"] = variable(
        [int(r["transient_periods"]) for r in rheo],
        "case",
        units="1",
        long_name="periods discarded as transient (rheology)",
    )
    if diffusion:
        diff = [diffusivity(ds, n_boot=n_boot, seed=seed) for ds in loaded]
        data.update(_stack(diff, ["D", "D_se"]))
    if activity:
        act = [active_fraction(ds) for ds in loaded]
        data.update(_stack(act, ["f_a_inf", "f_a_inf_se"]))
        disp = [
            active_fraction(ds, definition="displacement", threshold=displacement_threshold)
            for ds in loaded
        ]
        for key in ("f_a_inf", "f_a_inf_se"):
            stacked = _stack(disp, [key])[key]
            stacked.attrs["long_name"] += f" (displacement > {displacement_threshold} a_1)"
            data[key.replace("f_a", "f_a_disp")] = stacked
    coords = _case_coords(loaded, with_gamma0=True)
    coords["contribution"] = ("contribution", list(CONTRIBUTIONS_WITH_TOTAL))
    if diffusion:
        coords["xyz"] = ("xyz", list(AXES))
    out = xr.Dataset(data, coords=coords)
    return finish(
        out,
        loaded,
        title="oscillatory runs: steady-state rheology, diffusivity and activity",
        displacement_threshold=float(displacement_threshold) if activity else None,
    )


def steady_table(runs: Sequence[RunLike], *, bin_strain: float = 0.5) -> xr.Dataset:
    """``eta_r``, ``N1``, ``N2``, ``Pi`` (case, contribution) with errors, one case per run."""
    loaded = _load(runs, "steady")
    res = []
    for ds in loaded:
        r = steady_rheology(ds, bin_strain=bin_strain)
        for q in ("eta_r", "N1", "N2", "Pi"):
            r = _rename_estimates(r.drop_vars(q), f"{q}_mean", q)
        res.append(r)
    names = [f"{q}{s}" for q in ("eta_r", "N1", "N2", "Pi") for s in ("", "_se", "_ci95")]
    data = _stack(res, names)
    data["rheology_transient_bins"] = variable(
        [int(r["transient_bins"]) for r in res],
        "case",
        units="1",
        long_name="strain bins discarded as start-up transient",
    )
    coords = _case_coords(loaded, with_gamma0=False)
    coords["contribution"] = ("contribution", list(CONTRIBUTIONS_WITH_TOTAL))
    out = xr.Dataset(data, coords=coords)
    return finish(out, loaded, title="steady-shear runs: rheology", bin_strain=float(bin_strain))


def stress_budget(
    oscillatory: xr.Dataset | None = None, steady: xr.Dataset | None = None
) -> xr.Dataset:
    """Fig. 3: relative-viscosity parts ``stk, lub, ctt, vdw`` (and total) per case.

    Takes the tables of :func:`oscillatory_table` and/or :func:`steady_table`. ``eta`` is
    ``eta'`` for oscillatory cases and ``eta_r`` for steady ones; ``share`` is each part over
    the total.
    """
    parts = []
    for table, key, proto in (
        (oscillatory, "eta_prime", "oscillatory"),
        (steady, "eta_r", "steady"),
    ):
        if table is None:
            continue
        n = table.sizes["case"]
        parts.append(
            xr.Dataset(
                {
                    "eta": (("case", "contribution"), table[key].values),
                    "eta_se": (("case", "contribution"), table[f"{key}_se"].values),
                },
                coords={
                    "contribution": table["contribution"].values,
                    "label": ("case", table["label"].values),
                    "source": ("case", table["source"].values),
                    "config_sha256": ("case", table["config_sha256"].values),
                    "protocol": ("case", [proto] * n),
                    "phi": ("case", table["phi"].values),
                    "Sr": ("case", table["Sr"].values),
                },
            )
        )
    if not parts:
        raise AnalysisError("stress budget: no table given")
    merged = xr.concat(parts, dim="case")
    total = merged["eta"].sel(contribution="total").values
    if np.any(total == 0):
        raise AnalysisError("stress budget: a case has zero total viscosity")
    out = xr.Dataset(
        {
            "eta": variable(
                merged["eta"].values,
                ("case", "contribution"),
                units="mu",
                long_name="relative viscosity part (eta' in OS, eta_r in SS)",
            ),
            "eta_se": variable(
                merged["eta_se"].values,
                ("case", "contribution"),
                units="mu",
                long_name="standard error of the part",
            ),
            "share": variable(
                merged["eta"].values / total[:, None],
                ("case", "contribution"),
                units="1",
                long_name="part over the total",
            ),
        },
        coords={
            "case": coordinate(
                np.arange(merged.sizes["case"]), "case", units="1", long_name="case"
            ),
            "contribution": ("contribution", [str(c) for c in merged["contribution"].values]),
            **{
                name: coordinate(merged[name].values, "case", units="1", long_name=text)
                for name, text in (
                    ("label", "case label"),
                    ("source", "run file"),
                    ("config_sha256", "sha256 of the run's config"),
                    ("protocol", "shear protocol"),
                    ("phi", "volume fraction"),
                    ("Sr", "characteristic rate Sr"),
                )
            },
        },
    )
    return finish(
        out,
        *[t for t in (oscillatory, steady) if t is not None],
        title="stress budget (Fig. 3)",
        convention="OS: eta' per contribution (in phase with the rate); SS: eta_r",
    )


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


def _table_series(table: xr.Dataset, y: str, select: dict | None) -> xr.DataArray:
    if y not in table:
        raise AnalysisError(f"table has no variable {y!r}")
    da = table[y]
    if select:
        da = da.sel(select)
    if da.dims != ("case",):
        raise AnalysisError(f"{y}: select one value along {[d for d in da.dims if d != 'case']}")
    return da


def power_law_fits(
    table: xr.Dataset,
    y: str,
    *,
    x_max: float,
    x_min: float | None = None,
    by: str | None = "phi",
    select: dict | None = None,
) -> xr.Dataset:
    """Log-log fits of ``y`` against ``Sr`` for ``Sr <= x_max``, per ``by`` group.

    ``x_max`` is required so that the fit range is a choice made from the data (e.g. the
    fitted ``Sr_c``), not a number hidden here. ``select`` picks e.g.
    ``{"contribution": "total"}`` or ``{"xyz": "x"}``. For ``eta* ~ Sr^-alpha``,
    ``alpha = -exponent``; for ``f_a ~ Sr^beta``, ``beta = exponent``.
    """
    da = _table_series(table, y, select)
    fits = []
    keys = []
    for key, idx in _groups(table, by):
        fits.append(
            power_law_fit(
                table["Sr"].values[idx],
                da.values[idx],
                x_min=x_min,
                x_max=x_max,
                name=f"{y} ({by} = {key})" if by else y,
            )
        )
        keys.append(key if key is not None else 0)
    dim = by or "group"
    out = xr.concat(fits, dim=dim, combine_attrs="drop")
    out = out.assign_coords({dim: coordinate(keys, dim, units="1", long_name=dim)})
    for name in out.data_vars:
        out[name].attrs = dict(fits[0][name].attrs)
    return finish(
        out,
        table,
        title=f"power-law fits of {y} against Sr",
        x_range=f"[{x_min}, {x_max}]",
        select=json.dumps(select or {}),
    )


def critical_rate(
    table: xr.Dataset,
    quantities: Sequence[tuple[str, dict | None]] = (("eta_abs", {"contribution": "total"}),),
    *,
    by: str | None = "phi",
    n_boot: int = 1000,
    seed: int = 0,
) -> xr.Dataset:
    """``Sr_c`` by the two-regime fit, jointly over quantities and ``by`` groups.

    Each (quantity, group) is a series with its own plateau and slope; all share ``Sr_c``.
    Returns the dataset of :func:`sheared.analysis.fits.two_regime_fit` with ``x_name="Sr"``
    plus ``Sr_c`` (= ``x_c``).
    """
    series = {}
    for y, select in quantities:
        da = _table_series(table, y, select)
        for key, idx in _groups(table, by):
            name = f"{y}" + (f"[{by}={key:g}]" if by else "")
            series[name] = (table["Sr"].values[idx], da.values[idx])
    fit = two_regime_fit(None, series, n_boot=n_boot, seed=seed, x_name="Sr")
    fit["Sr_c"] = variable(float(fit["x_c"]), (), units="1", long_name="critical rate Sr_c")
    fit.attrs[SOURCE_RUNS_ATTR] = finish(xr.Dataset(), table).attrs[SOURCE_RUNS_ATTR]
    return fit


#: Run attributes copied into the per-run product as ``run_<name>``.
RUN_IDENTITY = ("protocol", "phi", "N", "Sr", "gamma0", "omega", "period", "seed", "box_length")


def analyse_run(
    run: RunLike,
    *,
    discard_periods: int | None = None,
    displacement_threshold: float = DEFAULT_DISPLACEMENT_THRESHOLD,
    bin_strain: float = 0.5,
    n_boot: int = 200,
    seed: int = 0,
) -> xr.Dataset:
    """Everything about one run: the product of ``sheared analyse RUN.nc -o OUT.nc``.

    Oscillatory: the rheology period series and means; with stroboscopic data also the MSD
    and ``D``, ``f_a`` (both definitions) and the clusters with ``P(n)`` and, when there are
    enough clusters, the discrete power-law fit (``cluster_exponent``...). Steady: the steady
    rheology. Bookkeeping scalars carry a prefix naming their block (``rheology_``,
    ``diffusion_``, ``activity_``, ``activity_disp_``).
    """
    ds = open_run(run)
    notes: dict[str, str] = {}
    # The run's identity travels with the product, so tables can be built from products alone.
    identity = {f"run_{k}": ds.attrs[k] for k in RUN_IDENTITY if k in ds.attrs}
    if protocol(ds) == "steady":
        out = steady_rheology(ds, bin_strain=bin_strain, discard_bins=discard_periods)
        return finish(
            _prefix(
                out,
                "rheology_",
                ("transient_bins", "transient_at_limit", "n_bins_used", "n_blocks", "block_size"),
            ),
            ds,
            title="per-run analysis (steady shear)",
            **identity,
        )
    blocks = [
        _prefix(
            oscillatory_rheology(ds, discard_periods=discard_periods),
            "rheology_",
            ("transient_periods", "transient_at_limit", "n_periods_used", "n_blocks", "block_size"),
        )
    ]
    if "positions" in ds.variables:
        diff = diffusivity(ds, discard_periods=discard_periods, n_boot=n_boot, seed=seed)
        blocks.append(_prefix(diff, "diffusion_", ("transient_periods", "n_periods_used")))
    if "active" in ds.variables:
        act = active_fraction(ds, discard_periods=discard_periods)
        blocks.append(
            _prefix(act, "activity_", ("transient_periods", "transient_at_limit", "n_periods_used"))
        )
    if "positions" in ds.variables:
        disp = active_fraction(
            ds,
            definition="displacement",
            threshold=displacement_threshold,
            discard_periods=discard_periods,
        )
        disp = disp.rename(
            {v: v.replace("f_a", "f_a_disp") for v in disp.data_vars if v.startswith("f_a")}
        )
        blocks.append(
            _prefix(
                disp,
                "activity_disp_",
                ("transient_periods", "transient_at_limit", "n_periods_used"),
            )
        )
    if "contact_frame" in ds.variables:
        cl = clusters(ds)
        blocks.append(cl.rename({"transient_frames": "clusters_transient_frames"}))
        try:
            dist = size_distribution(cl)
            blocks.append(dist.rename({"count": "cluster_count", "P": "cluster_P"}))
            fit = fit_discrete_power_law(cl["size"])
            blocks.append(fit.rename({v: f"cluster_{v}" for v in fit.data_vars}))
        except AnalysisError as exc:
            notes["cluster_note"] = str(exc)
    merged = xr.merge(blocks, combine_attrs="drop_conflicts", join="outer", compat="override")
    return finish(
        merged,
        ds,
        title="per-run analysis (oscillatory shear)",
        displacement_threshold=float(displacement_threshold),
        **identity,
        **notes,
    )


def _prefix(ds: xr.Dataset, prefix: str, names: Sequence[str]) -> xr.Dataset:
    return ds.rename({n: f"{prefix}{n}" for n in names if n in ds})
