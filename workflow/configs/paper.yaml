# Paper-fidelity sweep, meant for a cluster (see README, "Running on a cluster"):
#   snakemake --workflow-profile profiles/slurm --configfile workflow/configs/paper.yaml
# The seed paper's sampling: N = 500 bidisperse spheres (size ratio 1.4, equal volumes),
# phi = 0.40 and 0.50, gamma0 = 0.05 to 0.2, Sr over three decades and more, several seeds,
# and enough periods to reach the steady (absorbing or diffusive) state.
run_defaults:
  N: 500                        # spheres per run, as in the paper
  integrator:
    scheme: implicit            # overdamped scheme (the workhorse)
    tolerance: 0.5              # the default: at 200 samples the step is the sampling interval,
                                #   equal and mirror-symmetric; a tighter budget cuts intervals
                                #   unevenly and raises the irreversibility floor
    dt_max: 0.0016              # <= 0.16% strain per step at every gamma0 (the 200 samples of
                                #   gamma0 = 0.05): with 0.31% steps, or with the default CG
                                #   residual 1e-5, an absorbing state makes its first spurious
                                #   contact after 220-470 periods, within the runs below
    cg_tolerance: 1.0e-7        # with 0.16% steps: no contact in 1000 periods, stroboscopic
                                #   MSD 3e-13 a_1^2 per period (docs/integrators.md)
  samples_per_period: 200       # stress samples per period (and steps, at gamma0 = 0.05)
  lubrication_taper: 0.0        # the authors' jump at h_outer (config.yaml's 0.02 is for its
                                #   creep-free stepper)

sweeps:
  oscillatory:
    phi: [0.4, 0.5]             # the paper's two volume fractions
    gamma0: [0.05, 0.1, 0.2]    # the paper's range of amplitudes
    Sr: [0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0, 1000.0]
    periods: 1000               # thousands of strain units for the stroboscopic statistics
    integrator:                 # the run_defaults above, also for the oscillatory runs (config.yaml
      stepper: heun             #   gives them its creep-free ladder in sweeps.oscillatory.integrator,
      tolerance: 0.5            #   which would otherwise apply here too)
      dt_max: 0.0016
      cg_tolerance: 1.0e-7
    seeds: [1, 2, 3]            # independent packings
  steady:
    phi: [0.4, 0.5]             # steady-shear reference
    Sr: [0.1, 1.0, 10.0, 100.0, 1000.0]
    strain: 50.0                # well past the start-up transient
    seeds: [1, 2, 3]
