# The authors' protocol (Ge et al. 2021, released HLGD driver; issue 13). For a cluster:
#   snakemake --profile profiles/slurm --configfile workflow/configs/authors.yaml -n   # dry run
#   snakemake --profile profiles/slurm --configfile workflow/configs/authors.yaml
# Cost, measured job by job on the 2-core development machine (benchmarks/workflow_cost.py,
# data/simulations/workflow_cost_authors.json; docs/cluster.md): 10.6-60 core-hours, the
# longest job (an oscillatory run) 0.8-4.3 h, depending on how contact-rich inertia makes the
# runs. `python -m sheared.cost results/benchmarks/rules` gives the actual cost after a run.
#
# What carries over from the authors' protocol:
# * run length: their driver runs to step 1.8e9 at dt = 2e-4, omega = 0.1, about 4,800 periods
#   before the restart and 5,700 at the end: 5000 periods here;
# * N = 500 bidisperse spheres (size ratio 1.4, equal volumes), phi = 0.40 and 0.50,
#   gamma0 = 0.05, mu_c = 0.5;
# * inertia, St = 0.005: measured to matter (benchmarks/inertia_onset.py, data/simulations/
#   inertia_onset.json): from the authors' phi = 0.40 seed the inertial runs make their first
#   contact near period 190 at every Sr (inf, 100, 10), where the overdamped model needs
#   ~240 Sr periods, and only inertia gives a finite D^inf (3.3e-8 a_1^2 per period; the
#   overdamped one sits at the 1e-19 floor, so D/D^inf means nothing there). The sweeps run
#   the implicit_inertial scheme at 100 steps per period with the lubrication taper
#   (docs/integrators.md: eta' within 0.2%, eta'' within 0.5% and the MSD within a few % of
#   Verlet at the authors' dt);
# * the onset runs of Fig. 6 start from the authors' own N = 500 seed (tests/fixtures/seeds)
#   and stay overdamped with the creep-free trapezoidal settings (sheared.onset_runs): they
#   measure the attraction-only onset law, whose Sr = inf control creeps 6e-10 a_1 per period.
# What does not (and why):
# * initial state: the authors start from long restart chains and have a pre-shear option,
#   whose use in the paper's runs is not published; run_defaults.pre_shear_strain (steady
#   shear at the same A before each oscillation) stays 0 here. It matters: after 3 strain
#   units of it the authors' phi = 0.40 seed keeps 60% of its particles in contact every
#   period at Sr = inf, where the fresh seed makes none in 100 periods
#   (data/simulations/pre_shear_partial.json; issue 13, experiment 4).

run_defaults:
  N: 500
  mu_c: 0.5
  pre_shear_strain: 0           # see above
  lubrication_taper: 0.02       # continuous lubrication cutoff (implicit_inertial needs it)
  integrator:
    scheme: implicit_inertial   # the authors' inertia, St = 0.005
    St: 0.005
    stepper: heun
    tolerance: 1.0              # fixed steps ...
    dt_max: 0.0031419           # ... 1.0001 x 2 pi gamma0 / 100 at gamma0 = 0.05
    cg_tolerance: 1.0e-8
  samples_per_period: 50

sweeps:
  oscillatory:
    phi: [0.4, 0.5]
    gamma0: [0.05]              # dt_max above is for this amplitude only
    Sr: [0.3, 1.0, 3.0, 10.0, 30.0, 100.0, 300.0, 1000.0]
    periods: 5000               # the authors' run length
    integrator:                 # the run_defaults above, also for the oscillatory runs (config.yaml
      stepper: heun             #   gives them its creep-free overdamped ladder in
      tolerance: 1.0            #   sweeps.oscillatory.integrator, which would otherwise apply here)
      dt_max: 0.0031419
      cg_tolerance: 1.0e-8
    seeds: [1]
  steady:
    phi: [0.4]
    Sr: [1.0, 10.0, 100.0]
    strain: 50.0
    seeds: [1]

run_length:
  phi: 0.4
  N: 500
  seed_file: tests/fixtures/seeds/D3N500VF0.4Bidi1.4_0.5Cubic_1_.dat   # the authors' seed
  gamma0: [0.05, 0.1]
  Sr: [0.3, 1.0, 3.0, 10.0]     # onsets predicted at ~70-2400 periods (Fig. 6 law)
  amplitude_Sr: [0.3, 1.0]
  cap_periods_per_Sr: 600       # caps 180-6000 periods (Sr = 10: above the authors' length)
  min_periods: 40
  control_periods: 5000         # Sr = inf controls over the authors' whole run length
  period_skipping: true         # brute force's onsets at a fraction of the cost: the onset
                                #   run at Sr = 10 (2,400 periods) took 5 CPU minutes
  compare:                      # this config's own onsets are the phi = 0.40 N = 500 ones;
                                #   shown beside them, each fitted apart: phi = 0.50
    - data/simulations/run_length_phi05_N500.json  # authors' phi = 0.50 seed, N = 500
    - data/simulations/run_length_phi05_N100.json  # a fresh phi = 0.50 N = 100 packing
  authors_periods: 5000
