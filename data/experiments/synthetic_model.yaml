# Parameters of the phenomenological model behind the synthetic demonstration data set
# (synthetic demonstration data, not the seed paper's measurements). The equations are in
# data/README.md; data/experiments/generate_synthetic.py turns this file into TRIOS 5 exports.
# Units: SI, temperatures in degC, strain amplitudes as fractions (0.01 = 1 %).

label: "synthetic demonstration data, not the seed paper's measurements"
seed: 20211001                  # seed of numpy's default_rng (PCG64): the files are deterministic
start_time: "2021-03-01T09:00:00"  # date/time of the first point (the 'Date and time' column)

fluid:
  eta0: 15.8                    # Pa s, solvent viscosity (polyisobutene in the paper)
  temperature: 21.2             # degC, test temperature
particles:
  radius: 7.7e-6                # m, mean particle radius a (mean diameter 15.4 um)
geometry:                       # only used to write a realistic torque column
  cone_diameter: 0.025          # m, 25 mm cone and plate
  cone_angle: 0.04              # rad

volume_fractions: [0.20, 0.30, 0.40]

steady:                         # steady-rate sweep: eta_R = KD(phi), N1 = n1_ratio * stress
  phi_max: 0.58                 # Krieger-Dougherty maximum packing fraction
  intrinsic_viscosity: 2.5      # Einstein coefficient of Krieger-Dougherty
  n1_ratio: {0.2: -0.05, 0.3: -0.10, 0.4: -0.20}  # N1 / shear stress per phi (negative, constant)
  shear_rates: {first: 0.1, last: 30.0, points: 13}  # 1/s, log-spaced
  point_duration: 30.0          # s per steady-state point

oscillation:                    # time sweeps gamma(t) = gamma0 sin(omega t)
  plateau_ratio: 0.8            # rate-independent eta*_R plateau / steady eta_R
  onset_rate: 92.5              # 1/s, r_c: gamma0*omega of the onset (A = 4e-19 J at Sr_c = 100)
  sharpness: 8.0                # n of the smooth crossover [1 + (r_c/r)^n]^(alpha/n)
  alpha: {0.2: 0.10, 0.3: 0.17, 0.4: 0.25}  # power-law exponent below the onset, per phi
  loss_ratio: 0.01              # eta''_R / eta'_R (elastic part about 1 % of the viscous one)
  transient:                    # eta'_R(gamma_tot) = ss * (1 + amplitude exp(-gamma_tot/g_relax))
    amplitude: 0.25             # initial excess over steady state, after the pre-shear
    gamma_relax: 20.0           # g_relax at gamma0 = gamma0_ref (accumulated strain units)
    gamma0_ref: 0.1
    exponent: 0.5               # g_relax = gamma_relax * (gamma0/gamma0_ref)^exponent
  amplitudes: [0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0]  # gamma0 (0.5 % to 200 %)
  angular_frequencies: [5.0, 50.0, 200.0]  # rad/s
  duration: 600.0               # s per time sweep
  points: 16                    # points per time sweep, evenly spaced in time
  preshear: {rate: 1.0, duration: 120.0}  # 1/s and s, steady pre-shear before each time sweep

noise:                          # Gaussian, relative unless stated
  loss_modulus: 0.01            # on G'' (so on eta'_R)
  storage_modulus: 0.05         # on G' (so on eta''_R)
  strain: 0.002                 # on the measured strain amplitude
  viscosity: 0.01               # on the steady-shear viscosity
  n1_absolute: 1.0              # Pa, on N1
  temperature_absolute: 0.02    # degC
