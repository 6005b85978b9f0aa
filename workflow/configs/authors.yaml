# The authors' protocol (Ge et al. 2021, released HLGD driver; issue 13), as far as the
# OVERDAMPED model goes. For a cluster:
#   snakemake --profile profiles/slurm --configfile workflow/configs/authors.yaml -n   # dry run
#   snakemake --profile profiles/slurm --configfile workflow/configs/authors.yaml
# Estimated cost (an estimate scaled from measured per-period costs, not a measurement of
# this config): `python -m sheared.cost --estimate workflow/configs/authors.yaml`
# (docs/cluster.md quotes its output). Measured costs come after a run from
# `python -m sheared.cost results/benchmarks/rules`.
#
# What carries over from the authors' protocol:
# * run length: their driver runs to step 1.8e9 at dt = 2e-4, omega = 0.1, about 4,800 periods
#   before the restart and 5,700 at the end: 5000 periods here;
# * N = 500 bidisperse spheres (size ratio 1.4, equal volumes), phi = 0.40 and 0.50,
#   gamma0 = 0.05, mu_c = 0.5;
# * the onset runs of Fig. 6 start from the authors' own N = 500 seed (tests/fixtures/seeds).
# What does not (and why):
# * inertia: the authors run St = 0.005 (velocity Verlet). This config stays overdamped (the
#   implicit scheme); an implicit-inertia scheme is another issue's work. TODO: set St here
#   once that scheme lands (issue 13, experiment 3).
# * initial state / pre-shear: the authors start from long restart chains and have a
#   pre-shear option. The run schema (src/sheared/schemas/run.schema.yaml) has NO pre-shear
#   option and the sweeps start from fresh random packings. TODO: add a pre-shear stage to the
#   run schema and set it here (issue 13, experiment 4).
# * numerics: not the authors' explicit steps but the creep-free trapezoidal settings
#   (docs/integrators.md: 50 symmetric steps per period, CG 1e-9, lubrication taper 0.02),
#   whose Sr = inf control creeps 6e-10 a_1 per period, 3e-6 a_1 over 5000 periods: far
#   below the attraction's drift at every Sr of the ladder below (~4e-5/Sr a_1 per period).

run_defaults:
  N: 500
  mu_c: 0.5
  lubrication_taper: 0.02       # continuous lubrication cutoff (the trapezoidal rule needs it)
  integrator:
    scheme: implicit            # overdamped
    stepper: trapezoidal        # time-symmetric: no creep in an absorbing state
    tolerance: 1.0              # one step per sample ...
    dt_max: 0.0062838           # ... 1.0001 x 2 pi gamma0 / 50 at gamma0 = 0.05
    cg_tolerance: 1.0e-9
  samples_per_period: 50

sweeps:
  oscillatory:
    phi: [0.4, 0.5]
    gamma0: [0.05]              # dt_max above is for this amplitude only
    Sr: [0.3, 1.0, 3.0, 10.0, 30.0, 100.0, 300.0, 1000.0]
    periods: 5000               # the authors' run length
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
  compare: ""                   # this config's own onsets are the N = 500 ones
  authors_periods: 5000
