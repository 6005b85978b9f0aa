"""From the workflow config's sweeps to individual runs, and back from a run id.

A run id names every swept parameter with its exact value, so it round-trips:

    osc/phi0.4_gamma0.05_Sr100.0_seed1        (oscillatory)
    steady/phi0.4_Sr100.0_seed1               (steady)

Numbers are written with ``repr`` (the shortest text that reads back to the same float), so
``float(text) == value`` exactly. The run config of an id is the sweep's shared settings
(``run_defaults`` plus the sweep's length and recording) with the id's values filled in.
"""

from __future__ import annotations

import itertools
import math
import re
from collections.abc import Mapping
from typing import Any

from sheared.dimensionless import sr_value

_NUMBER = r"[0-9.eE+-]+"
RUN_ID_PATTERNS = {
    "oscillatory": re.compile(
        rf"osc/phi(?P<phi>{_NUMBER})_gamma(?P<gamma0>{_NUMBER})_Sr(?P<Sr>{_NUMBER}|inf)"
        rf"_seed(?P<seed>[0-9]+)"
    ),
    "steady": re.compile(
        rf"steady/phi(?P<phi>{_NUMBER})_Sr(?P<Sr>{_NUMBER}|inf)_seed(?P<seed>[0-9]+)"
    ),
}
#: Snakemake wildcard constraint for run ids (parse_run_id checks the details).
RUN_ID_WILDCARD = r"(osc|steady)/[A-Za-z0-9._+-]+"


def _num(value: float | str) -> str:
    return "inf" if value == "inf" else repr(float(value))


def run_id(protocol: str, *, phi: float, seed: int, Sr: float | str, gamma0: float = 0.0) -> str:
    """The run id of one parameter combination."""
    if protocol == "oscillatory":
        return f"osc/phi{_num(phi)}_gamma{_num(gamma0)}_Sr{_num(Sr)}_seed{int(seed)}"
    if protocol == "steady":
        return f"steady/phi{_num(phi)}_Sr{_num(Sr)}_seed{int(seed)}"
    raise ValueError(f"unknown protocol {protocol!r}")


def parse_run_id(text: str) -> dict[str, Any]:
    """Protocol and swept values of a run id (inverse of :func:`run_id`)."""
    for protocol, pattern in RUN_ID_PATTERNS.items():
        match = pattern.fullmatch(text)
        if match:
            values: dict[str, Any] = {"protocol": protocol}
            for key, raw in match.groupdict().items():
                if key == "seed":
                    values[key] = int(raw)
                elif raw == "inf":
                    values[key] = "inf"
                else:
                    values[key] = float(raw)
            return values
    raise ValueError(f"not a run id: {text!r} (expected e.g. 'osc/phi0.4_gamma0.05_Sr10.0_seed1')")


def run_ids(config: Mapping[str, Any], protocol: str | None = None) -> list[str]:
    """Every run of the sweeps (optionally of one protocol), in a stable order."""
    sweeps = config["sweeps"]
    ids: list[str] = []
    if protocol in (None, "oscillatory"):
        osc = sweeps["oscillatory"]
        for phi, gamma0, sr, seed in itertools.product(
            osc["phi"], osc["gamma0"], osc["Sr"], osc["seeds"]
        ):
            ids.append(run_id("oscillatory", phi=phi, gamma0=gamma0, Sr=sr, seed=seed))
    if protocol in (None, "steady"):
        steady = sweeps["steady"]
        for phi, sr, seed in itertools.product(steady["phi"], steady["Sr"], steady["seeds"]):
            ids.append(run_id("steady", phi=phi, Sr=sr, seed=seed))
    return ids


def packing_id(config: Mapping[str, Any], rid: str) -> str:
    """Name of the initial packing of run ``rid`` (shared by runs with equal phi and seed)."""
    values = parse_run_id(rid)
    return f"phi{_num(values['phi'])}_N{config['run_defaults']['N']}_seed{values['seed']}"


def packing_parameters(config: Mapping[str, Any], pid: str) -> dict[str, Any]:
    """Arguments of :func:`sheared.packing.random_packing` for packing id ``pid``."""
    match = re.fullmatch(rf"phi(?P<phi>{_NUMBER})_N(?P<N>[0-9]+)_seed(?P<seed>[0-9]+)", pid)
    if not match:
        raise ValueError(f"not a packing id: {pid!r} (expected e.g. 'phi0.4_N500_seed1')")
    defaults = config["run_defaults"]
    return {
        "n_particles": int(match["N"]),
        "phi": float(match["phi"]),
        "seed": int(match["seed"]),
        "size_ratio": defaults["size_ratio"],
        "volume_ratio": defaults["volume_ratio"],
        "min_gap": defaults["packing_min_gap"],
    }


def sweep_integrator(config: Mapping[str, Any], protocol: str) -> dict[str, Any]:
    """The integrator block of the runs of the ``protocol`` sweep: ``run_defaults.integrator``
    with the sweep's own ``integrator`` keys over it (config.yaml gives the oscillatory runs the
    creep-free step ladder, which has no meaning in steady shear)."""
    sweep = config.get("sweeps", {}).get(protocol) or {}
    return {**config["run_defaults"]["integrator"], **(sweep.get("integrator") or {})}


def run_config(
    config: Mapping[str, Any], rid: str, packing_file: str | None = None
) -> dict[str, Any]:
    """The run config (schemas/run.schema.yaml) of run ``rid`` under workflow ``config``.

    With ``packing_file`` the run starts from that seed file instead of its own packing.
    """
    values = parse_run_id(rid)
    protocol = values["protocol"]
    defaults = config["run_defaults"]
    run: dict[str, Any] = {
        key: value
        for key, value in defaults.items()
        if key
        not in (
            "integrator",
            "samples_per_period",
            "samples_per_strain",
            "packing_min_gap",
            "pre_shear_strain",
        )
    }
    run["integrator"] = sweep_integrator(config, protocol)
    run["sampling"] = {
        "per_period": defaults["samples_per_period"],
        "per_strain": defaults["samples_per_strain"],
    }
    run.update(protocol=protocol, phi=values["phi"], Sr=values["Sr"], seed=values["seed"])
    run["progress"] = True
    if protocol == "oscillatory":
        sweep = config["sweeps"]["oscillatory"]
        run["gamma0"] = values["gamma0"]
        run["length"] = {"periods": sweep["periods"]}
        # Positions and contacts only for the runs whose consumers (Fig. 4, the microstructure
        # claims) read them; a rheology-only run stores the stress series alone.
        run["record"] = {"stroboscopic": records_microstructure(config, rid)}
    else:
        sweep = config["sweeps"]["steady"]
        run["length"] = {"strain": sweep["strain"]}
        run["record"] = {"stroboscopic": False}
    # The packing's gap goes into the run config in both cases, so that it is part of the run's
    # provenance and of its config hash.
    run["initial"] = {"min_gap": defaults["packing_min_gap"]}
    if protocol == "oscillatory" and defaults["pre_shear_strain"]:
        run["initial"]["pre_shear_strain"] = defaults["pre_shear_strain"]
    if packing_file is not None:
        run["initial"].update(packing="file", file=str(packing_file))
    return run


# --------------------------------------------------------------------------------------------
# Which runs each consumer needs (so that a target schedules only its own runs)


def _same(a: float, b: float) -> bool:
    # Run ids round-trip floats exactly; the tolerance only guards hand-written configs.
    return math.isclose(float(a), float(b), rel_tol=1e-12, abs_tol=0.0)


def _analysis(config: Mapping[str, Any]) -> Mapping[str, Any]:
    return config.get("analysis") or {}


def records_microstructure(config: Mapping[str, Any], rid: str) -> bool:
    """Whether run ``rid`` feeds the microstructure table (Fig. 4) and so records stroboscopic
    positions, contacts and activity flags.

    An oscillatory run does when its phi is in ``analysis.microstructure_phi`` (every
    oscillatory run when that key is absent, as before the key existed); a steady run never.
    """
    values = parse_run_id(rid)
    if values["protocol"] != "oscillatory":
        return False
    selected = _analysis(config).get("microstructure_phi")
    if selected is None:
        return True
    return any(_same(values["phi"], phi) for phi in selected)


def microstructure_run_ids(config: Mapping[str, Any]) -> list[str]:
    """The oscillatory runs of the microstructure table (Fig. 4, D, f_a, clusters)."""
    return [rid for rid in run_ids(config, "oscillatory") if records_microstructure(config, rid)]


def budget_run_ids(config: Mapping[str, Any]) -> list[str]:
    """The oscillatory and steady runs at ``analysis.budget_phi`` (Fig. 3)."""
    phi = _analysis(config).get("budget_phi", 0.4)
    return [rid for rid in run_ids(config) if _same(parse_run_id(rid)["phi"], phi)]


def snapshot_run_id(config: Mapping[str, Any], phi: float = 0.4) -> str:
    """The run of the Fig. 4d snapshot: among the microstructure runs, the one with phi closest
    to ``phi`` (the paper shows 40 %), then the smallest Sr (most clusters), the first gamma0
    and seed listed."""
    ids = microstructure_run_ids(config)
    if not ids:
        raise ValueError("no oscillatory run records microstructure (analysis.microstructure_phi)")

    def key(rid: str) -> tuple[float, float]:
        values = parse_run_id(rid)
        return (abs(values["phi"] - phi), sr_value(values["Sr"]))

    # min() keeps the first of equal keys, i.e. the first gamma0 and seed in sweep order.
    return min(ids, key=key)


def check_selection(config: Mapping[str, Any]) -> list[str]:
    """Problems with the run selections of ``analysis`` (empty list: none).

    Each ``analysis.microstructure_phi`` must be an oscillatory sweep phi and
    ``analysis.budget_phi`` a phi of one of the sweeps, else a figure would have no runs.
    """
    problems = []
    analysis = _analysis(config)
    osc_phi = config["sweeps"]["oscillatory"]["phi"]
    for phi in analysis.get("microstructure_phi") or []:
        if not any(_same(phi, p) for p in osc_phi):
            problems.append(
                f"analysis.microstructure_phi: {phi!r} is not in sweeps.oscillatory.phi {osc_phi}"
            )
    if "budget_phi" in analysis and not budget_run_ids(config):
        problems.append(
            f"analysis.budget_phi: no oscillatory or steady run at phi = {analysis['budget_phi']!r}"
        )
    return problems
