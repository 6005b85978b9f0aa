"""What sets Sr_c: the onset-period law and the critical Sr it implies for a run of M periods.

In the overdamped model an attractive suspension sheared below the collision threshold makes
its first attraction-driven contact after ``M_on`` periods. The law fitted here is

    log10 M_on = log10 c + p log10 Sr - q log10(gamma0 / gamma0_ref)

(least squares in log10; ``q`` only when the onsets span more than one gamma0, else it is not
fitted and the law holds at the onsets' single gamma0). The pair picture predicts p = 1 and
q = 1 (onset at equal accumulated strain gamma_tot = 4 gamma0 M); q = 0 would be onset at equal
periods. A run of M periods sees attraction-driven contacts for Sr below

    Sr_c(M) = (M gamma0^q / (c gamma0_ref^q))^(1/p),

whose log10 standard error follows from the fit's covariance (delta method). Intervals are in
log10: ``log10 Sr_c +- t(0.975, dof) se``, printed as ``Sr_c [low, high]`` (a factor
10^(t se) either way); the claims table uses the same interval.

Censored runs (no contact by their cap) are lower bounds. They are *excluded from the fit* (an
ordinary least-squares fit cannot take them, and a few bounds do not justify a censored
likelihood), and each is checked against the fitted law: a censored run whose cap lies above
the law's prediction of its onset (by more than the interval) contradicts the law; the product
counts those (``n_censored_inconsistent``) and the claims table reports them.

Comparison runs (another N, packing, phi or source: committed benchmark copies) are not in
the fitted law. They are split into *groups*, one per source file and, within a file, one per
(phi, N) (:func:`compare_groups`), and each group gets its own law, its own Sr_c at the authors'
run length with its log10 interval (its own Student quantile) and its own control summary,
along the product's dimension ``compare_group``.

Units: periods (M, onsets) are counts; gamma0 and Sr are dimensionless (oscillatory
convention, docs/parameters.md); gamma_tot = 4 gamma0 M.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr
from scipy import stats

from sheared.analysis._common import AnalysisError, coordinate, finish, variable
from sheared.analysis._products import scalar

#: amplitude the law is quoted at (the default sweep's and the authors' gamma0)
GAMMA0_REF = 0.05
#: the default config's run length and the authors' (issue 13: ~4,800-5,700 periods)
DEFAULT_PERIODS = 80
AUTHORS_PERIODS = 5000
#: the paper's critical Sr
PAPER_SR_C = 100.0
#: confidence of the intervals (two-sided)
CONFIDENCE = 0.95


@dataclass(frozen=True)
class Onset:
    """One onset run: its first attraction-driven contact period, or censored at ``cap``."""

    sr: float
    gamma0: float
    onset: float  # NaN when censored
    cap: int
    censored: bool
    N: int = 0
    phi: float = math.nan


@dataclass(frozen=True)
class OnsetLaw:
    """The fitted law (see module docstring). ``coef`` = (log10 c, p[, q]); ``cov`` its
    covariance (log10 units); ``dof`` residual degrees of freedom."""

    coef: np.ndarray
    cov: np.ndarray
    dof: int
    rss: float
    n_used: int
    gamma0_ref: float
    fits_gamma0: bool
    gamma0_single: float

    @property
    def log10_c(self) -> float:
        return float(self.coef[0])

    @property
    def p(self) -> float:
        return float(self.coef[1])

    @property
    def q(self) -> float:
        return float(self.coef[2]) if self.fits_gamma0 else math.nan

    def se(self, k: int) -> float:
        return float(math.sqrt(self.cov[k, k]))

    @property
    def t_factor(self) -> float:
        """Student t quantile of the two-sided interval at the fit's dof."""
        if self.dof < 1:
            return math.nan
        return float(stats.t.ppf(0.5 + CONFIDENCE / 2, self.dof))

    def _g(self, gamma0: float) -> float:
        if not self.fits_gamma0:
            if not math.isclose(gamma0, self.gamma0_single, rel_tol=1e-9):
                raise AnalysisError(
                    f"onset law: fitted at the single gamma0 = {self.gamma0_single:g}; it does "
                    f"not predict gamma0 = {gamma0:g} (no amplitude test in the data)"
                )
            return 0.0
        return math.log10(gamma0 / self.gamma0_ref)

    def log10_onset(self, sr: float, gamma0: float) -> tuple[float, float]:
        """(log10 predicted onset period, its standard error) at ``sr``, ``gamma0``."""
        x = np.array([1.0, math.log10(sr)] + ([-self._g(gamma0)] if self.fits_gamma0 else []))
        self._g(gamma0)
        return float(x @ self.coef), float(math.sqrt(x @ self.cov @ x))

    def log10_sr_c(self, periods: float, gamma0: float) -> tuple[float, float]:
        """(log10 Sr_c, its standard error) for a run of ``periods`` periods at ``gamma0``: the
        Sr whose predicted onset is ``periods``."""
        if not periods > 0:
            raise AnalysisError(f"Sr_c(M): run length must be > 0 periods, got {periods!r}")
        g = self._g(gamma0)
        b0, p = self.coef[0], self.coef[1]
        if p <= 0:
            raise AnalysisError(
                f"onset law: exponent p = {p:.3g} <= 0; the onset does not grow with Sr, so "
                "no Sr_c(M) follows"
            )
        q = self.coef[2] if self.fits_gamma0 else 0.0
        value = (math.log10(periods) - b0 + q * g) / p
        # d value / d (b0, p, q)
        grad = [-1.0 / p, -value / p] + ([g / p] if self.fits_gamma0 else [])
        grad = np.array(grad)
        return float(value), float(math.sqrt(grad @ self.cov @ grad))


def fit_onset_law(
    onsets: Sequence[Onset], *, gamma0_ref: float = GAMMA0_REF, fit_gamma0: bool | None = None
) -> OnsetLaw:
    """Least-squares fit of the onset law to the uncensored onsets (module docstring).

    ``fit_gamma0`` (default: when the onsets span more than one gamma0) adds the exponent q.
    Raises :class:`AnalysisError` when too few uncensored onsets (need parameters + 1), a
    non-positive value, or no spread in Sr remain.
    """
    for o in onsets:
        if not (o.sr > 0 and math.isfinite(o.sr)) or not o.gamma0 > 0:
            raise AnalysisError(
                f"onset law: Sr and gamma0 must be finite and > 0, got Sr = {o.sr!r}, "
                f"gamma0 = {o.gamma0!r} (controls at Sr = inf are not onsets)"
            )
        if not o.censored and not (math.isfinite(o.onset) and o.onset > 0):
            raise AnalysisError(f"onset law: onset period must be > 0, got {o.onset!r}")
        if o.censored and not o.cap > 0:
            raise AnalysisError(f"onset law: censored run needs a cap > 0, got {o.cap!r}")
    used = [o for o in onsets if not o.censored]
    gammas = sorted({o.gamma0 for o in used})
    if fit_gamma0 is None:
        fit_gamma0 = len(gammas) > 1
    if fit_gamma0 and len(gammas) < 2:
        raise AnalysisError("onset law: fitting the gamma0 exponent needs two gamma0 values")
    n_par = 3 if fit_gamma0 else 2
    if len(used) < n_par + 1:
        raise AnalysisError(
            f"onset law: needs at least {n_par + 1} uncensored onsets for {n_par} parameters "
            f"and an error estimate, got {len(used)} ({len(onsets) - len(used)} censored)"
        )
    if len(gammas) > 1 and not fit_gamma0:
        raise AnalysisError(
            f"onset law: onsets at several gamma0 {gammas} but the gamma0 exponent is not fitted"
        )
    u = np.log10([o.sr for o in used])
    if np.ptp(u) == 0:
        raise AnalysisError("onset law: all onsets at one Sr; no exponent to fit")
    columns = [np.ones_like(u), u]
    if fit_gamma0:
        columns.append(-np.log10(np.array([o.gamma0 for o in used]) / gamma0_ref))
    design = np.column_stack(columns)
    v = np.log10([o.onset for o in used])
    coef, *_ = np.linalg.lstsq(design, v, rcond=None)
    resid = v - design @ coef
    rss = float(resid @ resid)
    dof = len(used) - n_par
    cov = rss / dof * np.linalg.inv(design.T @ design)
    return OnsetLaw(
        coef=coef,
        cov=cov,
        dof=dof,
        rss=rss,
        n_used=len(used),
        gamma0_ref=gamma0_ref,
        fits_gamma0=bool(fit_gamma0),
        gamma0_single=gammas[0],
    )


def censored_consistency(law: OnsetLaw, onsets: Iterable[Onset]) -> list[bool]:
    """For each censored onset: True if its cap does not contradict the law, i.e. log10 cap
    <= predicted log10 onset + t se (the run stopped before the law says it had to contact)."""
    out = []
    for o in onsets:
        if not o.censored:
            continue
        mean, se = law.log10_onset(o.sr, o.gamma0)
        out.append(math.log10(o.cap) <= mean + law.t_factor * se)
    return out


def onsets_from_records(records: Iterable[Mapping[str, Any]]) -> list[Onset]:
    """Onsets from the run records of a run_length JSON (``runs``), Sr = inf controls left
    out. Raises :class:`AnalysisError` naming the missing key."""
    out = []
    for i, r in enumerate(records):
        try:
            sr = float(r["Sr"])
            if math.isinf(sr):
                continue
            onset = r["onset_period"]
            out.append(
                Onset(
                    sr=sr,
                    gamma0=float(r["gamma0"]),
                    onset=math.nan if onset is None else float(onset),
                    cap=int(r["max_periods"]),
                    censored=bool(r["censored"]),
                    N=int(r.get("N", 0)),
                    phi=float(r.get("phi", math.nan)),
                )
            )
        except KeyError as err:
            raise AnalysisError(f"run record {i}: missing key {err}") from err
    return out


def control_summary(records: Iterable[Mapping[str, Any]]) -> dict[str, float]:
    """The Sr = inf controls of ``records``: how many, how many made a contact (a spurious,
    numerical one: no attraction), their longest run (periods) and their largest MSD over the
    whole run (a_1^2; the creep bound). NaN where there is no control."""
    controls = [r for r in records if math.isinf(float(r.get("Sr", 0.0)))]
    msd = [float(r["msd_total"]) for r in controls if r.get("msd_total") is not None]
    return {
        "n": float(len(controls)),
        "contacts": float(sum(r.get("onset_period") is not None for r in controls)),
        # a record without periods_simulated ran to its cap (or is a hand-made one)
        "periods": float(
            max(int(r.get("periods_simulated", r.get("max_periods", 0))) for r in controls)
        )
        if controls
        else math.nan,
        "msd_total": max(msd) if msd else math.nan,
    }


def load_onset_records(path: str | Path) -> list[dict[str, Any]]:
    """The ``runs`` of a run_length JSON (benchmarks/run_length.py, ``sheared onset-ladder``)."""
    try:
        data = json.loads(Path(path).read_text())
    except (OSError, json.JSONDecodeError) as err:
        raise AnalysisError(f"{path}: cannot read onset runs ({err})") from err
    if not isinstance(data, dict) or not isinstance(data.get("runs"), list):
        raise AnalysisError(f"{path}: expected a JSON object with a list 'runs'")
    return data["runs"]


@dataclass(frozen=True)
class CompareGroup:
    """The comparison records of one source file and one (phi, N, packing): fitted apart.
    ``seed_file`` is the records' authors' seed file ("" for a random packing, None when the
    records do not say); ``records`` includes the group's Sr = inf controls."""

    source: str
    phi: float
    N: int
    seed_file: str | None
    records: tuple[Mapping[str, Any], ...]

    @property
    def packing(self) -> str:
        if self.seed_file is None:
            return ""
        return "authors' seed" if self.seed_file else "random packing"

    @property
    def label(self) -> str:
        """``phi = 0.50, N = 500, authors' seed`` (what the figure's legend says)."""
        parts = [
            "phi = ?" if math.isnan(self.phi) else f"phi = {self.phi:.2f}",
            f"N = {self.N}" if self.N else "N = ?",
        ]
        return ", ".join(parts + ([self.packing] if self.packing else []))


def _group_key(record: Mapping[str, Any]) -> tuple[Any, int, str | None]:
    phi = float(record.get("phi", math.nan))
    seed_file = record.get("seed_file")
    return (
        None if math.isnan(phi) else round(phi, 6),
        int(record.get("N", 0)),
        None if seed_file is None else str(seed_file),
    )


def compare_groups(
    compare: Sequence[Mapping[str, Any]] | Mapping[str, Sequence[Mapping[str, Any]]],
) -> list[CompareGroup]:
    """The comparison records split into groups: one per source file (``compare`` as a
    mapping source -> records; a plain sequence of records is one source, "") and, within a
    source, one per (phi, N, packing) in the order they first appear. Sr = inf controls join
    the group of their (phi, N, packing); an unknown phi is NaN, an unknown N 0. Groups with
    the same label get their source's file name appended (``source`` keeps it whole)."""
    sources = compare.items() if isinstance(compare, Mapping) else [("", compare)]
    groups: list[CompareGroup] = []
    for source, records in sources:
        split: dict[tuple[Any, int, str | None], list[Mapping[str, Any]]] = {}
        for record in records:
            split.setdefault(_group_key(record), []).append(record)
        for (phi, n, seed_file), recs in split.items():
            groups.append(
                CompareGroup(
                    source=str(source),
                    phi=math.nan if phi is None else float(phi),
                    N=n,
                    seed_file=seed_file,
                    records=tuple(recs),
                )
            )
    return groups


def group_labels(groups: Sequence[CompareGroup]) -> list[str]:
    """One label per group, unique: a label two groups share gets the file name added."""
    labels = [g.label for g in groups]
    return [
        f"{label} ({Path(g.source).name})" if labels.count(label) > 1 and g.source else label
        for label, g in zip(labels, groups, strict=True)
    ]


def _group_fit(
    group: CompareGroup, *, gamma0_ref: float, authors_periods: int, m: np.ndarray
) -> dict[str, Any]:
    """The law of one comparison group, its Sr_c at the authors' run length and over ``m``,
    and its control summary; NaN with a note where the law cannot be fitted or inverted."""
    onsets = onsets_from_records(group.records)
    out: dict[str, Any] = {
        "onsets": onsets,
        "note": "",
        "law": None,
        "sr_c": (math.nan, math.nan),
        "curve": np.full(len(m), np.nan),
        "consistent": [],
        "control": control_summary(group.records),
    }
    if not onsets:
        out["note"] = "no onset run with a finite Sr (controls only)"
        return out
    try:
        law = fit_onset_law(onsets, gamma0_ref=gamma0_ref)
    except AnalysisError as err:
        out["note"] = str(err)
        return out
    out["law"] = law
    out["consistent"] = censored_consistency(law, onsets)
    g_at = gamma0_ref if law.fits_gamma0 else law.gamma0_single
    out["gamma0"] = g_at
    try:
        out["sr_c"] = law.log10_sr_c(authors_periods, g_at)
        out["curve"] = 10 ** np.array([law.log10_sr_c(x, g_at)[0] for x in m])
    except AnalysisError as err:
        out["note"] = str(err)
    return out


def run_length_product(
    records: Sequence[Mapping[str, Any]],
    *,
    compare: Sequence[Mapping[str, Any]] | Mapping[str, Sequence[Mapping[str, Any]]] = (),
    gamma0_ref: float = GAMMA0_REF,
    default_periods: int = DEFAULT_PERIODS,
    authors_periods: int = AUTHORS_PERIODS,
    run_lengths: Sequence[float] | None = None,
    source: str = "",
) -> xr.Dataset:
    """The run-length product: measured onsets, the fitted law and Sr_c against M and gamma_tot.

    Variables: per ``run`` the measured ``Sr``, ``gamma0``, ``N``, ``phi``, ``onset_period``
    (NaN if censored), ``cap_periods``, ``censored``, ``gamma_tot_onset``; scalars of the law
    (``log10_prefactor``, ``exponent_sr``, ``exponent_gamma0`` with ``_se``, ``dof``, ``rss``);
    over ``run_length`` (periods) with coordinate ``gamma_tot`` (= 4 gamma0_ref M):
    ``Sr_c``, ``Sr_c_log10``, ``Sr_c_log10_se``, ``Sr_c_low``/``Sr_c_high`` (the log10
    interval); and ``Sr_c_default``/``Sr_c_authors`` with the same fields at the default and
    the authors' run lengths. ``compare`` records (another N, phi, packing or source; a
    mapping source file -> records, or one sequence of records) are listed on ``run`` with
    ``in_fit`` = 0 and ``run_group`` their group (:func:`compare_groups`; -1 for the fitted
    runs), and each group is fitted on its own: over ``compare_group`` (coordinates
    ``compare_phi``, ``compare_N``, ``compare_label``, ``compare_source``) the law
    (``compare_exponent_sr``, ``compare_log10_prefactor``, ... with ``_se``), ``Sr_c`` at the
    authors' run length with its log10 interval (``compare_Sr_c_authors``, ``_log10_se``,
    ``_low``, ``_high``; the group's own ``compare_t_factor``), ``compare_Sr_c`` over
    ``run_length``, and the group's control summary (``compare_control_*``). A group whose
    law cannot be fitted has NaN there, ``compare_law_fitted`` = 0 and its ``compare_note``.
    """
    fitted = onsets_from_records(records)
    if not fitted:
        raise AnalysisError(f"{source or 'run-length product'}: no onset run with a finite Sr")
    # a law the onsets cannot support does not stop the workflow: NaN with a note
    # (sheared.analysis._products), and the claims table says it cannot be tested
    law_note = ""
    try:
        law = fit_onset_law(fitted, gamma0_ref=gamma0_ref)
    except AnalysisError as err:
        law_note = str(err)
        law = _nan_law(gamma0_ref)
    consistent = censored_consistency(law, fitted) if not law_note else []
    gamma0_at = gamma0_ref if law.fits_gamma0 else law.gamma0_single
    m = np.asarray(
        run_lengths if run_lengths is not None else np.geomspace(10, 1e5, 41), dtype=float
    )
    groups = compare_groups(compare)
    group_fits = [
        _group_fit(g, gamma0_ref=gamma0_ref, authors_periods=authors_periods, m=m) for g in groups
    ]
    others = [o for fit in group_fits for o in fit["onsets"]]
    run_group = [-1] * len(fitted) + [k for k, fit in enumerate(group_fits) for _ in fit["onsets"]]
    onsets = fitted + others
    t = law.t_factor
    logs = np.array([law.log10_sr_c(x, gamma0_at) for x in m])
    n = len(onsets)
    ds = xr.Dataset(
        {
            "in_fit": variable(
                np.array([1] * len(fitted) + [0] * len(others), dtype=np.int8),
                "run",
                units="1",
                long_name="1 if the run is in the fitted law, 0 if a comparison run",
            ),
            "run_group": variable(
                np.array(run_group, dtype=np.int32),
                "run",
                units="1",
                long_name="comparison group of the run (index on compare_group; -1: fitted)",
            ),
            "Sr": variable([o.sr for o in onsets], "run", units="1", long_name="Sr of the run"),
            "gamma0": variable(
                [o.gamma0 for o in onsets], "run", units="1", long_name="strain amplitude"
            ),
            "N": variable([o.N for o in onsets], "run", units="1", long_name="particles"),
            "phi": variable([o.phi for o in onsets], "run", units="1", long_name="volume fraction"),
            "onset_period": variable(
                [o.onset for o in onsets],
                "run",
                units="1",
                long_name="first attraction-driven contact period (NaN: censored)",
            ),
            "cap_periods": variable(
                [o.cap for o in onsets], "run", units="1", long_name="run-length cap (periods)"
            ),
            "censored": variable(
                np.array([o.censored for o in onsets], dtype=np.int8),
                "run",
                units="1",
                long_name="1 if no contact by the cap (onset > cap)",
            ),
            "gamma_tot_onset": variable(
                [4 * o.gamma0 * o.onset for o in onsets],
                "run",
                units="1",
                long_name="accumulated strain 4 gamma0 M_on at the onset",
            ),
            "log10_prefactor": scalar(
                law.log10_c, "1", "log10 c of M_on = c Sr^p (gamma0/gamma0_ref)^-q"
            ),
            "log10_prefactor_se": scalar(law.se(0), "1", "standard error of log10 c"),
            "exponent_sr": scalar(law.p, "1", "exponent p of Sr in the onset law"),
            "exponent_sr_se": scalar(law.se(1), "1", "standard error of p"),
            "exponent_gamma0": scalar(
                law.q, "1", "exponent q of 1/gamma0 in the onset law (NaN: not fitted)"
            ),
            "exponent_gamma0_se": scalar(
                law.se(2) if law.fits_gamma0 else math.nan, "1", "standard error of q"
            ),
            "law_fitted": variable(
                np.int8(not law_note), (), units="1", long_name="1 if the onset law could be fitted"
            ),
            "dof": scalar(law.dof, "1", "residual degrees of freedom of the fit"),
            "rss": scalar(law.rss, "1", "residual sum of squares (log10 units)"),
            "t_factor": scalar(t, "1", f"Student t quantile of the {CONFIDENCE:.0%} interval"),
            "n_used": scalar(law.n_used, "1", "uncensored onsets in the fit"),
            "n_censored": scalar(
                len(fitted) - law.n_used, "1", "censored runs (excluded from the fit)"
            ),
            "n_censored_inconsistent": scalar(
                len(consistent) - sum(consistent),
                "1",
                "censored runs whose cap exceeds the law's upper onset bound",
            ),
        },
        coords={
            "run": coordinate(np.arange(n), "run", units="1", long_name="onset run index"),
            "run_length": coordinate(
                m, "run_length", units="1", long_name="run length M (periods)"
            ),
            "gamma_tot": (
                "run_length",
                4 * gamma0_at * m,
                {"units": "1", "long_name": "accumulated strain 4 gamma0 M of the run"},
            ),
        },
    )
    fields = {
        "Sr_c": (10 ** logs[:, 0], "critical Sr of a run of M periods"),
        "Sr_c_log10": (logs[:, 0], "log10 Sr_c"),
        "Sr_c_log10_se": (logs[:, 1], "standard error of log10 Sr_c"),
        "Sr_c_low": (
            10 ** (logs[:, 0] - t * logs[:, 1]),
            f"lower end of the {CONFIDENCE:.0%} log10 interval of Sr_c",
        ),
        "Sr_c_high": (
            10 ** (logs[:, 0] + t * logs[:, 1]),
            f"upper end of the {CONFIDENCE:.0%} log10 interval of Sr_c",
        ),
    }
    for name, (values, long_name) in fields.items():
        ds[name] = variable(values, "run_length", units="1", long_name=long_name)
    for tag, periods in (("default", default_periods), ("authors", authors_periods)):
        value, se = law.log10_sr_c(periods, gamma0_at)
        ds[f"Sr_c_{tag}"] = scalar(10**value, "1", f"Sr_c at the {tag} run length")
        ds[f"Sr_c_{tag}_log10_se"] = scalar(se, "1", f"standard error of log10 Sr_c ({tag})")
        ds[f"Sr_c_{tag}_low"] = scalar(
            10 ** (value - t * se), "1", f"lower end of the log10 interval ({tag})"
        )
        ds[f"Sr_c_{tag}_high"] = scalar(
            10 ** (value + t * se), "1", f"upper end of the log10 interval ({tag})"
        )
        ds[f"periods_{tag}"] = scalar(periods, "1", f"{tag} run length (periods)")
    summary = control_summary(records)
    ds["control_runs"] = scalar(summary["n"], "1", "Sr = inf runs")
    ds["control_contacts"] = scalar(
        summary["contacts"], "1", "Sr = inf runs with a (spurious) contact"
    )
    ds["control_periods"] = scalar(summary["periods"], "1", "longest Sr = inf run, periods")
    ds["control_msd_total"] = scalar(
        summary["msd_total"],
        "a_1^2",
        "largest mean-square displacement over a whole Sr = inf run: the creep",
    )
    ds = ds.merge(_compare_variables(groups, group_fits, m))
    # the onset-period law's prediction at the paper's Sr_c (how long a run must be)
    if not law_note:
        m_paper, m_paper_se = law.log10_onset(PAPER_SR_C, gamma0_at)
    else:
        m_paper, m_paper_se = math.nan, math.nan
    ds["periods_for_paper_Sr_c"] = scalar(
        10**m_paper, "1", "predicted onset period at the paper's Sr_c (run length it needs)"
    )
    ds["periods_for_paper_Sr_c_log10_se"] = scalar(
        m_paper_se, "1", "standard error of log10 periods_for_paper_Sr_c"
    )
    return finish(
        ds,
        title="run-length analysis: onset-period law and Sr_c against run length",
        gamma0_ref=gamma0_at,
        confidence=CONFIDENCE,
        paper_Sr_c=PAPER_SR_C,
        censored_rule="censored runs (no contact by the cap) are lower bounds, excluded from "
        "the least-squares fit and checked against the law's upper onset bound",
        law="log10 M_on = log10 c + p log10 Sr - q log10(gamma0/gamma0_ref)",
        source_file=source or None,
        law_note=law_note or None,
    )


def _compare_variables(
    groups: Sequence[CompareGroup], fits: Sequence[Mapping[str, Any]], m: np.ndarray
) -> xr.Dataset:
    """The per-group variables of the comparison runs along ``compare_group``."""
    nan = math.nan
    dim = "compare_group"

    def law_value(fit: Mapping[str, Any], get: Any) -> float:
        law = fit["law"]
        return nan if law is None else float(get(law))

    laws = {
        "exponent_sr": (lambda law: law.p, "exponent p of Sr in the group's onset law"),
        "exponent_sr_se": (lambda law: law.se(1), "standard error of the group's p"),
        "log10_prefactor": (lambda law: law.log10_c, "log10 c of the group's onset law"),
        "log10_prefactor_se": (lambda law: law.se(0), "standard error of the group's log10 c"),
        "exponent_gamma0": (lambda law: law.q, "exponent q of 1/gamma0 (NaN: not fitted)"),
        "exponent_gamma0_se": (
            lambda law: law.se(2) if law.fits_gamma0 else nan,
            "standard error of the group's q",
        ),
        "dof": (lambda law: law.dof, "residual degrees of freedom of the group's fit"),
        "t_factor": (
            lambda law: law.t_factor,
            f"Student t quantile of the group's {CONFIDENCE:.0%} interval",
        ),
        "n_used": (lambda law: law.n_used, "uncensored onsets in the group's fit"),
    }
    data: dict[str, xr.DataArray] = {}
    for name, (get, long_name) in laws.items():
        data[f"compare_{name}"] = variable(
            np.array([law_value(f, get) for f in fits], dtype=float),
            dim,
            units="1",
            long_name=long_name,
        )
    data["compare_law_fitted"] = variable(
        np.array([f["law"] is not None and not f["note"] for f in fits], dtype=np.int8),
        dim,
        units="1",
        long_name="1 if the group's onset law could be fitted and inverted",
    )
    data["compare_n_censored"] = variable(
        np.array([sum(o.censored for o in f["onsets"]) for f in fits], dtype=float),
        dim,
        units="1",
        long_name="censored runs of the group (excluded from its fit)",
    )
    data["compare_n_censored_inconsistent"] = variable(
        np.array([len(f["consistent"]) - sum(f["consistent"]) for f in fits], dtype=float),
        dim,
        units="1",
        long_name="censored runs of the group whose cap exceeds its law's upper onset bound",
    )
    value = np.array([f["sr_c"][0] for f in fits], dtype=float)
    se = np.array([f["sr_c"][1] for f in fits], dtype=float)
    t = data["compare_t_factor"].values
    for name, values, long_name in (
        ("Sr_c_authors", 10**value, "Sr_c at the authors' run length from the group's law"),
        ("Sr_c_authors_log10_se", se, "standard error of log10 compare_Sr_c_authors"),
        (
            "Sr_c_authors_low",
            10 ** (value - t * se),
            f"lower end of the group's {CONFIDENCE:.0%} log10 interval (its own t)",
        ),
        (
            "Sr_c_authors_high",
            10 ** (value + t * se),
            f"upper end of the group's {CONFIDENCE:.0%} log10 interval (its own t)",
        ),
        (
            "gamma0",
            np.array([f.get("gamma0", nan) for f in fits], dtype=float),
            "strain amplitude the group's Sr_c is quoted at",
        ),
    ):
        data[f"compare_{name}"] = variable(values, dim, units="1", long_name=long_name)
    data["compare_Sr_c"] = variable(
        np.array([f["curve"] for f in fits], dtype=float).reshape(len(fits), len(m)),
        (dim, "run_length"),
        units="1",
        long_name="critical Sr of a run of M periods from the group's law",
    )
    controls = {
        "runs": ("n", "1", "Sr = inf runs of the group"),
        "contacts": ("contacts", "1", "Sr = inf runs of the group with a (spurious) contact"),
        "periods": ("periods", "1", "longest Sr = inf run of the group, periods"),
        "msd_total": (
            "msd_total",
            "a_1^2",
            "largest mean-square displacement over a whole Sr = inf run of the group: the creep",
        ),
    }
    for name, (key, units, long_name) in controls.items():
        data[f"compare_control_{name}"] = variable(
            np.array([f["control"][key] for f in fits], dtype=float),
            dim,
            units=units,
            long_name=long_name,
        )
    data["compare_note"] = variable(
        np.array([str(f["note"]) for f in fits], dtype=str),
        dim,
        units="1",
        long_name="why the group's law is NaN (empty: fitted)",
    )
    coords = {
        dim: coordinate(np.arange(len(groups)), dim, units="1", long_name="comparison group"),
        "compare_phi": (
            dim,
            np.array([g.phi for g in groups], dtype=float),
            {"units": "1", "long_name": "volume fraction of the group (NaN: not recorded)"},
        ),
        "compare_N": (
            dim,
            np.array([g.N for g in groups], dtype=np.int64),
            {"units": "1", "long_name": "particles of the group (0: not recorded)"},
        ),
        "compare_label": (
            dim,
            np.array(group_labels(groups), dtype=str),
            {"units": "1", "long_name": "the group: phi, N and packing"},
        ),
        "compare_source": (
            dim,
            np.array([Path(g.source).name for g in groups], dtype=str),
            {"units": "1", "long_name": "file name of the group's records"},
        ),
    }
    return xr.Dataset(data, coords=coords)


def _nan_law(gamma0_ref: float) -> OnsetLaw:
    """A law of NaNs, for a product whose onsets cannot be fitted."""
    return OnsetLaw(
        coef=np.full(3, np.nan),
        cov=np.full((3, 3), np.nan),
        dof=0,
        rss=math.nan,
        n_used=0,
        gamma0_ref=gamma0_ref,
        fits_gamma0=True,
        gamma0_single=gamma0_ref,
    )
