"""Shared helpers of the benchmark scripts: machine description and result files."""

from __future__ import annotations

import json
import os
import platform
from pathlib import Path
from typing import Any

from sheared._version import full_version
from sheared.netcdf import atomic_path
from sheared.provenance import library_versions, utc_timestamp

RESULTS = Path(os.environ.get("SHEARED_BENCHMARK_DIR", "results/benchmarks"))
SEEDS = Path(__file__).resolve().parents[1] / "tests" / "fixtures" / "seeds"
#: the authors' N = 500 initial configurations, by volume fraction
SEED_FILES = {phi: SEEDS / f"D3N500VF{phi}Bidi1.4_0.5Cubic_1_.dat" for phi in (0.4, 0.5)}
SEED_FILE_PHI40 = SEED_FILES[0.4]


def machine() -> dict[str, Any]:
    """What the numbers were measured on."""
    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "platform": platform.platform(),
        "numba_threads": os.environ.get("NUMBA_NUM_THREADS", "default"),
        "load_average": os.getloadavg(),
        "sheared": full_version(),
        "libraries": library_versions(),
        "measured": utc_timestamp(),
    }


def write_result(name: str, payload: dict[str, Any]) -> Path:
    """Write ``payload`` plus the machine description to results/benchmarks/<name>.json."""
    path = RESULTS / f"{name}.json"
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps({"machine": machine(), **payload}, indent=2) + "\n")
    print(f"wrote {path}")
    return path


def timed_run(config: dict) -> tuple[float, Any]:
    """Run ``config`` in a scratch folder; return (CPU seconds, the loaded run file)."""
    import tempfile
    import time

    import xarray as xr

    from sheared.simulation import simulate

    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run.nc"
        cpu = time.process_time()
        simulate(config, out)
        cpu = time.process_time() - cpu
        ds = xr.load_dataset(out)
    return cpu, ds


def variable(dims, data, units: str, long_name: str) -> tuple:
    """An xarray variable tuple (dims, data, attrs) with the units and long_name that every
    variable of a result file carries."""
    return (dims, data, {"units": units, "long_name": long_name})


def package_defaults(scheme: str = "implicit") -> tuple[dict[str, Any], dict[str, Any]]:
    """(integrator block, sampling block) a run gets by default with ``scheme``, as filled in
    by the run schema, so that benchmarks follow the shipped defaults without restating them."""
    from sheared.simulation import load_run_config

    config = load_run_config({"phi": 0.4, "N": 500, "integrator": {"scheme": scheme}})
    return dict(config["integrator"]), dict(config["sampling"])


def warm_up() -> None:
    """Compile (or load from cache) every kernel, so that no timing includes compilation."""
    for integrator in ({"scheme": "verlet", "St": 0.05, "dt": 2e-5}, {"scheme": "implicit"}):
        timed_run(
            {
                "phi": 0.3,
                "N": 40,
                "gamma0": 0.1,
                "Sr": 5.0,
                "progress": False,
                "length": {"periods": 1},
                "sampling": {"per_period": 8},
                "integrator": integrator,
            }
        )


def save_plot(fig, name: str) -> None:
    """Write a benchmark figure as PDF and PNG next to the results."""
    RESULTS.mkdir(parents=True, exist_ok=True)
    for ext in ("pdf", "png"):
        fig.savefig(RESULTS / f"{name}.{ext}", dpi=150)


def seed_run_config(
    sr,
    gamma0: float,
    periods: int,
    integrator: dict,
    per_period: int,
    phi: float = 0.4,
    n: int = 500,
) -> dict:
    """Oscillatory run from the authors' seed at ``phi`` (0.4 or 0.5; N = 500, mu_c = 0.5);
    ``sr`` may be "inf" (or math.inf) for no attraction. ``n`` other than 500: a seeded random
    packing of ``n`` spheres instead (packing seed 2, smallest gap 0.01 a_1)."""
    config = {
        "protocol": "oscillatory",
        "phi": phi,
        "N": 500,
        "gamma0": gamma0,
        "Sr": "inf" if sr == "inf" or sr == float("inf") else sr,
        "mu_c": 0.5,
        "progress": False,
        "length": {"periods": periods},
        "initial": {"packing": "file", "file": str(SEED_FILES[phi])},
        "integrator": integrator,
        "sampling": {"per_period": per_period},
    }
    if n != 500:
        config["N"] = n
        config["initial"] = {"packing": "random", "min_gap": 0.01}
        config["seed"] = 2
    return config


def initialised_stepper(run: dict) -> tuple[Any, Any, Any, Any]:
    """(Setup, State, Schedule, Stepper) of the loaded run config ``run``, initialised at
    t = 0, with the period recall's slots as :func:`sheared.simulation.simulate` sizes them."""
    from sheared.simulation import Schedule, Setup, State, Stepper, code_parameters, initial_packing

    params = code_parameters(run)
    schedule = Schedule(run, params)
    setup = Setup(initial_packing(run), params, run)
    state = State(initial_packing(run), setup.capacity, schedule.recall_slots)
    stepper = Stepper(setup, state, schedule)
    stepper.initialise()
    return setup, state, schedule, stepper


def active_pairs(setup: Any, state: Any, stepper: Any, t: float, diag: Any) -> tuple[int, tuple]:
    """Collect the active pairs (rows of the implicit solve) of the current positions, with
    the Lees-Edwards shift of time ``t`` and no gap overrides, tallied into ``diag``:
    (their number, the argument tuple of ``collect_pairs`` that made them)."""
    import numpy as np

    from sheared.kernels import protocol as kp
    from sheared.kernels.active_set import collect_pairs

    shift, u_shift = kp.lees_edwards_shift(t, setup.box, setup.shear)
    no_override = np.full(state.stretch.shape[0], np.inf)
    arguments = (
        state.pos, setup.model, stepper.plist, shift, u_shift, stepper.solver, no_override,
        stepper.tally(diag),
    )  # fmt: skip
    return collect_pairs(*arguments), arguments


def eta_prime_per_period(ds: Any, periods: int, per_period: int) -> Any:
    """eta' = 2 <Sigma_xy cos(omega t)> / (gamma0 omega) of each period of an oscillatory run
    file (code units: gamma0 omega = 1); NaN in extrapolated periods, which carry no stress."""
    import numpy as np

    sxy = ds.stress.sel(component="xy").values.sum(axis=1)
    phase = ds.attrs["omega"] * ds.time.values
    return 2.0 * np.mean((sxy * np.cos(phase)).reshape(periods, per_period), axis=1)


def msd_per_period(ds: Any) -> Any:
    """<|Delta r|^2> / a_1^2 between consecutive stroboscopic frames, per period."""
    import numpy as np

    from sheared.analysis.diffusion import stroboscopic_displacements

    steps = stroboscopic_displacements(ds)["steps"].values
    return np.mean(np.sum(steps**2, axis=2), axis=1)


def active_per_period(ds: Any) -> tuple[Any, float]:
    """(fraction of particles with a contact in each period, the contact onset: the first
    period with a contact after a contact-free one, counted from 1, NaN if none), by the
    analysis' definition (:func:`sheared.analysis.activity.contact_onset`)."""
    from sheared.analysis.activity import contact_onset

    fraction = ds.active.values.astype(bool).mean(axis=1)
    _, onset, _ = contact_onset(fraction)
    return fraction, onset


#: integrator keys that can change a run's result, per scheme (None: all of them)
SCHEME_KEYS = {"verlet": ("scheme", "dt", "St"), "implicit": None, "implicit_inertial": None}


def relevant(config: dict) -> dict:
    """The parts of a filled run config that can change a run's result."""
    out = {k: v for k, v in config.items() if k != "progress"}
    keep = SCHEME_KEYS[config["integrator"]["scheme"]]
    integrator = dict(config["integrator"])
    out["integrator"] = {k: integrator[k] for k in keep} if keep else integrator
    return out


def run_or_reuse(runs: Path, name: str, config: dict) -> tuple[Any, float]:
    """(run dataset, CPU seconds) of the run ``name`` kept in ``runs``: reused when the run
    file's recorded config equals ``config`` in every key that can change the result, else
    (re)run. The CPU seconds of the run are kept beside it (``<name>.cpu.json``)."""
    import time

    import xarray as xr

    from sheared.simulation import load_run_config, simulate

    path = runs / f"{name}.nc"
    cpu_file = runs / f"{name}.cpu.json"
    wanted = relevant(load_run_config(config))
    if path.exists() and cpu_file.exists():
        ds = xr.load_dataset(path)
        # filled again: a key added to the schema since, at its default, changes nothing
        if relevant(load_run_config(json.loads(ds.attrs["config_json"]))) == wanted:
            return ds, float(json.loads(cpu_file.read_text())["cpu_s"])
        print(f"{path}: config changed, rerunning", flush=True)
    runs.mkdir(parents=True, exist_ok=True)
    start = time.process_time()
    simulate(config, path)
    cpu = time.process_time() - start
    with atomic_path(cpu_file) as tmp:
        Path(tmp).write_text(json.dumps({"cpu_s": cpu, "machine": machine()}))
    return xr.load_dataset(path), cpu
