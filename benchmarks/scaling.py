"""Cost per period of the implicit integrator against N at phi = 0.40 (target: O(N)).

Random packings (seed 1), oscillatory gamma0 = 0.05, mu_c = 0.5, one thread, each N after
the kernels are compiled, each preconditioner back to back at each N.

* ``--stepper heun`` (the default): the default integrator settings at Sr = 10, one period.
* ``--stepper trapezoidal``: the creep-free long-run settings (trapezoidal,
  sheared.onset_runs.CREEP_FREE_SAMPLES steps per period (200; 50 until 2026-12-24), CG
  1e-9, lubrication_taper 0.02) at ``--sr`` (default 100), from packings with smallest gap
  ``--min-gap``. Each N is stepped sample by sample (the driver's own Stepper) through
  ``--settle-periods`` periods; then the sizes take turns, one period each, for
  ``--timed-periods`` rounds (round robin, so that every size sees the same spread of machine
  states), each period timed on its own (CPU seconds of this process) with its contacts
  counted. The cost per period is the fastest timed period without a contact (noise only adds
  time; the median is recorded too): the idle state a long run simulates between jumps,
  once the fresh packing's first contacts have opened. Where every timed period has a
  contact, all of them count, flagged by ``idle_periods`` = 0. (Until 2026-12-25 the cost was
  the difference of two whole runs' CPU, too noisy at the 200-step ladder.)

The exponent is the least-squares slope of log(CPU per period) against log(N); the local
exponents the slopes between consecutive N (``local_exponent`` at the larger N).

Usage: NUMBA_NUM_THREADS=1 python benchmarks/scaling.py [--sizes 100 250 500 1000 2000 4000]
  [--stepper trapezoidal --sr inf --settle-periods 3 --timed-periods 8 --min-gap 0.01]
  [--name scaling]
Writes results/benchmarks/<name>.{nc,pdf,png}.
"""

from __future__ import annotations

import argparse
import json

import numpy as np
import xarray as xr
from _common import RESULTS, machine, save_plot, timed_run, variable, warm_up

from sheared.netcdf import write_dataset
from sheared.onset_runs import CREEP_FREE_SAMPLES, CREEP_FREE_TAPER, creep_free_integrator
from sheared.provenance import global_attributes


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[100, 250, 500, 1000, 2000, 4000])
    parser.add_argument("--periods", type=int, default=1, help="heun: periods per run")
    parser.add_argument("--stepper", choices=["heun", "trapezoidal"], default="heun")
    parser.add_argument(
        "--sr", type=float, default=None, help="Sr, may be inf (default 10 heun, 100 trap.)"
    )
    parser.add_argument("--timed-periods", type=int, default=8, help="trapezoidal: see above")
    parser.add_argument("--settle-periods", type=int, default=3, help="trapezoidal: see above")
    parser.add_argument(
        "--min-gap", type=float, default=0.01, help="smallest gap of the packings (a_1)"
    )
    parser.add_argument("--name", default="scaling", help="result file name")
    parser.add_argument(
        "--preconditioners",
        nargs="+",
        default=["incomplete_cholesky", "block_jacobi"],
        help="integrator.preconditioner values, each run at every N (the first is the default)",
    )
    args = parser.parse_args()
    trapezoidal = args.stepper == "trapezoidal"
    sr = args.sr if args.sr is not None else (100.0 if trapezoidal else 10.0)
    warm_up()
    shape = (len(args.preconditioners), len(args.sizes))
    cpu, steps, cg = np.zeros(shape), np.zeros(shape, dtype=int), np.zeros(shape, dtype=int)
    fp = np.zeros(shape, dtype=int)
    cpu_first = np.full(shape, np.nan)
    idle, median = np.zeros(shape, dtype=int), np.full(shape, np.nan)
    timers = {}
    for b, n in enumerate(args.sizes):
        # the preconditioners back to back at each N: one machine state per comparison
        for a, preconditioner in enumerate(args.preconditioners):
            config = run_config(n, sr, preconditioner, trapezoidal, args.min_gap)
            if trapezoidal:
                timer = PeriodTimer(config, args.settle_periods + args.timed_periods)
                cpu_first[a, b] = timer.run_period()["cpu_s"]
                for _ in range(args.settle_periods - 1):
                    timer.run_period()
                timers[a, b] = timer
                print(preconditioner, n, "settled; first period", cpu_first[a, b], flush=True)
                continue
            config["length"]["periods"] = args.periods
            seconds, ds = timed_run(config)
            cpu[a, b] = seconds / args.periods
            steps[a, b] = int(ds.steps.sum())
            cg[a, b] = int(ds.cg_iterations.sum())
            print(preconditioner, n, cpu[a, b], steps[a, b], cg[a, b], flush=True)
    rounds = np.full((*shape, args.timed_periods if trapezoidal else 0), np.nan)
    round_contacts = np.zeros(rounds.shape, dtype=int)
    for r in range(rounds.shape[-1]):
        # round robin: every size sees the same spread of machine states
        for (a, b), timer in timers.items():
            period = timer.run_period()
            rounds[a, b, r] = period["cpu_s"]
            round_contacts[a, b, r] = period["contacts"]
            steps[a, b] += period["steps"]
            cg[a, b] += period["cg_iterations"]
            fp[a, b] += period["fp_iterations"]
    for a, b in timers:
        quiet = round_contacts[a, b] == 0
        idle[a, b] = int(quiet.sum())
        use = rounds[a, b][quiet] if quiet.any() else rounds[a, b]
        # the fastest period: the machine's noise only ever adds time
        cpu[a, b] = float(np.min(use))
        median[a, b] = float(np.median(use))
        print(args.preconditioners[a], args.sizes[b], cpu[a, b], median[a, b], idle[a, b],
              steps[a, b], cg[a, b], flush=True)  # fmt: skip
    sizes = np.asarray(args.sizes, dtype=float)
    fits = [np.polyfit(np.log(sizes), np.log(c), 1) for c in cpu]
    exponents = [float(f[0]) for f in fits]
    # the slopes between consecutive sizes: where the iterations' growth shows first
    local = np.full(shape, np.nan)
    local[:, 1:] = np.log(cpu[:, 1:] / cpu[:, :-1]) / np.log(sizes[1:] / sizes[:-1])
    local_first = np.full(shape, np.nan)
    local_first[:, 1:] = np.log(cpu_first[:, 1:] / cpu_first[:, :-1]) / np.log(
        sizes[1:] / sizes[:-1]
    )
    dims = ("preconditioner", "N")
    what = "the timed periods" if trapezoidal else "the run"
    ds = xr.Dataset(
        {
            "cpu_per_period": variable(
                dims,
                cpu,
                "s",
                "fastest timed contact-free period's CPU seconds"
                if trapezoidal
                else "CPU seconds per period over the run",
            ),
            "cpu_per_period_median": variable(
                dims, median, "s", "median CPU seconds of the same timed periods"
            ),
            "cpu_timed_periods": variable(
                (*dims, "round"), rounds, "s", "CPU seconds of each timed period (round robin)"
            ),
            "contact_samples_timed_periods": variable(
                (*dims, "round"), round_contacts, "1", "samples with a contact in each timed period"
            ),
            "idle_periods": variable(
                dims, idle, "1", "timed periods without a contact (trapezoidal)"
            ),
            "cpu_first_period": variable(
                dims, cpu_first, "s", "CPU seconds of the first period (trapezoidal)"
            ),
            "steps": variable(dims, steps, "1", f"time steps over {what}"),
            "cg_iterations": variable(dims, cg, "1", f"CG iterations over {what}"),
            "fp_iterations": variable(dims, fp, "1", f"extra corrector solves over {what}"),
            "exponent": variable(
                "preconditioner", exponents, "1", "least-squares slope of log CPU against log N"
            ),
            "local_exponent": variable(
                dims, local, "1", "slope of log CPU per period from the next smaller N"
            ),
            "local_exponent_first_period": variable(
                dims, local_first, "1", "the same for the first period (trapezoidal)"
            ),
        },
        coords={
            "N": ("N", args.sizes, {"units": "1", "long_name": "number of spheres"}),
            "preconditioner": (
                "preconditioner",
                args.preconditioners,
                {"units": "1", "long_name": "integrator.preconditioner"},
            ),
        },
        attrs=global_attributes(
            {
                "sizes": args.sizes,
                "periods": args.periods,
                "preconditioners": args.preconditioners,
                "stepper": args.stepper,
                "Sr": sr,
                "timed_periods": args.timed_periods if trapezoidal else 0,
                "settle_periods": args.settle_periods if trapezoidal else 0,
                "min_gap": args.min_gap,
            },
            "scaling of the implicit integrator with N",
            extra={"exponent": exponents[0], "machine": json.dumps(machine())},
        ),
    )
    write_dataset(ds, RESULTS / f"{args.name}.nc")
    print("fitted exponents", dict(zip(args.preconditioners, exponents, strict=True)))
    print("local exponents", dict(zip(args.preconditioners, local.tolist(), strict=True)))

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(4.5, 3.5))
    for name, c, (slope, intercept) in zip(args.preconditioners, cpu, fits, strict=True):
        (line,) = ax.loglog(sizes, c, "o", label=name)
        ax.loglog(
            sizes, np.exp(intercept) * sizes**slope, "--", color=line.get_color(),
            label=f"fit: N^{slope:.2f}",
        )  # fmt: skip
    ax.set_xlabel("N")
    ax.set_ylabel("CPU time per period (s)")
    ax.legend()
    fig.tight_layout()
    save_plot(fig, args.name)


class PeriodTimer:
    """A run of ``config`` stepped period by period with the driver's Stepper
    (sheared.simulation), sample by sample, for at most ``periods`` periods."""

    def __init__(self, config: dict, periods: int):
        from _common import initialised_stepper

        from sheared.simulation import load_run_config

        run = load_run_config(dict(config, length={"periods": periods}))
        _, _, schedule, self.stepper = initialised_stepper(run)
        self.per_period = schedule.samples_per_period
        self.done = 0

    def run_period(self) -> dict:
        """Step one period: its CPU seconds (this process), samples with a contact, steps, CG
        iterations and extra corrector solves."""
        import time

        from sheared.kernels import forces as kf

        out = {"contacts": 0, "steps": 0, "cg_iterations": 0, "fp_iterations": 0}
        first = self.done * self.per_period + 1
        start = time.process_time()
        for k in range(first, first + self.per_period):
            diag = kf.new_diagnostics()
            n_steps, n_cg, _ = self.stepper.advance(k, diag)
            out["steps"] += n_steps
            out["cg_iterations"] += n_cg
            out["fp_iterations"] += self.stepper.corrector[0]
            out["contacts"] += int(diag[kf.D_N_CONTACTS] > 0 or diag[kf.D_MAX_OVERLAP] > 0)
        out["cpu_s"] = time.process_time() - start
        self.done += 1
        return out


def run_config(
    n: int, sr: float, preconditioner: str, trapezoidal: bool, min_gap: float = 0.01
) -> dict:
    """The run config at N = ``n`` (its length set by the caller), from a random packing with
    smallest gap ``min_gap`` (a_1)."""
    config = {
        "protocol": "oscillatory",
        "phi": 0.4,
        "N": n,
        "gamma0": 0.05,
        "Sr": "inf" if np.isinf(sr) else sr,
        "mu_c": 0.5,
        "progress": False,
        "seed": 1,
        "initial": {"packing": "random", "min_gap": min_gap},
        "record": {"stroboscopic": False},
        "length": {"periods": 1},
        "integrator": {"scheme": "implicit", "preconditioner": preconditioner},
    }
    if trapezoidal:
        config["integrator"].update(creep_free_integrator(config["gamma0"]))
        config["sampling"] = {"per_period": CREEP_FREE_SAMPLES}
        config["lubrication_taper"] = CREEP_FREE_TAPER
    return config


if __name__ == "__main__":
    main()
