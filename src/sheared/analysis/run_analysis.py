"""The per-run analysis product (``sheared analyse RUN.nc -o OUT.nc``): everything about one
run in one dataset, read by the tables of :mod:`sheared.analysis.tables`."""

from __future__ import annotations

from collections.abc import Sequence

import xarray as xr

from sheared.analysis._common import AnalysisError, RunLike, finish, open_run, protocol
from sheared.analysis.activity import DEFAULT_DISPLACEMENT_THRESHOLD, active_fraction
from sheared.analysis.clusters import clusters, size_distribution
from sheared.analysis.diffusion import diffusivity
from sheared.analysis.powerlaw import fit_discrete_power_law
from sheared.analysis.rheology import oscillatory_rheology, steady_rheology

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
