"""A synthetic sweep and every product the figures and the claims table read.

The runs come from :mod:`synthetic_runs` (prescribed stresses, random walks and
contacts, not simulations) with known trends: below ``SR_C`` the lubrication viscosity grows
as ``Sr^-ALPHA[phi]``, the diffusivity as ``Sr^-0.5`` and more particles are in contact; above
it everything is flat. The products are made with the package's own commands, in process.
"""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np
from synthetic_runs import (
    bidisperse_radii,
    box_length_for,
    oscillatory_run,
    random_walk,
    steady_run,
    write_run,
)

from sheared.analysis.run_analysis import analyse_run
from sheared.cli import main
from sheared.config import load_yaml
from sheared.netcdf import write_dataset

REPO = Path(__file__).resolve().parents[1]
SR_C = 10.0
ALPHA = {0.4: 0.3, 0.5: 0.15}
SR_VALUES = (0.1, 0.3, 1.0, 3.0, 10.0, 100.0, 1000.0)
STEADY_SR = (1.0, 10.0, 100.0)
N_PARTICLES = 40
N_PERIODS = 12
GAMMA0 = 0.05


def _contacts(rng: np.random.Generator, n: int, n_frames: int, fraction: float) -> list:
    """Random clusters at each frame (1..n_frames-1) covering about ``fraction`` of particles;
    chain-connected groups with sizes drawn from a heavy-tailed law."""
    triples = []
    for frame in range(1, n_frames):
        order = rng.permutation(n)
        used = 0
        target = round(fraction * n)
        while used < target - 1:
            size = min(int(rng.zipf(2.5)) + 1, target - used)
            if size < 2:
                break
            members = order[used : used + size]
            triples += [(frame, int(a), int(b)) for a, b in itertools.pairwise(members)]
            used += size
    return triples


def synthetic_onset_records(seed: int = 7) -> list[dict]:
    """Onset records (the form of ``sheared onset-run``) of the law M = 240 Sr / (gamma0/0.05)
    with 5% log-normal scatter, one censored run and an Sr = inf control."""
    rng = np.random.default_rng(seed)
    out = []
    for g0, srs in ((0.05, (0.3, 0.5, 1.0, 2.0)), (0.2, (0.5, 1.0))):
        for sr in srs:
            m = round(240 * sr * 0.05 / g0 * 10 ** (0.02 * rng.standard_normal()))
            out.append(
                {
                    "Sr": sr,
                    "gamma0": g0,
                    "onset_period": m,
                    "max_periods": 1200,
                    "censored": False,
                    "N": 100,
                    "phi": 0.4,
                }
            )
    out.append(
        {
            "Sr": 6.0,
            "gamma0": 0.05,
            "onset_period": None,
            "max_periods": 1000,
            "censored": True,
            "N": 100,
            "phi": 0.4,
        }
    )
    out.append(
        {
            "Sr": "inf",
            "gamma0": 0.05,
            "onset_period": None,
            "max_periods": 100,
            "censored": True,
            "N": 100,
            "phi": 0.4,
            "periods_simulated": 100,
            "msd_total": 1e-15,
        }
    )
    return out


def oscillatory_case(phi: float, sr: float, seed: int):
    """One synthetic oscillatory run with the module's trends."""
    rng = np.random.default_rng(seed)
    factor = (min(sr, SR_C) / SR_C) ** -ALPHA[phi]
    lub = 3.0 * (phi / 0.4) ** 2 * factor
    radii = bidisperse_radii(N_PARTICLES)
    box = box_length_for(phi, radii.size, radii)
    d = 1e-3 * (min(sr, SR_C) / SR_C) ** -0.5
    positions = random_walk(N_PERIODS + 1, radii.size, box, 2.0 * d * 4.0 * GAMMA0, rng=rng)
    fraction = min(0.9, 0.1 * (min(sr, SR_C) / SR_C) ** -0.4)
    contacts = _contacts(rng, radii.size, N_PERIODS + 1, fraction)
    return oscillatory_run(
        gamma0=GAMMA0,
        n_periods=N_PERIODS,
        samples_per_period=16,
        eta_prime={"stk": 1 + 2.5 * phi, "lub": lub, "ctt": 0.02 * lub, "vdw": 0.001},
        phi=phi,
        n_particles=N_PARTICLES,
        positions=positions,
        contacts=contacts,
        Sr=sr,
        seed=seed,
    )


def build_products(root: Path) -> dict[str, Path]:
    """Write the synthetic runs, their analyses and every downstream product under ``root``;
    return name -> path (``analyses`` excluded)."""
    runs = root / "runs"
    runs.mkdir(parents=True, exist_ok=True)
    analyses = []
    seed = 0
    for phi in ALPHA:
        for sr in SR_VALUES:
            seed += 1
            path = write_run(oscillatory_case(phi, sr, seed), runs / f"osc_{phi}_{sr}.nc")
            out = root / "analysis" / path.name
            out.parent.mkdir(parents=True, exist_ok=True)
            assert main(["analyse", str(path), "-o", str(out)]) == 0
            analyses.append(out)
    for sr in STEADY_SR:
        seed += 1
        run = steady_run(
            eta={"stk": 2.0, "lub": 3.0, "ctt": 1.0, "vdw": 0.002}, Sr=sr, seed=seed, noise=0.05
        )
        path = write_run(run, runs / f"steady_{sr}.nc")
        out = root / "analysis" / path.name
        write_dataset(analyse_run(path), out)
        analyses.append(out)
    osc = [a for a in analyses if a.name.startswith("osc_")]
    budget = [a for a in analyses if "_0.4_" in a.name or a.name.startswith("steady")]
    p = {
        name: root / f"{name}.nc"
        for name in (
            "oscillatory",
            "steady",
            "microstructure",
            "budget",
            "rheology",
            "micro_fits",
            "hamaker",
            "phase_diagram",
            "run_length",
        )
    }
    onsets = root / "onsets.json"
    onsets.write_text(json.dumps({"runs": synthetic_onset_records()}))
    ingest = root / "experiments"
    steps = [
        ["ingest", "--manifest", str(REPO / "data/experiments/manifest.yaml"), "-o", str(ingest)],
        [
            "aggregate",
            "viscosity",
            *map(str, analyses),
            "--oscillatory-out",
            str(p["oscillatory"]),
            "--steady-out",
            str(p["steady"]),
        ],
        ["aggregate", "microstructure", *map(str, osc), "-o", str(p["microstructure"])],
        ["aggregate", "budget", *map(str, budget), "-o", str(p["budget"])],
        [
            "fit",
            "rheology",
            "--oscillatory",
            str(p["oscillatory"]),
            "--steady",
            str(p["steady"]),
            "--n-boot",
            "100",
            "-o",
            str(p["rheology"]),
        ],
        [
            "fit",
            "microstructure",
            "--microstructure",
            str(p["microstructure"]),
            "--rheology",
            str(p["rheology"]),
            "-o",
            str(p["micro_fits"]),
        ],
        [
            "hamaker",
            "--master-curve",
            str(ingest / "master_curve.nc"),
            "--rheology",
            str(p["rheology"]),
            "--n-boot",
            "100",
            "-o",
            str(p["hamaker"]),
        ],
        ["phase-diagram", "--hamaker", str(p["hamaker"]), "-o", str(p["phase_diagram"])],
        # with the committed comparison files of config.yaml (one group each in Fig. 6)
        [
            "run-length",
            str(onsets),
            "--compare",
            *(str(REPO / f) for f in load_yaml(REPO / "config.yaml")["run_length"]["compare"]),
            "-o",
            str(p["run_length"]),
        ],
        ["cluster-snapshot", str(runs / "osc_0.4_0.1.nc"), "-o", str(root / "cluster_snapshot.nc")],
    ]
    for argv in steps:
        assert main(argv) == 0, argv
    p["master_curve"] = ingest / "master_curve.nc"
    p["exp_oscillatory"] = ingest / "oscillatory.nc"
    p["exp_steady"] = ingest / "steady.nc"
    p["snapshot"] = runs / "osc_0.4_0.1.nc"
    p["cluster_snapshot"] = root / "cluster_snapshot.nc"
    p["analyses_dir"] = root / "analysis"
    p["runs_dir"] = runs
    return p
