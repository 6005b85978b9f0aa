$schema: "https://json-schema.org/draft/2020-12/schema"
title: sheared workflow configuration
description: >
  Configuration of the sheared reproduction workflow. Every key has a type, a range or enum,
  a description and a default; unknown keys are errors. Lengths are in units of the small-sphere
  radius a_1, times in units of 1/gdot_ref (gdot_ref = gamma0*omega in oscillation, gdot in
  steady shear), stresses in units of mu*gdot_ref.
type: object
additionalProperties: false
properties:
  results_dir:
    type: string
    pattern: "^[A-Za-z0-9_./-]+$"
    description: Folder (relative to the working directory) that receives every product.
    default: results

  run_defaults:
    type: object
    additionalProperties: false
    description: Model and numerical parameters shared by every simulation of the sweeps.
    default: {}
    properties:
      N:
        type: integer
        minimum: 2
        maximum: 100000
        description: Number of spheres per run.
        default: 500
      size_ratio:
        type: number
        minimum: 1.0
        maximum: 10.0
        description: Radius ratio a_2/a_1 of the bidisperse packing.
        default: 1.4
      volume_ratio:
        type: number
        minimum: 0.0
        maximum: 100.0
        description: Volume-fraction ratio phi_2/phi_1 of large to small spheres (1 = equal volumes).
        default: 1.0
      packing_min_gap:
        type: number
        minimum: 0.0
        maximum: 0.5
        description: >
          Smallest surface gap (a_1) of the random initial packings. The authors' seeds have none
          below 0.012; 1e-3 leaves hundreds of pairs inside the attraction range eps = 3.2e-3.
        default: 0.01
      mu_c:
        type: number
        minimum: 0.0
        maximum: 10.0
        description: Coulomb friction coefficient (0 = frictionless).
        default: 0.5
      stiffness:
        type: number
        exclusiveMinimum: 0.0
        maximum: 1.0e+12
        description: >
          Normal contact stiffness relative to the viscous force scale,
          k_n / (6 pi mu a_1 gdot_ref). The authors' k_n = 1e4 at gdot_ref = 0.005 gives 1.061e5.
        default: 106103.29
      kt_over_kn:
        type: number
        minimum: 0.0
        maximum: 10.0
        description: Tangential to normal contact stiffness ratio k_t/k_n.
        default: 0.2857142857142857
      h_inner:
        type: number
        exclusiveMinimum: 0.0
        maximum: 0.1
        description: Inner lubrication cutoff (gap, units of a_1) below which the resistance saturates.
        default: 0.001
      h_outer:
        type: number
        exclusiveMinimum: 0.0
        maximum: 1.0
        description: Outer cutoff (gap, units of a_1) of lubrication and van der Waals attraction.
        default: 0.2
      eps2:
        type: number
        exclusiveMinimum: 0.0
        maximum: 0.01
        description: Square of the van der Waals regularisation length eps, in units of a_1^2.
        default: 1.0e-5
      integrator:
        type: object
        additionalProperties: false
        description: Time integration of every run (see the run schema for the full list).
        default: {}
        properties:
          scheme:
            type: string
            enum: [implicit, verlet]
            description: >
              implicit = overdamped scheme with implicit contact springs and adaptive steps
              (the workhorse); verlet = the small-inertia explicit reference scheme.
            default: implicit
          tolerance:
            type: number
            exclusiveMinimum: 0.0
            maximum: 1.0
            description: Displacement budget per step of the implicit scheme (fraction of a_1 and of the gap).
            default: 0.5
          cg_tolerance:
            type: number
            exclusiveMinimum: 0.0
            maximum: 0.01
            description: Relative residual of the conjugate-gradient solves of the implicit scheme.
            default: 1.0e-5
          dt_max:
            type: number
            exclusiveMinimum: 0.0
            maximum: 1.0
            description: Largest step of the implicit scheme, units of 1/gdot_ref.
            default: 0.0035
          dt:
            type: number
            exclusiveMinimum: 0.0
            maximum: 0.1
            description: Fixed step of the verlet scheme, units of 1/gdot_ref.
            default: 1.0e-6
          St:
            type: number
            exclusiveMinimum: 0.0
            maximum: 1.0
            description: Stokes number of the verlet scheme.
            default: 0.005
      samples_per_period:
        type: integer
        minimum: 8
        maximum: 100000
        description: Stress samples per oscillation period.
        default: 50
      samples_per_strain:
        type: integer
        minimum: 1
        maximum: 100000
        description: Stress samples per unit strain in steady shear.
        default: 100

  sweeps:
    type: object
    additionalProperties: false
    description: Parameter sweeps; every combination of the listed values is one simulation.
    default: {}
    properties:
      oscillatory:
        type: object
        additionalProperties: false
        description: Oscillatory-shear runs, gamma(t) = gamma0 sin(omega t).
        default: {}
        properties:
          phi:
            type: array
            description: Volume fractions.
            minItems: 0
            items: {type: number, exclusiveMinimum: 0.0, maximum: 0.55}
            default: [0.4, 0.5]
          gamma0:
            type: array
            description: Strain amplitudes.
            minItems: 0
            items: {type: number, exclusiveMinimum: 0.0, maximum: 10.0}
            default: [0.05]
          Sr:
            type: array
            description: >
              Characteristic rates Sr = 6 mu eps^2 a_1 gamma0 omega / A (varied through A at fixed
              gamma0*omega, so stiffness and St stay fixed).
            minItems: 0
            items: {type: number, exclusiveMinimum: 0.0, maximum: 1.0e+9}
            default: [1.0, 10.0, 100.0, 1000.0]
          periods:
            type: integer
            minimum: 1
            maximum: 100000
            description: Number of oscillation periods per run.
            default: 20
          seeds:
            type: array
            description: Random seeds of the initial packings (one run per seed).
            minItems: 1
            items: {type: integer, minimum: 0, maximum: 4294967295}
            default: [1]
      steady:
        type: object
        additionalProperties: false
        description: Steady-shear runs at constant rate gdot.
        default: {}
        properties:
          phi:
            type: array
            description: Volume fractions.
            minItems: 0
            items: {type: number, exclusiveMinimum: 0.0, maximum: 0.55}
            default: [0.4]
          Sr:
            type: array
            description: Characteristic rates Sr = 12 pi mu eps^2 a_1 gdot / A in steady shear.
            minItems: 0
            items: {type: number, exclusiveMinimum: 0.0, maximum: 1.0e+9}
            default: [1.0, 100.0]
          strain:
            type: number
            exclusiveMinimum: 0.0
            maximum: 1.0e+5
            description: Total applied strain per run.
            default: 5.0
          seeds:
            type: array
            description: Random seeds of the initial packings (one run per seed).
            minItems: 1
            items: {type: integer, minimum: 0, maximum: 4294967295}
            default: [1]

  experiments:
    type: object
    additionalProperties: false
    description: Rheometer data.
    default: {}
    properties:
      manifest:
        type: string
        pattern: "^[A-Za-z0-9_./-]+\\.ya?ml$"
        description: Manifest (YAML) listing each instrument export with its sample metadata.
        default: data/experiments/manifest.yaml
      last_fraction:
        type: number
        exclusiveMinimum: 0.0
        maximum: 1.0
        description: >
          Steady-state window of the master curve: the last fraction of each time sweep's
          accumulated strain (its last cycles) over which eta*_R is averaged.
        default: 0.2
      min_points:
        type: integer
        minimum: 1
        maximum: 1000
        description: Fewest points in that steady-state window (the last points otherwise).
        default: 3
      identity_rtol:
        type: number
        exclusiveMinimum: 0.0
        maximum: 0.5
        description: >
          Relative tolerance of the identity checks on load (|G*|, eta*, eta', strain rate);
          a violation warns, naming the file and row.
        default: 0.001

  analysis:
    type: object
    additionalProperties: false
    description: Aggregation of the runs and the fits behind Figs. 2-5 and the claims table.
    default: {}
    properties:
      microstructure_phi:
        type: array
        description: >
          Volume fractions of the oscillatory runs that feed Fig. 4 and the microstructure
          claims (diffusivity, active fraction, clusters, snapshot). Only these runs record
          stroboscopic positions and contacts; each must be listed in sweeps.oscillatory.phi.
        minItems: 1
        items: {type: number, exclusiveMinimum: 0.0, maximum: 0.55}
        default: [0.4, 0.5]
      budget_phi:
        type: number
        exclusiveMinimum: 0.0
        maximum: 0.55
        description: >
          Volume fraction of the stress-budget cases of Fig. 3 (every oscillatory and steady run
          at it; the paper shows phi = 0.4). Must be in one of the sweeps.
        default: 0.4
      n_boot:
        type: integer
        minimum: 20
        maximum: 100000
        description: Bootstrap resamples of the two-regime fits (Sr_c, experimental onset).
        default: 1000
      seed:
        type: integer
        minimum: 0
        maximum: 4294967295
        description: Seed of the bootstrap resampling of the fits.
        default: 0

  figures:
    type: object
    additionalProperties: false
    description: Figure output.
    default: {}
    properties:
      formats:
        type: array
        description: File formats written for every figure.
        minItems: 1
        uniqueItems: true
        items: {type: string, enum: [pdf, png, svg]}
        default: [pdf, png]
      dpi:
        type: integer
        minimum: 50
        maximum: 1200
        description: Resolution of raster (PNG) output.
        default: 200
      pn_fit:
        type: object
        additionalProperties: false
        description: >-
          When Fig. 4c draws the fitted P(n) power law; otherwise the panel says that there
          are too few clusters to fit.
        default: {}
        properties:
          min_decades:
            type: number
            minimum: 0
            maximum: 6
            description: Fewest decades in n the cluster sizes must span (log10 n_max/n_min).
            default: 1.0
          min_sizes:
            type: integer
            minimum: 2
            maximum: 1000
            description: Fewest distinct cluster sizes.
            default: 4
