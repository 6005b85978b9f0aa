"""Tables over runs, stacked from the per-run products of ``sheared analyse``.

The workflow analyses every run once (rule ``analyse_run``); the aggregates only stack those
products. A table has dimension ``case`` with coordinates ``label``, ``source`` = the run
file, ``config_sha256`` = the run's config hash, ``phi``, ``Sr`` and, for oscillatory runs,
``gamma0``; the fits (:mod:`sheared.analysis.rheology_fits`,
:mod:`~sheared.analysis.microstructure_fits`) read them.

* :func:`oscillatory_viscosity_table`: ``eta_prime``, ``eta_double_prime``, ``eta_abs`` per
  contribution with ``_se`` and ``_ci95`` (units mu).
* :func:`steady_viscosity_table`: ``eta_r``, ``N1``, ``N2``, ``Pi`` per contribution.
* :func:`microstructure_table`: ``D`` (a_1^2 per unit strain), ``f_a_inf``, ``f_a_disp_inf``
  with errors, the mean clustered fraction and the cluster sizes pooled over runs (Fig. 4).
* :func:`budget_table`: the stress budget (Fig. 3) of the runs given (:func:`stress_budget`
  of the two viscosity tables).

A product whose run identity (the ``run_*`` attributes written by ``analyse_run``) or whose
needed variables are missing is an :class:`~sheared.analysis.AnalysisError` naming the file.
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from sheared.analysis._common import (
    AXES,
    CONTRIBUTIONS_WITH_TOTAL,
    SOURCE_RUNS_ATTR,
    AnalysisError,
    coordinate,
    finish,
    variable,
)
from sheared.analysis.activity import contact_onset

ProductLike = xr.Dataset | str | os.PathLike[str]

#: Per-run statistics copied into the viscosity tables: product name -> table name.
OSCILLATORY_VISCOSITIES = ("eta_prime", "eta_double_prime", "eta_abs")
STEADY_VISCOSITIES = ("eta_r", "N1", "N2", "Pi")


def open_product(product: ProductLike) -> xr.Dataset:
    """The per-run product as an in-memory dataset; its file name is kept for messages."""
    if isinstance(product, xr.Dataset):
        return product
    path = Path(product)
    if not path.is_file():
        raise AnalysisError(f"{path}: analysis product not found")
    ds = xr.load_dataset(path)
    ds.encoding["source"] = str(path)
    return ds


def _name(ds: xr.Dataset) -> str:
    return str(ds.encoding.get("source") or ds.attrs.get("title") or "<in-memory product>")


def run_identity(ds: xr.Dataset) -> dict[str, Any]:
    """``protocol``, ``phi``, ``Sr``, ``gamma0`` (oscillatory), ``seed`` of the product's run."""
    out: dict[str, Any] = {}
    for key in ("protocol", "phi", "Sr", "seed", "gamma0"):
        attr = f"run_{key}"
        if attr not in ds.attrs:
            if key in ("seed", "gamma0"):
                continue
            raise AnalysisError(
                f"{_name(ds)}: no attribute {attr!r}; not a product of 'sheared analyse' "
                "(or written before run identities were recorded: re-run the analysis)"
            )
        out[key] = ds.attrs[attr]
    out["protocol"] = str(out["protocol"])
    out["phi"] = float(out["phi"])
    out["Sr"] = float(out["Sr"])
    if "gamma0" in out:
        out["gamma0"] = float(out["gamma0"])
    return out


def _run_record(ds: xr.Dataset) -> dict[str, str]:
    """The run file (and its config hash) the per-run product was made from."""
    text = ds.attrs.get(SOURCE_RUNS_ATTR)
    records = json.loads(text) if isinstance(text, str) else list(text or [])
    if len(records) != 1:
        raise AnalysisError(
            f"{_name(ds)}: expected one source run in {SOURCE_RUNS_ATTR!r}, found {len(records)}"
        )
    return {"path": str(records[0]["path"]), "config_sha256": str(records[0]["config_sha256"])}


def _label(ident: dict[str, Any]) -> str:
    parts = ["OS" if ident["protocol"] == "oscillatory" else "SS"]
    parts += [f"phi={ident['phi']:g}", f"Sr={ident['Sr']:g}"]
    if ident["protocol"] == "oscillatory":
        parts.append(f"gamma0={ident['gamma0']:g}")
    if "seed" in ident:
        parts.append(f"seed={ident['seed']}")
    return " ".join(parts)


def _load(products: Sequence[ProductLike], expected: str) -> list[xr.Dataset]:
    loaded = [open_product(p) for p in products]
    for ds in loaded:
        found = run_identity(ds)["protocol"]
        if found != expected:
            raise AnalysisError(f"{_name(ds)}: {found} product given to the {expected} table")
    return loaded


def _case_coords(loaded: list[xr.Dataset], with_gamma0: bool) -> dict[str, xr.DataArray]:
    idents = [run_identity(ds) for ds in loaded]
    records = [_run_record(ds) for ds in loaded]
    coords = {
        "case": coordinate(np.arange(len(loaded)), "case", units="1", long_name="case index"),
        "label": coordinate(
            np.asarray([_label(i) for i in idents], dtype=str),
            "case",
            units="1",
            long_name="case label",
        ),
        "source": coordinate(
            np.asarray([r["path"] for r in records], dtype=str),
            "case",
            units="1",
            long_name="run file",
        ),
        "config_sha256": coordinate(
            np.asarray([r["config_sha256"] for r in records], dtype=str),
            "case",
            units="1",
            long_name="sha256 of the run's config",
        ),
        "phi": coordinate(
            np.asarray([i["phi"] for i in idents], dtype=float),
            "case",
            units="1",
            long_name="volume fraction",
        ),
        "Sr": coordinate(
            np.asarray([i["Sr"] for i in idents], dtype=float),
            "case",
            units="1",
            long_name="characteristic rate Sr (the run's own definition)",
        ),
    }
    if with_gamma0:
        coords["gamma0"] = coordinate(
            np.asarray([i["gamma0"] for i in idents], dtype=float),
            "case",
            units="1",
            long_name="strain amplitude",
        )
    return coords


def _require(ds: xr.Dataset, names: Sequence[str], what: str) -> None:
    missing = [n for n in names if n not in ds.variables]
    if missing:
        hint = ""
        if any(n.startswith(("D", "f_a")) for n in missing):
            hint = " (the run recorded no stroboscopic data: record.stroboscopic was false)"
        raise AnalysisError(f"{_name(ds)}: {what} needs {', '.join(missing)}{hint}")


def _stack_estimates(
    loaded: list[xr.Dataset], quantities: Sequence[str], trailing: tuple[str, ...], size: int
) -> dict[str, xr.DataArray]:
    """``q``, ``q_se``, ``q_ci95`` per case from the products' ``q_mean``, ``q_mean_se``..."""
    out = {}
    for q in quantities:
        for suffix in ("", "_se", "_ci95"):
            src = f"{q}_mean{suffix}"
            for ds in loaded:
                _require(ds, [src], "a viscosity table")
            values = (
                np.stack([np.asarray(ds[src].values, dtype=float) for ds in loaded])
                if loaded
                else np.zeros((0, size))
            )
            attrs = loaded[0][src].attrs if loaded else {"units": "mu", "long_name": src}
            out[f"{q}{suffix}"] = variable(
                values,
                ("case", *trailing),
                units=attrs["units"],
                long_name=attrs["long_name"],
            )
    return out


def oscillatory_viscosity_table(products: Sequence[ProductLike]) -> xr.Dataset:
    """Steady-state ``eta'``, ``eta''`` and ``|eta*|`` (case, contribution) of oscillatory runs,
    with standard errors and 95 % half-widths, in units of mu."""
    loaded = _load(products, "oscillatory")
    data = _stack_estimates(
        loaded, OSCILLATORY_VISCOSITIES, ("contribution",), len(CONTRIBUTIONS_WITH_TOTAL)
    )
    data["rheology_transient_periods"] = variable(
        np.asarray([int(ds["rheology_transient_periods"]) for ds in loaded], dtype=np.int64),
        "case",
        units="1",
        long_name="periods discarded as transient (rheology)",
    )
    coords = _case_coords(loaded, with_gamma0=True)
    coords["contribution"] = ("contribution", list(CONTRIBUTIONS_WITH_TOTAL))
    return finish(
        xr.Dataset(data, coords=coords),
        loaded,
        title="oscillatory runs: steady-state viscosities",
    )


def steady_viscosity_table(products: Sequence[ProductLike]) -> xr.Dataset:
    """``eta_r``, ``N1``, ``N2``, ``Pi`` (case, contribution) of steady runs, with errors."""
    loaded = _load(products, "steady")
    data = _stack_estimates(
        loaded, STEADY_VISCOSITIES, ("contribution",), len(CONTRIBUTIONS_WITH_TOTAL)
    )
    data["rheology_transient_bins"] = variable(
        np.asarray([int(ds["rheology_transient_bins"]) for ds in loaded], dtype=np.int64),
        "case",
        units="1",
        long_name="strain bins discarded as start-up transient",
    )
    coords = _case_coords(loaded, with_gamma0=False)
    coords["contribution"] = ("contribution", list(CONTRIBUTIONS_WITH_TOTAL))
    return finish(xr.Dataset(data, coords=coords), loaded, title="steady-shear runs: rheology")


def microstructure_table(products: Sequence[ProductLike]) -> xr.Dataset:
    """Diffusivities, active fractions and pooled cluster sizes of oscillatory runs (Fig. 4).

    Variables: ``D``, ``D_se`` (case, xyz) in a_1^2 per unit accumulated strain;
    ``f_a_inf``, ``f_a_inf_se`` (contact definition) and ``f_a_disp_inf``,
    ``f_a_disp_inf_se`` (displacement definition); ``contact_free_period`` and
    ``contact_onset_period`` (case,
    :func:`sheared.analysis.activity.contact_onset`), ``periods_run``;
    ``clustered_fraction`` (case, the mean over
    the analysed frames); over dimension ``cluster``: ``cluster_size`` and ``cluster_case``
    (every cluster of two or more particles, pooled over frames and runs).
    """
    loaded = _load(products, "oscillatory")
    if not loaded:
        raise AnalysisError("a microstructure table needs at least one run")
    needed = ["D", "D_se", "f_a_inf", "f_a_inf_se", "f_a_disp_inf", "f_a_disp_inf_se"]
    for ds in loaded:
        _require(ds, [*needed, "f_a", "size", "clustered_fraction"], "a microstructure table")
    data: dict[str, xr.DataArray] = {}
    for name in needed:
        first = loaded[0][name]
        data[name] = variable(
            np.stack([np.asarray(ds[name].values, dtype=float) for ds in loaded]),
            ("case", *first.dims),
            units=first.attrs["units"],
            long_name=first.attrs["long_name"],
        )
    # When attraction acts: contacts need many periods to form (docs/analysis.md), so the first
    # period with a contact tells whether a run was long enough to see them at all.
    free, onset, periods = zip(*(contact_onset(ds["f_a"].values) for ds in loaded), strict=True)
    data["contact_free_period"] = variable(
        np.asarray(free, dtype=float),
        "case",
        units="1",
        long_name="first period without any contact, counted from 1 (NaN: none)",
    )
    data["contact_onset_period"] = variable(
        np.asarray(onset, dtype=float),
        "case",
        units="1",
        long_name="first period with a contact after a contact-free one (NaN: none)",
    )
    data["periods_run"] = variable(
        np.asarray(periods, dtype=np.int64), "case", units="1", long_name="periods in the run"
    )
    data["clustered_fraction"] = variable(
        np.asarray([float(ds["clustered_fraction"].mean()) for ds in loaded]),
        "case",
        units="1",
        long_name="fraction of particles in clusters (mean over the analysed frames)",
    )
    sizes = [np.asarray(ds["size"].values, dtype=np.int64) for ds in loaded]
    data["cluster_size"] = variable(
        np.concatenate(sizes),
        "cluster",
        units="1",
        long_name="cluster size n (n >= 2), pooled over frames and runs",
    )
    data["cluster_case"] = variable(
        np.concatenate([np.full(s.size, k, dtype=np.int64) for k, s in enumerate(sizes)]),
        "cluster",
        units="1",
        long_name="case of the cluster",
    )
    coords = _case_coords(loaded, with_gamma0=True)
    coords["xyz"] = ("xyz", list(AXES))
    return finish(
        xr.Dataset(data, coords=coords),
        loaded,
        title="oscillatory runs: diffusivity, activity and clusters",
    )


def stress_budget(
    oscillatory: xr.Dataset | None = None, steady: xr.Dataset | None = None
) -> xr.Dataset:
    """Fig. 3: relative-viscosity parts ``stk, lub, ctt, vdw`` (and total) per case.

    Takes the tables of :func:`oscillatory_viscosity_table` and/or
    :func:`steady_viscosity_table`. ``eta`` is ``eta'`` for oscillatory cases and ``eta_r``
    for steady ones; ``share`` is each part over the total.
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


def budget_table(products: Sequence[ProductLike]) -> xr.Dataset:
    """The stress budget (Fig. 3) of the given runs: ``eta'`` per contribution for oscillatory
    cases, ``eta_r`` for steady ones (:func:`stress_budget`)."""
    loaded = [open_product(p) for p in products]
    osc = [ds for ds in loaded if run_identity(ds)["protocol"] == "oscillatory"]
    steady = [ds for ds in loaded if run_identity(ds)["protocol"] == "steady"]
    return stress_budget(
        oscillatory_viscosity_table(osc) if osc else None,
        steady_viscosity_table(steady) if steady else None,
    )
