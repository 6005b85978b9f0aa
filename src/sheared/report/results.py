"""The plain numbers the claims rest on, read out of the workflow's products.

:func:`extract_results` reads them (``sheared fit``, ``sheared hamaker``, ``sheared
phase-diagram``, ``sheared aggregate budget``) into one :class:`Results`; the claim rules of
:mod:`sheared.report.claims` decide the statuses from it.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import xarray as xr


@dataclass
class Results:
    """The plain numbers the claims rest on (NaN = not available)."""

    sr_c: float = math.nan
    sr_c_log10_se: float = math.nan
    sr_c_used: float = math.nan
    sr_c_fitted: bool = False
    #: phi -> (alpha, se), fitted phi only.
    alpha: dict[float, tuple[float, float]] = field(default_factory=dict)
    #: steady phi -> (slope, se), fitted phi only.
    ss_slope: dict[float, tuple[float, float]] = field(default_factory=dict)
    vdw_share: float = math.nan
    vdw_share_se: float = math.nan
    ctt_share_os: float = math.nan
    ctt_share_os_se: float = math.nan
    budget_phi: float = math.nan
    dnorm_slope: float = math.nan
    dnorm_slope_se: float = math.nan
    beta: float = math.nan
    beta_se: float = math.nan
    pn_exponent: float = math.nan
    pn_exponent_se: float = math.nan
    pn_n_tail: int = 0
    hamaker: float = math.nan
    hamaker_se: float = math.nan
    onset_rate: float = math.nan
    onset_rate_se: float = math.nan
    tau_a: float = math.nan
    experiment_synthetic: bool = True
    gamma0_omega_c: float = math.nan
    gamma0_omega_c_se: float = math.nan
    gamma0_phi_c: float = math.nan
    window_volume: float = math.nan
    #: (phi, Sr) -> (first contact-free period, contact onset after it, periods run), NaN
    #: where none; the microstructure runs (sheared.analysis.tables.contact_onset)
    contact_onset: dict[tuple[float, float], tuple[float, float, int]] = field(default_factory=dict)
    #: the Sr values of the oscillatory sweep (to say when Sr_c sits on one of them)
    sr_grid: tuple[float, ...] = ()
    #: the run-length analysis (sheared run-length; Fig. 6): None when not given
    run_length: RunLengthResults | None = None
    #: what inertia and pre-shear change (sheared protocol-effects): None when not given
    protocol_effects: ProtocolResults | None = None
    notes: dict[str, str] = field(default_factory=dict)


@dataclass(frozen=True)
class CompareGroupResults:
    """One comparison group of the run-length product (its own law; NaN where not fitted,
    with ``note``): its onset law, Sr_c at the authors' run length with its log10 interval
    (``low``/``high`` with the group's own Student quantile ``t_factor``), its controls."""

    label: str
    source: str = ""
    phi: float = math.nan
    N: int = 0
    fitted: bool = False
    note: str = ""
    exponent_sr: float = math.nan
    exponent_sr_se: float = math.nan
    log10_prefactor: float = math.nan
    log10_prefactor_se: float = math.nan
    t_factor: float = math.nan
    n_used: int = 0
    n_censored: int = 0
    sr_c_authors: float = math.nan
    sr_c_authors_log10_se: float = math.nan
    sr_c_authors_low: float = math.nan
    sr_c_authors_high: float = math.nan
    control_runs: int = 0
    control_contacts: int = 0
    control_periods: float = math.nan
    control_msd_total: float = math.nan

    def is_at(self, phi: float, n: int) -> bool:
        """True for the group of volume fraction ``phi`` and ``n`` particles."""
        return n == self.N and math.isclose(self.phi, phi, abs_tol=1e-6)


@dataclass
class RunLengthResults:
    """The onset-period law and Sr_c at the default and the authors' run lengths (log10
    intervals: ``low``/``high`` are 10^(log10 x -+ t se), t the product's Student quantile)."""

    fitted: bool = False
    note: str = ""
    exponent_sr: float = math.nan
    exponent_sr_se: float = math.nan
    exponent_gamma0: float = math.nan
    exponent_gamma0_se: float = math.nan
    log10_prefactor: float = math.nan
    log10_prefactor_se: float = math.nan
    t_factor: float = math.nan
    confidence: float = math.nan
    gamma0_ref: float = math.nan
    n_used: int = 0
    n_censored: int = 0
    n_censored_inconsistent: int = 0
    periods_default: float = math.nan
    periods_authors: float = math.nan
    sr_c_default: float = math.nan
    sr_c_default_log10_se: float = math.nan
    sr_c_default_low: float = math.nan
    sr_c_default_high: float = math.nan
    sr_c_authors: float = math.nan
    sr_c_authors_log10_se: float = math.nan
    sr_c_authors_low: float = math.nan
    sr_c_authors_high: float = math.nan
    periods_for_paper_sr_c: float = math.nan
    periods_for_paper_sr_c_log10_se: float = math.nan
    control_runs: int = 0
    control_contacts: int = 0
    control_periods: float = math.nan
    control_msd_total: float = math.nan
    #: N of the fitted runs
    n_fitted: tuple[int, ...] = ()
    #: the comparison groups (one per file and (phi, N) in it), in the product's order
    compare: tuple[CompareGroupResults, ...] = ()

    def compare_group(self, phi: float, n: int) -> CompareGroupResults | None:
        """The first comparison group at ``phi`` and ``n`` particles, or None."""
        return next((g for g in self.compare if g.is_at(phi, n)), None)


@dataclass(frozen=True)
class ProtocolRun:
    """One run of the inertia or pre-shear measurements (NaN = not recorded; Sr = inf: no
    attraction; first_contact NaN: no contact in the run)."""

    name: str
    sr: float
    periods: int
    first_contact: float = math.nan
    active_fraction: float = math.nan
    diffusivity: float = math.nan
    diffusivity_ratio: float = math.nan
    active_fraction_ratio: float = math.nan
    #: standard error of active_fraction_ratio (NaN: not known)
    active_fraction_ratio_se: float = math.nan
    eta_double_prime: float = math.nan
    pre_shear_strain: float = math.nan


@dataclass
class ProtocolResults:
    """The inertia runs (inertial and overdamped schemes) and the pre-shear runs (fresh and
    pre-sheared starts) of ``sheared protocol-effects``; empty lists when not measured."""

    inertia: list[ProtocolRun] = field(default_factory=list)
    inertia_st: float = math.nan
    inertia_n: float = math.nan
    pre_shear: list[ProtocolRun] = field(default_factory=list)
    pre_shear_strain: float = math.nan
    pre_shear_n: float = math.nan
    #: "pre_shear.py" or "partial" (the hand-made file), "" when not measured
    pre_shear_format: str = ""


def extract_protocol_effects(ds: xr.Dataset) -> ProtocolResults:
    """The numbers of the protocol-effects product (``sheared protocol-effects``)."""
    out = ProtocolResults()
    for dim, prefix, label in (
        ("inertia_run", "", "scheme"),
        ("pre_shear_run", "pre_shear_", "pre_shear_state"),
    ):
        if dim not in ds.dims:
            continue
        runs = []
        for k in range(ds.sizes[dim]):

            def value(name: str, k: int = k, prefix: str = prefix) -> float:
                key = f"{prefix}{name}"
                # products written before a variable existed read it as not recorded
                return float(ds[key].values[k]) if key in ds else math.nan

            runs.append(
                ProtocolRun(
                    name=str(ds[label].values[k]),
                    sr=value("Sr"),
                    periods=int(value("periods")),
                    first_contact=value("first_contact_period"),
                    active_fraction=value("active_fraction_late"),
                    diffusivity=value("diffusivity_late"),
                    diffusivity_ratio=value("diffusivity_ratio"),
                    active_fraction_ratio=value("active_fraction_ratio"),
                    active_fraction_ratio_se=value("active_fraction_ratio_se"),
                    eta_double_prime=value("eta_double_prime_late"),
                    pre_shear_strain=float(ds["pre_shear_run_strain"].values[k])
                    if prefix
                    else math.nan,
                )
            )
        if prefix:
            out.pre_shear = runs
        else:
            out.inertia = runs
    out.inertia_st = _f(ds, "inertia_St")
    out.inertia_n = _f(ds, "inertia_N")
    out.pre_shear_strain = _f(ds, "pre_shear_strain")
    out.pre_shear_n = _f(ds, "pre_shear_N")
    out.pre_shear_format = str(ds.attrs.get("pre_shear_format", "")) if out.pre_shear else ""
    return out


def extract_run_length(ds: xr.Dataset) -> RunLengthResults:
    """The numbers of the run-length product (``sheared run-length``)."""
    out = RunLengthResults(
        fitted=bool(int(ds["law_fitted"])), note=str(ds.attrs.get("law_note", ""))
    )
    for name in (
        "exponent_sr",
        "exponent_sr_se",
        "exponent_gamma0",
        "exponent_gamma0_se",
        "log10_prefactor",
        "log10_prefactor_se",
        "t_factor",
        "periods_default",
        "periods_authors",
        "periods_for_paper_Sr_c",
        "periods_for_paper_Sr_c_log10_se",
        "control_periods",
        "control_msd_total",
    ):
        setattr(out, name.replace("Sr_c", "sr_c"), _f(ds, name))
    for name in (
        "control_runs",
        "control_contacts",
    ):
        value = _f(ds, name)
        setattr(out, name, int(value) if math.isfinite(value) else 0)
    for tag in ("default", "authors"):
        for suffix in ("", "_log10_se", "_low", "_high"):
            setattr(out, f"sr_c_{tag}{suffix}", _f(ds, f"Sr_c_{tag}{suffix}"))
    for name in ("n_used", "n_censored", "n_censored_inconsistent"):
        setattr(out, name, int(ds[name]))
    out.confidence = float(ds.attrs.get("confidence", math.nan))
    out.gamma0_ref = float(ds.attrs.get("gamma0_ref", math.nan))
    in_fit = ds["in_fit"].values.astype(bool)
    n = ds["N"].values.astype(int)
    out.n_fitted = tuple(sorted(set(n[in_fit].tolist())))
    out.compare = extract_compare_groups(ds)
    return out


def extract_compare_groups(ds: xr.Dataset) -> tuple[CompareGroupResults, ...]:
    """The comparison groups of the run-length product (dimension ``compare_group``)."""
    if "compare_group" not in ds.dims:
        return ()

    def count(value: float) -> int:
        return int(value) if math.isfinite(value) else 0

    out = []
    for k in range(ds.sizes["compare_group"]):
        g = ds.isel(compare_group=k)
        values = {
            name: _f(g, f"compare_{name}")
            for name in (
                "exponent_sr",
                "exponent_sr_se",
                "log10_prefactor",
                "log10_prefactor_se",
                "t_factor",
            )
        }
        for suffix in ("", "_log10_se", "_low", "_high"):
            values[f"sr_c_authors{suffix}"] = _f(g, f"compare_Sr_c_authors{suffix}")
        out.append(
            CompareGroupResults(
                label=str(g["compare_label"].values),
                source=str(g["compare_source"].values),
                phi=float(g["compare_phi"]),
                N=int(g["compare_N"]),
                fitted=bool(int(g["compare_law_fitted"])),
                note=str(g["compare_note"].values),
                n_used=count(_f(g, "compare_n_used")),
                n_censored=count(_f(g, "compare_n_censored")),
                control_runs=count(_f(g, "compare_control_runs")),
                control_contacts=count(_f(g, "compare_control_contacts")),
                control_periods=_f(g, "compare_control_periods"),
                control_msd_total=_f(g, "compare_control_msd_total"),
                **values,
            )
        )
    return tuple(out)


def note_text(note: Any) -> str:
    """A fit's note in words: the per-phi notes (stored as a JSON object keyed by phi) as
    ``phi 0.4: ...; phi 0.5: ...``; any other note as it is."""
    text = str(note)
    try:
        parsed = json.loads(text)
    except json.JSONDecodeError:
        return text
    if isinstance(parsed, dict):
        return "; ".join(f"phi {key}: {value}" for key, value in parsed.items())
    return text


def _f(ds: xr.Dataset, name: str) -> float:
    return float(ds[name]) if name in ds else math.nan


def extract_results(
    rheology: xr.Dataset,
    microstructure: xr.Dataset,
    hamaker: xr.Dataset,
    phase_diagram: xr.Dataset,
    budget: xr.Dataset,
    run_length: xr.Dataset | None = None,
    sr_grid: tuple[float, ...] = (),
    protocol_effects: xr.Dataset | None = None,
) -> Results:
    """The numbers of the claims from the workflow's products (``sheared fit``,
    ``sheared hamaker``, ``sheared phase-diagram``, ``sheared aggregate budget`` and, when
    given, ``sheared run-length`` and ``sheared protocol-effects``); ``sr_grid`` is the
    oscillatory sweep's Sr."""
    r = Results()
    r.sr_grid = tuple(float(x) for x in sr_grid)
    if run_length is not None:
        r.run_length = extract_run_length(run_length)
    if protocol_effects is not None:
        r.protocol_effects = extract_protocol_effects(protocol_effects)
    r.sr_c = _f(rheology, "Sr_c")
    r.sr_c_log10_se = _f(rheology, "Sr_c_log10_se")
    r.sr_c_used = _f(rheology, "Sr_c_used")
    r.sr_c_fitted = bool(int(rheology["Sr_c_fitted"]))
    for k, phi in enumerate(rheology["phi"].values):
        if int(rheology["alpha_fitted"].values[k]):
            r.alpha[float(phi)] = (
                float(rheology["alpha"].values[k]),
                float(rheology["alpha_se"].values[k]),
            )
    if "steady_phi" in rheology.dims:
        for k, phi in enumerate(rheology["steady_phi"].values):
            if int(rheology["ss_fitted"].values[k]):
                r.ss_slope[float(phi)] = (
                    float(rheology["ss_slope"].values[k]),
                    float(rheology["ss_slope_se"].values[k]),
                )
    for key in ("Sr_c_note", "alpha_notes", "ss_notes"):
        if key in rheology.attrs:
            r.notes[key] = note_text(rheology.attrs[key])

    if budget.sizes.get("case", 0):
        total = np.abs(budget["eta"].sel(contribution="total").values)
        share = np.abs(budget["eta"].sel(contribution="vdw").values) / total
        share_se = budget["eta_se"].sel(contribution="vdw").values / total
        k = int(np.argmax(share))
        r.vdw_share, r.vdw_share_se = float(share[k]), float(share_se[k])
        osc = budget["protocol"].values == "oscillatory"
        if osc.any():
            ctt = np.abs(budget["eta"].sel(contribution="ctt").values) / total
            ctt_se = budget["eta_se"].sel(contribution="ctt").values / total
            idx = np.flatnonzero(osc)
            k = int(idx[np.argmax(ctt[idx])])
            r.ctt_share_os, r.ctt_share_os_se = float(ctt[k]), float(ctt_se[k])
        r.budget_phi = float(np.unique(budget["phi"].values)[0])

    for prefix, attr in (("dnorm", "dnorm_slope"), ("beta", "beta")):
        if int(microstructure[f"{prefix}_fitted"]):
            setattr(r, attr, _f(microstructure, attr))
            setattr(r, f"{attr}_se", _f(microstructure, f"{attr}_se"))
        elif f"{prefix}_note" in microstructure.attrs:
            r.notes[f"{prefix}_note"] = str(microstructure.attrs[f"{prefix}_note"])
    if "contact_onset_period" in microstructure:
        for phi, sr, free, onset, periods in zip(
            microstructure["case_phi"].values,
            microstructure["Sr"].values,
            microstructure["contact_free_period"].values,
            microstructure["contact_onset_period"].values,
            microstructure["periods_run"].values,
            strict=True,
        ):
            r.contact_onset[(float(phi), float(sr))] = (float(free), float(onset), int(periods))
    if int(microstructure["pn_fitted"]):
        r.pn_exponent = _f(microstructure, "pn_exponent")
        r.pn_exponent_se = _f(microstructure, "pn_exponent_se")
    elif "pn_note" in microstructure.attrs:
        r.notes["pn_note"] = str(microstructure.attrs["pn_note"])
    r.pn_n_tail = int(microstructure["pn_n_tail"])

    if int(hamaker["hamaker_ok"]):
        r.hamaker = _f(hamaker, "hamaker_constant")
        r.hamaker_se = _f(hamaker, "hamaker_constant_se")
        r.onset_rate = _f(hamaker, "onset_rate")
        r.onset_rate_se = _f(hamaker, "onset_rate_se")
        r.tau_a = _f(hamaker, "tau_a")
    elif "onset_note" in hamaker.attrs:
        r.notes["onset_note"] = str(hamaker.attrs["onset_note"])
    r.experiment_synthetic = bool(int(hamaker["experiment_synthetic"]))
    r.gamma0_omega_c = _f(phase_diagram, "gamma0_omega_c_reference")
    r.gamma0_omega_c_se = _f(phase_diagram, "gamma0_omega_c_reference_se")
    r.gamma0_phi_c = _f(phase_diagram, "gamma0_phi_c_reference")
    r.window_volume = _f(phase_diagram, "window_volume")
    return r
