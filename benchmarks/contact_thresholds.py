"""How the contact threshold changes f_a, beta and P(n) (issue #13, experiment 4, definitions).

The authors' f_a threshold is not published; their gap records keep pairs with h < 0.2. This
re-analyses finished oscillatory runs that record ``closest_gap`` (every run since that
variable exists) with three definitions of "in contact": h < 0 (ours), h < h_inner (where the
lubrication resistance saturates, 0.001 a_1) and h < eps (the van der Waals regularisation,
sqrt(eps2) = 3.16e-3 a_1). Per run and threshold: the long-time active fraction <f_a^inf>
(``activity.active_fraction(definition="gap")``, MSER cut and batch-means error) and the
cluster sizes at the stroboscopic frames (``clusters(method="positions", gap_max=threshold)``).
Per threshold, over the runs: beta, the log-log slope of <f_a^inf> against the finite Sr, and
f_a / f_a^inf against the Sr = inf run; the same for the fraction active at the stroboscopic
frames only (``frame_sampled``: in a cluster at the frame, positions once per period as the
authors write them; our f_a counts any step of the period, the authors' gap records come 7.85
times per period, between the two); the P(n) exponent by discrete maximum likelihood on the
pooled cluster sizes (NaN with the reason where the tail is too short).

Usage: python benchmarks/contact_thresholds.py [--runs 'results/benchmarks/inertia_onset/*.nc']
  [--name contact_thresholds]
Writes results/benchmarks/<name>.json and <name>.pdf/png.
"""

from __future__ import annotations

import argparse
import glob
import math

import numpy as np
from _common import RESULTS, save_plot, write_result

from sheared.analysis import AnalysisError
from sheared.analysis.activity import active_fraction
from sheared.analysis.clusters import clusters
from sheared.analysis.fits import power_law_fit
from sheared.analysis.powerlaw import fit_discrete_power_law


def thresholds_of(ds) -> dict[str, float]:
    """The three thresholds (a_1) of the run's own parameters."""
    return {
        "h < 0": 0.0,
        "h < h_inner": float(ds.attrs["h_inner"]),
        "h < eps": math.sqrt(float(ds.attrs["eps2"])),
    }


def analyse_run(path: str) -> dict:
    import xarray as xr

    with xr.open_dataset(path) as ds:
        ds.load()
    if "closest_gap" not in ds:
        raise SystemExit(f"{path}: no closest_gap variable (written before it was recorded)")
    sr = float(ds.attrs["Sr"])
    row = {"path": path, "Sr": sr, "periods": int(ds.sizes["period"]), "thresholds": {}}
    for label, threshold in thresholds_of(ds).items():
        fa = active_fraction(ds, definition="gap", threshold=threshold)
        cl = clusters(ds, method="positions", gap_max=threshold)
        row["thresholds"][label] = {
            "threshold": threshold,
            "f_a_inf": float(fa["f_a_inf"]),
            "f_a_inf_se": float(fa["f_a_inf_se"]),
            "transient_periods": int(fa["transient_periods"]),
            "cluster_sizes": np.asarray(cl["size"].values, dtype=int).tolist(),
            "clustered_fraction_mean": float(cl["clustered_fraction"].mean()),
        }
    return row


#: the two samplings of "active": any step of the period (closest_gap, our f_a) and the
#: stroboscopic frame only (positions once per period, as the authors write them)
SAMPLINGS = {"period": "f_a_inf", "frame": "clustered_fraction_mean"}


def rate_dependence(runs: list[dict], label: str, key: str) -> dict:
    """<f_a> by Sr of one threshold and sampling ``key``: the values, their ratio to the Sr =
    inf run and beta, the log-log slope over the finite Sr (None below three positive)."""
    control = next((r for r in runs if math.isinf(r["Sr"])), None)
    finite = sorted((r for r in runs if math.isfinite(r["Sr"])), key=lambda r: r["Sr"])
    entry: dict = {"values": {f"{r['Sr']:g}": r["thresholds"][label][key] for r in runs}}
    if control is not None:
        f_inf = control["thresholds"][label][key]
        entry["over_control"] = {
            f"{r['Sr']:g}": (r["thresholds"][label][key] / f_inf if f_inf > 0 else None)
            for r in finite
        }
    sr = np.array([r["Sr"] for r in finite])
    fa = np.array([r["thresholds"][label][key] for r in finite])
    positive = fa > 0
    if positive.sum() >= 3:
        fit = power_law_fit(sr[positive], fa[positive], name=f"f_a ({label}, {key})")
        entry["beta"] = float(fit["exponent"])
        entry["beta_se"] = float(fit["exponent_se"])
        entry["beta_n_points"] = int(fit["n_points"])
    else:
        entry["beta"] = None
        entry["beta_note"] = f"{int(positive.sum())} finite-Sr runs with f_a > 0; need 3"
    return entry


def summarise(runs: list[dict]) -> dict:
    labels = list(runs[0]["thresholds"])
    out = {}
    for label in labels:
        entry: dict = {"threshold": runs[0]["thresholds"][label]["threshold"]}
        by_period = rate_dependence(runs, label, SAMPLINGS["period"])
        entry["f_a_inf"] = by_period.pop("values")
        if "over_control" in by_period:
            entry["f_a_over_f_a_control"] = by_period.pop("over_control")
        entry.update(by_period)
        # active at the stroboscopic frame only: in a cluster (a neighbour within the threshold)
        entry["frame_sampled"] = rate_dependence(runs, label, SAMPLINGS["frame"])
        sizes = np.concatenate(
            [np.asarray(r["thresholds"][label]["cluster_sizes"], dtype=int) for r in runs]
        )
        entry["n_clusters"] = int(sizes.size)
        try:
            pn = fit_discrete_power_law(sizes)
            entry["pn_exponent"] = float(pn["exponent"])
            entry["pn_exponent_se"] = float(pn["exponent_se"])
        except AnalysisError as err:
            entry["pn_exponent"] = None
            entry["pn_note"] = str(err)
        out[label] = entry
    return out


def plot(runs: list[dict], summary: dict, name: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.2, 3.8), constrained_layout=True)
    finite = sorted((r for r in runs if math.isfinite(r["Sr"])), key=lambda r: r["Sr"])
    control = next((r for r in runs if math.isinf(r["Sr"])), None)
    for k, label in enumerate(summary):
        sr = [r["Sr"] for r in finite]
        fa = [r["thresholds"][label]["f_a_inf"] for r in finite]
        err = [r["thresholds"][label]["f_a_inf_se"] for r in finite]
        line = ax.errorbar(sr, fa, yerr=err, fmt="o-", label=label)
        if control is not None:
            ax.axhline(
                control["thresholds"][label]["f_a_inf"],
                ls=":",
                color=line[0].get_color(),
                label=f"{label}, Sr = inf" if k == 0 else None,
            )
    ax.set_xscale("log")
    ax.set_xlabel("Sr")
    ax.set_ylabel(r"$\langle f_a^\infty \rangle$")
    ax.legend(fontsize=7)
    ax.set_title("active fraction by contact threshold (dotted: Sr = inf)", fontsize=9)
    save_plot(fig, name)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--runs",
        nargs="+",
        default=[str(RESULTS / "inertia_onset" / "*.nc")],
        help="run files or glob patterns (oscillatory runs with closest_gap)",
    )
    parser.add_argument("--name", default="contact_thresholds")
    args = parser.parse_args()
    paths = sorted({p for pattern in args.runs for p in glob.glob(pattern)})
    if not paths:
        raise SystemExit(f"no run file matches {args.runs}")
    runs = [analyse_run(p) for p in paths]
    summary = summarise(runs)
    for label, entry in summary.items():
        print(label, {k: v for k, v in entry.items() if k != "f_a_inf"}, flush=True)
    # the pooled sizes went into the fits; the result keeps their number
    for r in runs:
        for v in r["thresholds"].values():
            v["n_clusters"] = len(v.pop("cluster_sizes"))
    write_result(
        args.name,
        {"description": __doc__.splitlines()[0], "runs": runs, "by_threshold": summary},
    )
    plot(runs, summary, args.name)


if __name__ == "__main__":
    main()
