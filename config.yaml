# Default configuration of the sheared workflow (validated against
# workflow/schemas/config.schema.yaml; unknown keys and out-of-range values stop the run).
# Units: lengths in a_1 (small-sphere radius), times in 1/gdot_ref (gdot_ref = gamma0*omega in
# oscillation, gdot in steady shear), stresses in mu*gdot_ref.

results_dir: results            # every product goes below this folder (never committed)

run_defaults: {}                # model and numerics shared by every run of the sweeps. Each key
                                #   takes the run schema's default (src/sheared/schemas/run.schema.yaml,
                                #   written there once); set one here to change it for every run.
                                #   `sheared check-config config.yaml` prints the values in force:
# N                             spheres per run (366 small + 134 large at 500)
# size_ratio                    a_2 / a_1
# volume_ratio                  phi_2 / phi_1 (1 = equal volumes)
# packing_min_gap               smallest gap of the initial packings (authors' seeds: 0.012)
# pre_shear_strain              whole strain units of steady shear at the same A before each
#                                 oscillation (0 = none; docs/model.md §8)
# mu_c                          Coulomb friction coefficient (0 = frictionless)
# stiffness                     k_n / (6 pi mu a_1 gdot_ref); authors: k_n = 1e4 at gdot_ref = 0.005
# kt_over_kn                    k_t / k_n
# h_inner, h_outer              lubrication cutoffs (gap / a_1); h_outer also cuts van der Waals
# eps2                          van der Waals regularisation eps^2 / a_1^2
# lubrication_taper             width (a_1) of the smooth lubrication cutoff at h_outer (0 = a jump)
# integrator:                   time integration (docs/integrators.md, docs/parameters.md)
#   scheme                      implicit (overdamped, the default) or verlet (explicit reference)
#   stepper                     implicit: heun (default) or trapezoidal (time-symmetric, no creep)
#   tolerance, cg_tolerance     implicit: displacement budget per step; CG relative residual
#   preconditioner              implicit: incomplete_cholesky (default) or block_jacobi
#   predict_slides              implicit: experimental, start each solve with its slides (false)
#   dt_max                      implicit: largest step (1/gdot_ref = strain at the peak rate)
#   dt, St                      verlet: fixed step (1/gdot_ref) and Stokes number
# samples_per_period            stress samples per oscillation period
# samples_per_strain            stress samples per unit strain (steady)
# checkpoint:                   optional: every_seconds (default 600) or every_samples

sweeps:
  oscillatory:                  # gamma(t) = gamma0 sin(omega t); one run per combination
    phi: [0.4, 0.5]             # volume fractions
    gamma0: [0.05]              # strain amplitudes
    Sr: [0.1, 0.3, 1.0, 3.0, 10.0, 30.0, 100.0, 300.0, 1000.0]  # Sr = 6 mu eps^2 a gamma0 omega / A
                                #   (varied through A); >= 3 points each side of Sr_c for its fit
    periods: 80                 # oscillation periods per run. Longer does not fit ~20 minutes here:
                                #   with the creep-free ladder below at 50 steps, 150 periods cost
                                #   66-137 CPU s per run at Sr >= 0.3 (2-4 times that at its 200
                                #   steps since 2026-12-24), but 5-10 s per period in the contact-rich
                                #   Sr = 0.1 runs (README, "The default run's length")
    # integrator:               overrides of run_defaults.integrator for the oscillatory runs only
                                #   (none: run_defaults'); the creep-free ladder would be
                                #   {stepper: trapezoidal, tolerance: 1.0, dt_max: 0.0015709,
                                #   cg_tolerance: 1.0e-9} with run_defaults.lubrication_taper: 0.02
                                #   and samples_per_period: 200
    seeds: [1]                  # packing seeds
  steady:                       # constant shear rate
    phi: [0.4]                  # volume fractions
    Sr: [1.0, 10.0, 100.0]      # Sr = 12 pi mu eps^2 a gdot / A
    strain: 5.0                 # total strain per run
    # integrator:               overrides of run_defaults.integrator for the steady runs, as
                                #   sweeps.oscillatory.integrator (none: run_defaults' settings)
    seeds: [1]                  # packing seeds

experiments:
  manifest: data/experiments/manifest.yaml   # instrument exports and their sample metadata
  last_fraction: 0.2            # master curve: average eta*_R over the last 20% of gamma_tot
  min_points: 3                 # ... over at least this many points
  identity_rtol: 0.001          # tolerance of the |G*|, eta*, eta', strain-rate checks on load

analysis:                       # aggregation over runs and the fits of Figs. 2-5
  microstructure_phi: [0.4, 0.5]  # OS runs at these phi feed Fig. 4; only they record positions/contacts
  budget_phi: 0.4               # Fig. 3: stress budget of the OS and SS runs at this phi
  n_boot: 1000                  # bootstrap resamples of the two-regime fits (Sr_c, experimental onset)
  seed: 0                       # seed of that bootstrap

run_length:                     # Fig. 6, "what sets Sr_c": onset runs that stop at their first
                                #   attraction-driven contact (creep-free trapezoidal numerics,
                                #   sheared.onset_runs; ~5 CPU minutes at N = 100)
  phi: 0.4                      # volume fraction
  N: 100                        # spheres of a fresh random packing (the authors' seed: N = 500,
                                #   benchmarks/run_length.py, compared below)
  seed: 1                       # packing seed
  seed_file: ""                 # or an authors' seed file instead of the packing (authors.yaml)
  gamma0: [0.05, 0.1]           # amplitudes: the reference first, then the amplitude test
                                #   (at 0.2 this packing has contacts every period, attraction
                                #   or not: no onset is defined; benchmarks/run_length.py)
  Sr: [0.3, 0.5, 1.0, 2.0]      # Sr at the reference amplitude
  amplitude_Sr: [0.3, 0.5]      # Sr at the other amplitudes
  cap_periods_per_Sr: 600       # cap of a run: max(min_periods, 600 Sr) periods (censored beyond)
  min_periods: 40               # smallest cap (periods)
  control_periods: 100          # Sr = inf control per amplitude
  extra_periods: 3              # periods run after the first contact
  steps_per_period: 200         # symmetric steps per period at gamma0 = 0.05 (more in proportion
                                #   above): at 50 the phi = 0.50 onsets came 40-45% early, at 200
                                #   they are within 6% of 400-800 (docs/integrators.md)
  period_skipping: true         # envelope following of contact-free periods (docs/integrators.md):
                                #   onsets as brute force finds them (benchmarks/long_runs.py)
  compare:                      # committed onset runs, each file fitted apart ("" or [] for none)
    - data/simulations/run_length_N500.json        # authors' phi = 0.40 seed, N = 500
    - data/simulations/run_length_phi05_N500.json  # authors' phi = 0.50 seed, N = 500
    - data/simulations/run_length_phi05_N100.json  # phi = 0.50, a fresh N = 100 packing
  authors_periods: 5000         # the authors' run length (~4,800-5,700 periods, issue 13)

protocol_effects:               # "What sets Sr_c": inertia and pre-shear, from committed benchmark
                                #   results (data/simulations/README.md; "" = not measured)
  inertia: data/simulations/inertia_long_N100.json  # benchmarks/inertia_onset.py --N 100
                                #   --periods 5000 (400 periods at N = 500: inertia_onset_long.json)
  pre_shear: data/simulations/pre_shear_N100.json  # benchmarks/pre_shear.py --N 100 (the
                                #   hand-made N = 500 partial copy: pre_shear_partial.json)

figures:
  formats: [pdf, png]           # written for every figure
  dpi: 200                      # PNG resolution
  pn_fit:                       # Fig. 4c draws the P(n) power law only if it rests on
    min_decades: 1.0            #   cluster sizes spanning at least this many decades in n
    min_sizes: 4                #   and at least this many distinct sizes
