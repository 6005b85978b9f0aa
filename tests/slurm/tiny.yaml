# The slurm test's config: the whole DAG (five figures, the claims table) with as few and as
# short jobs as the analyses accept, since on one node every job also pays SLURM's and
# Snakemake's start-up. Applied on top of the defaults, like workflow/configs/ci.yaml.
# Its numbers decide nothing about the paper.
results_dir: results

run_defaults:
  N: 30
  integrator:
    scheme: implicit
    tolerance: 0.1
    dt_max: 0.01
  samples_per_period: 20
  samples_per_strain: 20
  checkpoint:
    every_samples: 1            # so that a job cancelled mid-run has a checkpoint to resume from

sweeps:
  oscillatory:
    phi: [0.4]
    gamma0: [0.05]
    Sr: [0.1, 0.3, 1.0, 10.0, 100.0]   # five distinct Sr: the Sr_c fit needs 3 + 2
    periods: 8                          # >= 6 after the transient cut (diffusivity fit)
    seeds: [1]
  steady:
    phi: [0.4]
    Sr: [0.1, 1.0, 100.0]
    strain: 3.0
    seeds: [1]

run_length:                     # Fig. 6 at the CI config's size (workflow/configs/ci.yaml), one
  N: 50                         #   amplitude only: three onsets fit the law's two parameters, and
  gamma0: [0.05]                #   every job saved is ~15 s of SLURM start-up twice over
  Sr: [0.05, 0.1, 0.2]
  cap_periods_per_Sr: 600
  min_periods: 40
  control_periods: 10

analysis:
  microstructure_phi: [0.4]
  budget_phi: 0.4
  n_boot: 50
  seed: 0

figures:
  formats: [pdf, png]
  dpi: 60
