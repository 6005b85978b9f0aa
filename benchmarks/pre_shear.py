"""Pre-shear against a fresh packing (issue #13, experiment 4, first part).

The authors start from long restart chains and have a pre-shear option; ours start from fresh
packings. This runs the authors' phi = 0.40 seed (N = 500, gamma0 = 0.05, mu_c = 0.5, creep-free
overdamped numerics of docs/integrators.md) for --periods periods at Sr = inf and --sr, from the
seed itself and after --strain strain units of steady shear at the same Hamaker constant
(initial.pre_shear_strain, sheared.preshear), and records per period the active fraction f_a
(particles with a contact, h < 0), the contacts per sample and the stroboscopic MSD; per run the
first contact period, f_a over the last half and eta'.

Usage: NUMBA_NUM_THREADS=1 python benchmarks/pre_shear.py [--periods 100] [--sr 10 1]
  [--strain 3] [--N 500] [--name pre_shear]
Writes results/benchmarks/<name>.json.
"""

from __future__ import annotations

import argparse

from _common import RESULTS, machine, run_or_reuse, seed_run_config, warm_up, write_result
from inertia_onset import GAMMA0, SAMPLES, overdamped, summarise

RUNS = RESULTS / "pre_shear"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--periods", type=int, default=100)
    parser.add_argument("--sr", type=float, nargs="+", default=[10.0, 1.0])
    parser.add_argument("--strain", type=int, default=3, help="pre-shear strain (whole units)")
    parser.add_argument(
        "--N", type=int, default=500, help="500: the authors' seed; else a random packing of N"
    )
    parser.add_argument("--name", default="pre_shear", help="result file name")
    args = parser.parse_args()
    warm_up()
    runs = []
    for sr in ["inf", *[f"{v:g}" for v in args.sr]]:
        for strain in (0, args.strain):
            value = "inf" if sr == "inf" else float(sr)
            config = seed_run_config(
                value, GAMMA0, args.periods, overdamped(), SAMPLES, 0.4, args.N
            )
            config["lubrication_taper"] = 0.02
            config["initial"]["pre_shear_strain"] = strain
            tag = f"Sr{sr}_pre{strain}_P{args.periods}" + (f"_N{args.N}" if args.N != 500 else "")
            ds, cpu = run_or_reuse(RUNS, tag, config)
            row = summarise(ds, "pre-sheared" if strain else "fresh", sr, cpu)
            row["pre_shear_strain"] = strain
            runs.append(row)
            print(
                f"{tag}: first contact {row['first_contact_period']}, f_a(late) "
                f"{row['active_fraction_late']:.4f}, D(late) {row['diffusivity_late']:.3e}, "
                f"eta' {row['eta_prime_late']:.4f}",
                flush=True,
            )
    write_result(
        args.name,
        {
            "description": __doc__.splitlines()[0],
            "phi": 0.4,
            "N": args.N,
            "packing": "authors' seed" if args.N == 500 else "random, seed 2, min gap 0.01",
            "gamma0": GAMMA0,
            "pre_shear_strain": args.strain,
            "runs": runs,
            "machine": machine(),
        },
    )


if __name__ == "__main__":
    main()
