"""Attraction-onset runs: simulate an oscillatory run until its first contact, and no longer.

The run-length question (issue 13) needs the period of the first attraction-driven contact at
several Sr, gamma0 and packings. A run that has made its contact has answered; running it on to
a fixed length costs CPU and adds nothing. :func:`run_until_contact` therefore runs
:func:`sheared.simulation.simulate` with a stop condition (its ``stop_when`` hook), asked at
every period end with the per-period active flags, which stops the run ``extra_periods``
after the onset (:func:`sheared.analysis.activity.contact_onset`: the first contact after a
contact-free period) and leaves its checkpoint to read. A run with no onset by
``max_periods`` is *censored*: all it says is onset > max_periods.

Stopping does not change the trajectory: the run config, including its length
``max_periods``, is the one a plain run of that length would have. (Until 2026-12-22 the run
went in chunks of a few periods through its checkpoint; with period skipping a chunk passed in
seconds while its checkpoint, sized for the whole run, took more: 1.2 GB per chunk at
36,000 periods.)

Units: periods are counted from 1; MSDs are in a_1^2; CPU seconds are process time.
"""

from __future__ import annotations

import math
import os
import tempfile
import time
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from sheared.config import ConfigError

#: the creep-free ("trapezoidal") numerics: one symmetric step per sample, 200 per period at
#: gamma0 = 0.05 (0.157% strain per step). At 50 the first contacts at phi = 0.50 came 40-45%
#: early; at 200 they are within 6% of 400 and 800 steps (docs/integrators.md, "The ladder's
#: step and the contact onset"; benchmarks/onset_convergence.py)
CREEP_FREE_SAMPLES = 200
CREEP_FREE_TAPER = 0.02
CREEP_FREE_CG = 1e-9


def one_step_per_sample(gamma0: float, samples_per_period: int) -> float:
    """dt_max (code time) that gives one step per sample: just above a sample spacing,
    2 pi gamma0 / samples (the period is 2 pi gamma0 when gamma0 omega = 1)."""
    return 1.0001 * 2 * math.pi * gamma0 / samples_per_period


def creep_free_integrator(gamma0: float, samples_per_period: int = CREEP_FREE_SAMPLES) -> dict:
    """The integrator block of the creep-free settings at amplitude ``gamma0``: the
    trapezoidal stepper with one step per sample (dt_max just above a sample spacing, 2 pi
    gamma0 / samples in code time), CG residual 1e-9."""
    if not gamma0 > 0 or samples_per_period < 1:
        raise ConfigError(
            f"creep_free_integrator: need gamma0 > 0 and samples_per_period >= 1, got "
            f"gamma0 = {gamma0!r}, samples_per_period = {samples_per_period!r}"
        )
    return {
        "scheme": "implicit",
        "stepper": "trapezoidal",
        "tolerance": 1.0,
        "dt_max": one_step_per_sample(gamma0, samples_per_period),
        "cg_tolerance": CREEP_FREE_CG,
    }


def ladder_samples(gamma0: float, steps_per_period: int = CREEP_FREE_SAMPLES) -> int:
    """Samples (= steps) per period of an onset run at amplitude ``gamma0``:
    ``steps_per_period`` at gamma0 <= 0.05, in proportion to gamma0 above (the same strain
    per step at every amplitude)."""
    if steps_per_period < 1:
        raise ConfigError(f"steps_per_period must be >= 1, got {steps_per_period!r}")
    return max(steps_per_period, round(steps_per_period * gamma0 / 0.05))


#: CPU minutes per period of an N = 500 onset run at 50 steps, as a job's time limit: about
#: three times the cost measured on a contended 2-core machine (run_length.json, ~1 s)
RUNTIME_MINUTES_PER_PERIOD_50 = 0.05


def runtime_minutes(spec: Mapping[str, Any]) -> int:
    """Time limit (minutes) of the onset run ``spec`` (:func:`ladder_runs`): its cap in periods
    at RUNTIME_MINUTES_PER_PERIOD_50, in proportion to its steps (:func:`ladder_samples`), a
    fifth of that with period skipping (which simulates a few per cent of the periods); at
    least an hour."""
    steps = ladder_samples(spec["gamma0"], spec["steps_per_period"])
    skipping = 0.2 if spec["period_skipping"] else 1.0
    return max(60, int(spec["max_periods"] * RUNTIME_MINUTES_PER_PERIOD_50 * steps / 50 * skipping))


def onset_config(
    *,
    phi: float,
    n_particles: int,
    gamma0: float,
    sr: float,
    max_periods: int,
    seed_file: str | None = None,
    seed: int = 1,
    samples_per_period: int | None = None,
    taper: float = CREEP_FREE_TAPER,
    mu_c: float = 0.5,
    period_skipping: bool = False,
) -> dict[str, Any]:
    """Run config of one onset run (oscillatory, creep-free numerics).

    ``seed_file`` (the authors' format) sets the initial state; without it a seeded random
    packing of ``n_particles`` at ``phi`` is used. ``sr`` may be ``math.inf`` (no attraction).
    ``samples_per_period`` (steps per period) defaults to CREEP_FREE_SAMPLES at
    gamma0 <= 0.05 and to CREEP_FREE_SAMPLES gamma0 / 0.05 above, so that every amplitude
    takes the same strain per step (at gamma0 = 0.2 and 50 steps the first contacts made the
    CG solve fail, CG 1e-9).
    ``period_skipping``: envelope following of the contact-free periods (sheared.envelope,
    its default error control); brute force once a contact exists.
    """
    if samples_per_period is None:
        samples_per_period = ladder_samples(gamma0)
    if max_periods < 1:
        raise ConfigError(f"onset_config: max_periods must be >= 1, got {max_periods!r}")
    config: dict[str, Any] = {
        "protocol": "oscillatory",
        "phi": phi,
        "N": n_particles,
        "gamma0": gamma0,
        "Sr": "inf" if math.isinf(sr) else sr,
        "mu_c": mu_c,
        "progress": False,
        "lubrication_taper": taper,
        "length": {"periods": int(max_periods)},
        "integrator": {
            **creep_free_integrator(gamma0, samples_per_period),
            "period_skipping": {"enabled": bool(period_skipping)},
        },
        "sampling": {"per_period": samples_per_period},
        # no periodic checkpoint: run_until_contact stops the run itself (stop_when)
        "checkpoint": {"every_seconds": 0, "every_samples": 0},
    }
    if seed_file:
        config["initial"] = {"packing": "file", "file": str(seed_file)}
    else:
        config["initial"] = {"packing": "random"}
        config["seed"] = int(seed)
    return config


@dataclass
class OnsetRun:
    """The outcome of one onset run (see module docstring for conventions)."""

    phi: float
    N: int
    gamma0: float
    Sr: float
    seed_file: str
    seed: int
    max_periods: int
    #: periods done (simulated or, with period skipping, extrapolated)
    periods_simulated: int
    #: of those, periods that period skipping extrapolated (0 without it)
    periods_extrapolated: int
    #: first period with an attraction-era contact (after a contact-free one); None: censored
    onset_period: int | None
    censored: bool
    #: first contact-free period (None: the run never was free of contacts)
    first_free_period: int | None
    #: active fraction of the last simulated period
    f_a_last: float
    #: mean over particles of |r(last frame) - r(0)|^2, a_1^2 (the creep over the run)
    msd_total: float
    #: median over periods of the per-period stroboscopic MSD, a_1^2
    msd_per_period_median: float
    #: per-period stroboscopic MSD up to the onset (or the whole run), mean, a_1^2
    msd_per_period_mean_before_onset: float
    cpu_s: float
    wall_s: float
    settings: dict[str, Any] = field(default_factory=dict)

    @property
    def gamma_tot_onset(self) -> float | None:
        """Accumulated strain at the onset: 4 gamma0 per period."""
        return None if self.onset_period is None else 4.0 * self.gamma0 * self.onset_period

    def as_dict(self) -> dict[str, Any]:
        out = asdict(self)
        out["Sr"] = "inf" if math.isinf(self.Sr) else self.Sr
        out["gamma_tot_onset"] = self.gamma_tot_onset
        out["gamma_tot_simulated"] = 4.0 * self.gamma0 * self.periods_simulated
        return out


def _summarise(
    active: np.ndarray, positions: np.ndarray, box: float, extrapolated: np.ndarray | None = None
) -> dict[str, Any]:
    """Onset, f_a and MSDs from per-period active flags (period, particle) and stroboscopic
    positions (frame, particle, xyz) of the periods done. ``extrapolated`` (period): periods
    that period skipping extrapolated; they are neither contact-free nor in contact, and
    their frames (NaN) are left out of the per-period MSDs."""
    from sheared.analysis.activity import contact_onset
    from sheared.analysis.geometry import unwrap

    fraction = active.astype(bool).mean(axis=1)
    if extrapolated is not None:
        fraction[np.asarray(extrapolated, dtype=bool)] = np.nan
    free, onset, _ = contact_onset(fraction)
    path, steps = unwrap(positions, box)
    per_period = np.mean(np.sum(steps**2, axis=2), axis=1)
    known = np.flatnonzero(np.isfinite(path[:, 0, 0]))
    total = float(np.mean(np.sum((path[known[-1]] - path[0]) ** 2, axis=1)))
    upto = int(onset) if math.isfinite(onset) else per_period.size
    measured = per_period[np.isfinite(per_period)]
    before = per_period[:upto][np.isfinite(per_period[:upto])]
    last = fraction[np.isfinite(fraction)]
    return {
        "onset": None if math.isnan(onset) else int(onset),
        "free": None if math.isnan(free) else int(free),
        "f_a_last": float(last[-1]) if last.size else math.nan,
        "msd_total": total,
        "msd_median": float(np.median(measured)) if measured.size else math.nan,
        "msd_before": float(np.mean(before)) if before.size else math.nan,
        "simulated": int(np.isfinite(fraction).sum()),
    }


def run_until_contact(
    config: Mapping[str, Any],
    *,
    extra_periods: int = 3,
    workdir: str | os.PathLike[str] | None = None,
) -> OnsetRun:
    """Run ``config`` (an oscillatory run config, e.g. from :func:`onset_config`) until
    ``extra_periods`` after the first contact, or to its length (censored). Works in a scratch
    folder (or ``workdir``), removed afterwards."""
    from sheared.errors import SimulationError
    from sheared.simulation import checkpoint_path, initial_packing, load_run_config, simulate

    if extra_periods < 0:
        raise ConfigError(f"run_until_contact: need extra_periods >= 0, got {extra_periods!r}")
    full = load_run_config(dict(config))
    if full["protocol"] != "oscillatory" or not full["record"]["stroboscopic"]:
        raise ConfigError(
            "run_until_contact: needs an oscillatory run with record.stroboscopic = true"
        )
    per_period = int(full["sampling"]["per_period"])
    max_periods = int(full["length"]["periods"])
    # the box is not in the checkpoint; it is the initial packing's (fixed volume)
    box = float(initial_packing(full).box_length)
    stop = _OnsetStop(extra_periods)
    cpu0, wall0 = time.process_time(), time.perf_counter()
    with tempfile.TemporaryDirectory(dir=workdir) as tmp:
        out = Path(tmp) / "run.nc"
        done = 0
        summary: dict[str, Any] = {}
        failure = ""
        try:
            written = simulate(full, out, stop_when=stop)
        except SimulationError as err:
            # the run cannot go on: what it says is the periods done before (a lower bound on
            # the onset if none was seen), and the failure, recorded
            failure = f"after period {stop.done}: {err}"
            written = checkpoint_path(out)
        if written.exists():
            done, (active, positions, extrapolated) = _read_progress(written, per_period)
            if done:
                summary = _summarise(active, positions, box, extrapolated)
        elif stop.done:
            # a failed run leaves no file: what the stop condition saw is what it says
            done = stop.done
            summary = {
                "onset": stop.onset,
                "free": stop.free,
                "f_a_last": math.nan,
                "msd_total": math.nan,
                "msd_median": math.nan,
                "msd_before": math.nan,
                "simulated": stop.done - stop.extrapolated,
            }
    if not summary:
        raise ConfigError(f"run_until_contact: the run failed in its first period: {failure}")
    onset = summary["onset"]
    initial = full["initial"]
    return OnsetRun(
        phi=float(full["phi"]),
        N=int(full["N"]),
        gamma0=float(full["gamma0"]),
        Sr=float(full["Sr"]),
        seed_file=Path(initial["file"]).name if initial["packing"] == "file" else "",
        seed=int(full["seed"]),
        # a failed run without an onset is censored at the periods it completed
        max_periods=done if failure and onset is None else max_periods,
        periods_simulated=done,
        periods_extrapolated=done - summary["simulated"],
        onset_period=onset,
        censored=onset is None,
        first_free_period=summary["free"],
        f_a_last=summary["f_a_last"],
        msd_total=summary["msd_total"],
        msd_per_period_median=summary["msd_median"],
        msd_per_period_mean_before_onset=summary["msd_before"],
        cpu_s=time.process_time() - cpu0,
        wall_s=time.perf_counter() - wall0,
        settings={
            "integrator": full["integrator"],
            "sampling_per_period": per_period,
            "lubrication_taper": full["lubrication_taper"],
            "mu_c": full["mu_c"],
            "initial": initial["packing"],
            "extra_periods": extra_periods,
            "failure": failure,
            "planned_max_periods": max_periods,
        },
    )


class _OnsetStop:
    """The stop condition of :func:`run_until_contact`: True once ``extra`` periods have been
    done after the onset. It is :func:`sheared.analysis.activity.contact_onset` computed
    incrementally (extrapolated periods neither free nor in contact): the whole series at every
    period end would cost O(periods^2 N) over a long skipping run. Each call scans only the
    periods added since the last; a rejected jump of period skipping takes periods back, and
    then it scans afresh. The run's record is made by contact_onset itself (_summarise)."""

    def __init__(self, extra: int):
        self.extra = int(extra)
        self.done = 0
        self.scanned = 0
        self.free: int | None = None  # first contact-free period (counted from 1)
        self.onset: int | None = None
        self.extrapolated = 0  # extrapolated periods among those scanned

    def __call__(self, done: int, active: np.ndarray, extrapolated: np.ndarray) -> bool:
        if done < self.scanned:
            self.scanned, self.free, self.onset, self.extrapolated = 0, None, None, 0
        self.done = done
        for p in range(self.scanned, done):
            if extrapolated[p]:
                self.extrapolated += 1
                continue
            touching = bool(np.any(active[p]))
            if self.free is None and not touching:
                self.free = p + 1
            elif self.free is not None and self.onset is None and touching:
                self.onset = p + 1
        self.scanned = done
        return self.onset is not None and done >= self.onset + self.extra


def _read_progress(
    path: Path, per_period: int
) -> tuple[int, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """(periods done, (their active flags, stroboscopic frames 0..done, extrapolated flags))
    from the checkpoint (.npz) of a stopped run or the finished run file."""
    if path.suffix == ".npz":
        with np.load(path) as data:
            done = int(data["meta_sample"]) // per_period
            return done, (
                np.array(data["rec_active"][:done]),
                np.array(data["rec_positions"][: done + 1]),
                np.array(data["rec_extrapolated"][:done]),
            )
    import xarray as xr

    with xr.open_dataset(path) as ds:
        done = int(ds.sizes["period"])
        return done, (
            np.asarray(ds["active"].values)[:done],
            np.asarray(ds["positions"].values)[: done + 1],
            np.asarray(ds["period_extrapolated"].values)[:done],
        )


def write_onset_record(run: OnsetRun, config: Mapping[str, Any], path: Path) -> Path:
    """Write one run's record as a run_length JSON (``{"runs": [record], "machine": ...}``),
    the form :func:`sheared.analysis.run_length.load_onset_records` reads (atomically)."""
    import json
    import os
    import platform

    from sheared._version import full_version
    from sheared.netcdf import atomic_path
    from sheared.provenance import canonical_json, config_sha256, utc_timestamp

    record = {
        **run.as_dict(),
        "config_sha256": config_sha256(config),
        "config_json": canonical_json(config),
    }
    payload = {
        "machine": {
            "cores": os.cpu_count(),
            "platform": platform.platform(),
            "numba_threads": os.environ.get("NUMBA_NUM_THREADS", "default"),
            "load_average": os.getloadavg(),
            "sheared": full_version(),
            "measured": utc_timestamp(),
        },
        "runs": [record],
    }
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(payload, indent=2) + "\n")
    return path


def register(sub: Any) -> None:
    """Add ``sheared onset-run``: one attraction-onset run to its first contact (or cap)."""
    p = sub.add_parser(
        "onset-run",
        help="one oscillatory run until its first attraction-driven contact (JSON record)",
        description="Run an oscillatory run with the creep-free trapezoidal numerics until "
        "EXTRA periods after its first contact, or to MAX_PERIODS (censored), and write its "
        "record (onset period, f_a, MSDs, CPU s) as JSON (sheared.onset_runs).",
    )
    p.add_argument("--phi", type=float, required=True, help="volume fraction")
    p.add_argument("-N", type=int, required=True, help="spheres (random packing)")
    p.add_argument("--seed", type=int, default=1, help="packing seed")
    p.add_argument("--seed-file", default="", help="authors' seed file instead of a packing")
    p.add_argument("--gamma0", type=float, required=True, help="strain amplitude")
    p.add_argument("--Sr", required=True, help="Sr (oscillatory convention) or inf")
    p.add_argument("--max-periods", type=int, required=True, help="cap (periods)")
    p.add_argument("--extra", type=int, default=3, help="periods run after the onset")
    p.add_argument(
        "--steps-per-period",
        type=int,
        default=CREEP_FREE_SAMPLES,
        help=f"steps (= samples) per period at gamma0 <= 0.05 (default {CREEP_FREE_SAMPLES}; "
        "more in proportion above)",
    )
    p.add_argument(
        "--period-skipping",
        action="store_true",
        help="envelope following of contact-free periods (integrator.period_skipping)",
    )
    p.add_argument("-o", "--output", type=Path, required=True, help="JSON record to write")
    p.set_defaults(func=_cmd_onset_run)


def _cmd_onset_run(args: Any) -> int:
    sr = math.inf if str(args.Sr).lower() == "inf" else float(args.Sr)
    config = onset_config(
        phi=args.phi,
        n_particles=args.N,
        gamma0=args.gamma0,
        sr=sr,
        max_periods=args.max_periods,
        seed_file=args.seed_file or None,
        seed=args.seed,
        samples_per_period=ladder_samples(args.gamma0, args.steps_per_period),
        period_skipping=args.period_skipping,
    )
    run = run_until_contact(config, extra_periods=args.extra)
    write_onset_record(run, config, args.output)
    shown = run.onset_period if run.onset_period is not None else f"> {run.max_periods}"
    print(
        f"Sr = {args.Sr}, gamma0 = {args.gamma0}: onset {shown} "
        f"({run.periods_simulated} periods, {run.cpu_s:.0f} CPU s); wrote {args.output}"
    )
    return 0


def ladder_runs(section: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    """The onset runs of the workflow config's ``run_length`` section: run id -> the options of
    ``sheared onset-run`` (phi, N, seed, gamma0, Sr, max_periods, period_skipping,
    steps_per_period). The
    ladder is ``Sr`` at every amplitude of ``gamma0`` (the first, the reference, gets all of
    ``Sr``; the others ``amplitude_Sr``), plus one Sr = inf control per amplitude of
    ``control_periods``. Every amplitude has the same cap in periods, max(min_periods,
    cap_periods_per_Sr x Sr), so that onsets at equal periods and at equal accumulated strain
    are both inside it."""
    runs: dict[str, dict[str, Any]] = {}
    gammas = list(section["gamma0"])
    for i, g in enumerate(gammas):
        srs = section["Sr"] if i == 0 else section["amplitude_Sr"]
        for sr in sorted(srs):
            cap = max(int(section["min_periods"]), math.ceil(section["cap_periods_per_Sr"] * sr))
            runs[f"g{g:g}_Sr{sr:g}"] = {"gamma0": g, "Sr": sr, "max_periods": cap}
        runs[f"g{g:g}_Srinf"] = {
            "gamma0": g,
            "Sr": "inf",
            "max_periods": int(section["control_periods"]),
        }
    common = {
        "phi": section["phi"],
        "N": section["N"],
        "seed": section["seed"],
        "seed_file": section.get("seed_file", ""),
        "period_skipping": bool(section.get("period_skipping", False)),
        "steps_per_period": int(section.get("steps_per_period", CREEP_FREE_SAMPLES)),
    }
    return {k: {**common, **v} for k, v in runs.items()}
