# Tiny end-to-end config for CI: the whole DAG (all five figures and paper/numbers.tex) in
# about six minutes on two busy cores (README, quick start). Apply on top of the defaults with
#   snakemake --cores 2 --configfile workflow/configs/ci.yaml --directory "$(mktemp -d)"
# Its numbers are NOT expected to reproduce the paper (50 spheres, 8 periods): it checks that
# every stage runs; the claims table reports what such a run can and cannot decide.

results_dir: results

run_defaults:
  N: 50                         # spheres per run (the paper: 500)
  integrator:
    scheme: implicit            # overdamped scheme with adaptive steps
    tolerance: 0.1              # displacement budget per step (default 0.5)
    dt_max: 0.01
  samples_per_period: 50        # enough for the viscosity projections (>= 8)
  samples_per_strain: 50

sweeps:
  oscillatory:
    phi: [0.4, 0.5]
    gamma0: [0.05]
    Sr: [0.03, 0.1, 0.3, 1.0, 3.0, 10.0, 100.0]  # >= 5 distinct: the Sr_c fit needs 3 + 2
    periods: 8                  # >= 6 after the transient cut, as the diffusivity fit needs
    seeds: [1]
  steady:
    phi: [0.4]
    Sr: [0.1, 1.0, 100.0]       # three Sr for the rate-dependence slope
    strain: 3.0
    seeds: [1]

analysis:
  microstructure_phi: [0.4, 0.5]
  budget_phi: 0.4
  n_boot: 200                   # bootstrap resamples of the two-regime fits (default 1000)
  seed: 0

figures:
  formats: [pdf, png]
  dpi: 120

run_length:                     # Fig. 6 at CI size: onsets within tens of periods at Sr <= 0.2
  N: 50
  gamma0: [0.05, 0.1]
  Sr: [0.05, 0.1, 0.2]
  amplitude_Sr: [0.1]
  cap_periods_per_Sr: 600
  min_periods: 40
  control_periods: 10
