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
    description: >
      Model and numerical parameters shared by every simulation of the sweeps. Each setting is
      the run schema's (src/sheared/schemas/run.schema.yaml, by $ref): its type, range and
      default are written there once.
    default: {}
    properties:
      N: {$ref: "sheared:run.schema.yaml#/properties/N"}
      size_ratio: {$ref: "sheared:run.schema.yaml#/properties/size_ratio"}
      volume_ratio: {$ref: "sheared:run.schema.yaml#/properties/volume_ratio"}
      packing_min_gap:
        $ref: "sheared:run.schema.yaml#/properties/initial/properties/min_gap"
        description: >
          Smallest surface gap (a_1) of the random initial packings (the run schema's
          initial.min_gap). The authors' seeds have none below 0.012; 1e-3 leaves hundreds of
          pairs inside the attraction range eps = 3.2e-3.
      pre_shear_strain:
        $ref: "sheared:run.schema.yaml#/properties/initial/properties/pre_shear_strain"
        description: >
          Whole strain units of steady shear at the same Hamaker constant applied to each
          oscillatory run's initial packing before the oscillation (the run schema's
          initial.pre_shear_strain; 0 = none).
      mu_c: {$ref: "sheared:run.schema.yaml#/properties/mu_c"}
      stiffness: {$ref: "sheared:run.schema.yaml#/properties/stiffness"}
      kt_over_kn: {$ref: "sheared:run.schema.yaml#/properties/kt_over_kn"}
      h_inner: {$ref: "sheared:run.schema.yaml#/properties/h_inner"}
      h_outer: {$ref: "sheared:run.schema.yaml#/properties/h_outer"}
      eps2: {$ref: "sheared:run.schema.yaml#/properties/eps2"}
      lubrication_taper: {$ref: "sheared:run.schema.yaml#/properties/lubrication_taper"}
      integrator:
        type: object
        additionalProperties: false
        description: Time integration of every run (the run schema's integrator).
        default: {}
        properties:
          scheme: {$ref: "sheared:run.schema.yaml#/properties/integrator/properties/scheme"}
          stepper: {$ref: "sheared:run.schema.yaml#/properties/integrator/properties/stepper"}
          tolerance: {$ref: "sheared:run.schema.yaml#/properties/integrator/properties/tolerance"}
          cg_tolerance: {$ref: "sheared:run.schema.yaml#/properties/integrator/properties/cg_tolerance"}
          preconditioner: {$ref: "sheared:run.schema.yaml#/properties/integrator/properties/preconditioner"}
          predict_slides: {$ref: "sheared:run.schema.yaml#/properties/integrator/properties/predict_slides"}
          dt_max: {$ref: "sheared:run.schema.yaml#/properties/integrator/properties/dt_max"}
          dt: {$ref: "sheared:run.schema.yaml#/properties/integrator/properties/dt"}
          St: {$ref: "sheared:run.schema.yaml#/properties/integrator/properties/St"}
      samples_per_period:
        $ref: "sheared:run.schema.yaml#/properties/sampling/properties/per_period"
        description: Stress samples per oscillation period (the run schema's sampling.per_period).
      samples_per_strain:
        $ref: "sheared:run.schema.yaml#/properties/sampling/properties/per_strain"
        description: Stress samples per unit strain in steady shear (the run schema's sampling.per_strain).
      checkpoint:
        description: >
          Checkpointing of every simulation (the run schema's checkpoint). Not set by default,
          and then each run checkpoints every 600 s of wall time. Setting it changes the runs'
          params, so Snakemake reruns them.
        type: object
        additionalProperties: false
        properties:
          every_seconds: {$ref: "sheared:run.schema.yaml#/properties/checkpoint/properties/every_seconds"}
          every_samples: {$ref: "sheared:run.schema.yaml#/properties/checkpoint/properties/every_samples"}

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
          integrator:
            type: object
            additionalProperties: false
            properties:
              scheme: {$ref: "sheared:run.schema.yaml#/properties/integrator/properties/scheme", x-no-default: true}
              stepper: {$ref: "sheared:run.schema.yaml#/properties/integrator/properties/stepper", x-no-default: true}
              tolerance: {$ref: "sheared:run.schema.yaml#/properties/integrator/properties/tolerance", x-no-default: true}
              cg_tolerance: {$ref: "sheared:run.schema.yaml#/properties/integrator/properties/cg_tolerance", x-no-default: true}
              preconditioner: {$ref: "sheared:run.schema.yaml#/properties/integrator/properties/preconditioner", x-no-default: true}
              predict_slides: {$ref: "sheared:run.schema.yaml#/properties/integrator/properties/predict_slides", x-no-default: true}
              dt_max: {$ref: "sheared:run.schema.yaml#/properties/integrator/properties/dt_max", x-no-default: true}
              dt: {$ref: "sheared:run.schema.yaml#/properties/integrator/properties/dt", x-no-default: true}
              St: {$ref: "sheared:run.schema.yaml#/properties/integrator/properties/St", x-no-default: true}
            description: >
              Integrator settings of the oscillatory runs only, over run_defaults.integrator
              (a key set here wins; the others are run_defaults'). No defaults of its own:
              config.yaml puts the creep-free step ladder here, which is specific to an
              oscillation (docs/integrators.md).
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
          integrator:
            type: object
            additionalProperties: false
            properties:
              scheme: {$ref: "sheared:run.schema.yaml#/properties/integrator/properties/scheme", x-no-default: true}
              stepper: {$ref: "sheared:run.schema.yaml#/properties/integrator/properties/stepper", x-no-default: true}
              tolerance: {$ref: "sheared:run.schema.yaml#/properties/integrator/properties/tolerance", x-no-default: true}
              cg_tolerance: {$ref: "sheared:run.schema.yaml#/properties/integrator/properties/cg_tolerance", x-no-default: true}
              preconditioner: {$ref: "sheared:run.schema.yaml#/properties/integrator/properties/preconditioner", x-no-default: true}
              predict_slides: {$ref: "sheared:run.schema.yaml#/properties/integrator/properties/predict_slides", x-no-default: true}
              dt_max: {$ref: "sheared:run.schema.yaml#/properties/integrator/properties/dt_max", x-no-default: true}
              dt: {$ref: "sheared:run.schema.yaml#/properties/integrator/properties/dt", x-no-default: true}
              St: {$ref: "sheared:run.schema.yaml#/properties/integrator/properties/St", x-no-default: true}
            description: >
              Integrator settings of the steady runs only, over run_defaults.integrator (a key
              set here wins; the others are run_defaults'). No defaults of its own.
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

  run_length:
    type: object
    additionalProperties: false
    description: >
      Fig. 6 and the run-length claim (issue 13): overdamped onset runs on a fresh random
      packing that stop a few periods after their first attraction-driven contact, with the
      creep-free trapezoidal numerics (sheared.onset_runs), and the onset-period law fitted
      to them (sheared.analysis.run_length).
    default: {}
    properties:
      phi:
        type: number
        exclusiveMinimum: 0.0
        maximum: 0.55
        description: Volume fraction of the onset runs.
        default: 0.4
      N:
        type: integer
        minimum: 10
        maximum: 100000
        description: Spheres of the onset runs' random packing.
        default: 100
      seed:
        type: integer
        minimum: 0
        maximum: 4294967295
        description: Seed of that packing.
        default: 1
      gamma0:
        type: array
        minItems: 1
        items: {type: number, exclusiveMinimum: 0.0, maximum: 10.0}
        description: >
          Strain amplitudes; the first is the reference (all of Sr), the others run
          amplitude_Sr (the amplitude test: equal periods or equal gamma_tot?).
        default: [0.05, 0.1]
      Sr:
        type: array
        minItems: 1
        items: {type: number, exclusiveMinimum: 0.0, maximum: 1.0e+6}
        description: Sr of the reference-amplitude onset runs.
        default: [0.3, 0.5, 1.0, 2.0]
      amplitude_Sr:
        type: array
        items: {type: number, exclusiveMinimum: 0.0, maximum: 1.0e+6}
        description: Sr of the runs at the other amplitudes.
        default: [0.3, 0.5]
      cap_periods_per_Sr:
        type: number
        exclusiveMinimum: 0.0
        maximum: 1.0e+6
        description: >
          Cap of a run, periods per unit Sr (at every amplitude); a run with no contact by its
          cap is censored.
        default: 600.0
      min_periods:
        type: integer
        minimum: 1
        maximum: 1000000
        description: Smallest cap (periods).
        default: 40
      control_periods:
        type: integer
        minimum: 1
        maximum: 1000000
        description: Length of the Sr = inf control at each amplitude (periods).
        default: 100
      extra_periods:
        type: integer
        minimum: 0
        maximum: 1000
        description: Periods run after the first contact.
        default: 3
      steps_per_period:
        type: integer
        minimum: 4
        maximum: 100000
        description: >
          Symmetric (trapezoidal) steps per period at gamma0 <= 0.05, one per sample; larger
          amplitudes take proportionally more, the same strain per step. 200 (0.157% strain
          per step) puts the first contacts within 6% of 400-800 steps; 50 made them 40-45%
          early at phi = 0.50 (docs/integrators.md, "The ladder's step and the contact onset").
        default: 200
      period_skipping:
        type: boolean
        description: >
          Envelope following of the contact-free periods (integrator.period_skipping, its
          default error control; docs/integrators.md): the onsets as brute force finds them
          (benchmarks/long_runs.py), at a fraction of the cost of the long censored runs.
        default: false
      compare:
        type: [string, array]
        pattern: "^[A-Za-z0-9_./-]*$"
        items:
          type: string
          minLength: 1
          pattern: "^[A-Za-z0-9_./-]+$"
        uniqueItems: true
        description: >
          Onset records shown in Fig. 6 and fitted apart: one file or a list of files
          (relative to the workflow folder; "" or [] for none), each file its own comparison
          group (split further by phi and N if it mixes them), with its own law and Sr_c at
          the authors' run length. By default the committed copies of benchmarks/run_length.py
          at N = 500 on the authors' phi = 0.40 and 0.50 seeds and the phi = 0.50 runs on a
          fresh N = 100 packing (data/simulations/README.md).
        default:
          - data/simulations/run_length_N500.json
          - data/simulations/run_length_phi05_N500.json
          - data/simulations/run_length_phi05_N100.json
      seed_file:
        type: string
        pattern: "^[A-Za-z0-9_./-]*$"
        description: >
          An authors' seed file (relative to the workflow folder) to start the onset runs from
          instead of a random packing ("" = a random packing of N spheres; N must match).
        default: ""
      authors_periods:
        type: integer
        minimum: 1
        maximum: 10000000
        description: The authors' run length (periods) for the claim "Sr_c at the authors' run length".
        default: 5000

  protocol_effects:
    type: object
    additionalProperties: false
    description: >
      What inertia and pre-shear change in the attraction onset (report, "What sets Sr_c";
      issue 13): committed benchmark results read by the rule protocol_effects, not runs of
      the workflow. Paths are relative to the workflow folder; "" for not measured.
    default: {}
    properties:
      inertia:
        type: string
        pattern: "^[A-Za-z0-9_./-]*$"
        description: >
          Result file of benchmarks/inertia_onset.py (inertial against overdamped runs per
          Sr; "" for none).
        default: data/simulations/inertia_long_N100.json
      pre_shear:
        type: string
        pattern: "^[A-Za-z0-9_./-]*$"
        description: >
          Result file of benchmarks/pre_shear.py, or the hand-made partial copy (fresh
          against pre-sheared starts per Sr; "" for none).
        default: data/simulations/pre_shear_N100.json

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
