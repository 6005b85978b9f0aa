"""Pre-shear: steady shear at the same Hamaker constant before an oscillatory run.

The authors' runs start from long restart chains or a pre-shear; ours start from fresh packings.
``initial.pre_shear_strain`` = S > 0 first shears the initial packing steadily for S strain
units at the peak rate of the oscillation, gdot = gamma0 omega, with the same model (Hamaker
constant, springs, friction, integration scheme; the steady stage takes the schema's default
step control), then starts the oscillation from the sheared
positions. The strain is a whole number so that the Lees-Edwards images are back in register
(shift S L mod L = 0) when the oscillation starts at gamma = 0. The contact history (tangential
stretches) is not carried over: the oscillation starts with every contact sticking afresh.

Same A: A / (mu a_1^3 gdot_ref) = 6 eps^2 / Sr_os in oscillation and 12 pi eps^2 / Sr_ss in
steady shear (dimensionless.py), so at gdot_ss = gamma0 omega the steady run has
Sr_ss = 2 pi Sr_os.

The steady run's file is kept beside the run's output (``<out>.preshear.nc``) and reused when
its recorded config is the one this run asks for, so a resumed run does not repeat it.
"""

from __future__ import annotations

import copy
import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import xarray as xr

from sheared.config import ConfigError
from sheared.dimensionless import OSCILLATORY, STEADY, hamaker_from_sr, sr_from_hamaker
from sheared.packing import Packing
from sheared.provenance import config_sha256


def pre_shear_config(config: Mapping[str, Any]) -> dict[str, Any]:
    """The steady run config of an oscillatory run's pre-shear (same model, same A)."""
    steady = copy.deepcopy(dict(config))
    strain = int(config["initial"]["pre_shear_strain"])
    steady["protocol"] = STEADY
    hamaker = hamaker_from_sr(config["Sr"], OSCILLATORY, float(config["eps2"]))
    steady["Sr"] = "inf" if hamaker == 0 else sr_from_hamaker(hamaker, STEADY, config["eps2"])
    steady["length"] = {**steady["length"], "strain": float(strain)}
    steady["initial"] = {**steady["initial"], "pre_shear_strain": 0}
    steady["record"] = {**steady["record"], "stroboscopic": False}
    steady["progress"] = False
    # period skipping is for the oscillation only (the steady pre-shear has no period)
    # The scheme (and St) carry over; the step control is the schema's default for steady
    # shear (Heun, displacement budget): an oscillation's creep-free one-step-per-sample
    # settings would cut steady shear with contacts into needlessly many corrector solves.
    integrator = dict(steady.get("integrator", {}))
    kept = ["scheme", "St", "dt", "skin"]
    if integrator.get("scheme") == "implicit_inertial":
        # its solver tolerance is part of the scheme's accuracy (the schema's 1e-5 default is
        # above what it was verified at, simulation.INERTIAL_CG_TOLERANCE), not step control
        kept.append("cg_tolerance")
    steady["integrator"] = {key: integrator[key] for key in kept if key in integrator}
    steady["integrator"]["period_skipping"] = {"enabled": False}
    return steady


def pre_sheared_packing(
    config: Mapping[str, Any], out_path: str | Path, run_steady: Any, load_config: Any
) -> tuple[Packing, Path]:
    """(The packing after the pre-shear, the steady run's file). ``run_steady(config, path)``
    runs a steady config and ``load_config`` fills one in (``simulation.simulate`` and
    ``simulation.load_run_config``, passed in to keep the import one-way)."""
    if config["protocol"] != OSCILLATORY:
        raise ConfigError(
            "run config: initial.pre_shear_strain applies to oscillatory runs only "
            f"(protocol is {config['protocol']!r})"
        )
    steady = load_config(pre_shear_config(config))
    path = Path(f"{out_path}.preshear.nc")
    wanted = config_sha256(steady)
    reuse = False
    if path.exists():
        with xr.open_dataset(path) as ds:
            reuse = ds.attrs.get("config_sha256") == wanted and bool(ds.attrs.get("completed"))
    if not reuse:
        run_steady(steady, path)
    with xr.open_dataset(path) as ds:
        recorded = json.loads(ds.attrs["config_json"])
        if config_sha256(recorded) != wanted:
            raise ValueError(f"{path}: pre-shear run of another config; delete it and rerun")
        packing = Packing(
            positions=ds.final_position.values.copy(),
            radii=ds.radius.values.copy(),
            box_length=float(ds.attrs["box_length"]),
        )
    return packing, path
