$schema: "https://json-schema.org/draft/2020-12/schema"
title: sheared run configuration
description: >
  One simulation, in dimensionless groups. Lengths in a_1 (small-sphere radius), times in
  1/gdot_ref (gdot_ref = gamma0*omega in oscillation, gdot in steady shear). See
  docs/parameters.md for the mapping to code units.
type: object
additionalProperties: false
properties:
  protocol:
    type: string
    enum: [oscillatory, steady]
    description: Oscillatory shear gamma(t) = gamma0 sin(omega t), or steady shear at rate gdot.
    default: oscillatory
  phi:
    type: number
    exclusiveMinimum: 0.0
    maximum: 0.58
    description: Solid volume fraction.
    default: 0.4
  N:
    type: integer
    minimum: 2
    maximum: 1000000
    description: Number of spheres.
    default: 500
  size_ratio:
    type: number
    minimum: 1.0
    maximum: 10.0
    description: Radius ratio a_2/a_1.
    default: 1.4
  volume_ratio:
    type: number
    minimum: 0.0
    maximum: 100.0
    description: Volume-fraction ratio phi_2/phi_1 (1 = equal volumes).
    default: 1.0
  gamma0:
    type: number
    exclusiveMinimum: 0.0
    maximum: 100.0
    description: Strain amplitude (oscillatory protocol only).
    default: 0.05
  Sr:
    description: >
      Characteristic rate (hydrodynamic over peak van der Waals stress). Oscillatory:
      Sr = 6 mu eps^2 a_1 gamma0 omega / A. Steady: Sr = 12 pi mu eps^2 a_1 gdot / A.
      "inf" switches the attraction off (A = 0).
    oneOf:
      - {type: number, exclusiveMinimum: 0.0, maximum: 1.0e+12}
      - {type: string, enum: [inf]}
    type: [number, string]
    default: 100.0
  mu_c:
    type: number
    minimum: 0.0
    maximum: 10.0
    description: Coulomb friction coefficient (0 = frictionless; the tangential spring is off).
    default: 0.5
  stiffness:
    type: number
    exclusiveMinimum: 0.0
    maximum: 1.0e+12
    description: k_n / (6 pi mu a_1 gdot_ref). The authors' k_n = 1e4 at gdot_ref = 0.005 gives 1.061e5.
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
    description: Inner lubrication cutoff (gap / a_1); resistances saturate below it.
    default: 0.001
  h_outer:
    type: number
    exclusiveMinimum: 0.0
    maximum: 1.0
    description: Outer cutoff (gap / a_1) of lubrication and van der Waals attraction.
    default: 0.2
  lubrication_taper:
    type: number
    minimum: 0.0
    maximum: 0.2
    description: >
      Width (a_1), centred on h_outer, over which the lubrication resistances fall smoothly
      (half cosine) to zero. 0 = the authors' plain truncation, a jump at h_outer. The
      trapezoidal stepper needs a continuous cutoff to be time-symmetric (docs/integrators.md).
      van der Waals attraction stays truncated at h_outer.
    default: 0.0
  eps2:
    type: number
    exclusiveMinimum: 0.0
    maximum: 0.01
    description: Squared van der Waals regularisation length, eps^2 / a_1^2.
    default: 1.0e-5
  interactions:
    type: object
    additionalProperties: false
    description: Switches for each pair interaction (a switched-off one is never evaluated).
    default: {}
    properties:
      lubrication:
        type: boolean
        description: Pairwise lubrication.
        default: true
      contact:
        type: boolean
        description: Contact springs (normal, and tangential when mu_c > 0).
        default: true
  integrator:
    type: object
    additionalProperties: false
    description: Time integration.
    default: {}
    properties:
      scheme:
        type: string
        enum: [implicit, implicit_inertial, verlet]
        description: >
          implicit (the default, and the workflow's) = the overdamped (St -> 0) scheme with
          implicit contact springs and equal steps of at most dt_max per sampling interval
          (dt_max, dt_min, tolerance, cg_tolerance); implicit_inertial = the same scheme with
          particle inertia at Stokes number St (backward-Euler velocities, trapezoidal
          positions; docs/integrators.md gives its St range and accuracy); verlet = the small-inertia explicit
          reference scheme of docs/model.md (fixed dt, Stokes number St), at the same error
          about 90 times slower in oscillation and 25 times in steady shear (README,
          "Measured speed and accuracy").
        default: implicit
      St:
        type: number
        exclusiveMinimum: 0.0
        maximum: 1.0
        description: >
          Stokes number rho gdot_ref a_1^2 / mu of the inertial schemes, verlet and
          implicit_inertial (authors 0.005).
        default: 0.005
      dt:
        type: number
        exclusiveMinimum: 0.0
        maximum: 0.1
        description: >
          Largest time step, units of 1/gdot_ref (authors: 2e-4 at gdot_ref = 0.005, i.e. 1e-6).
          The step actually used is shortened so that whole steps land on every sampling instant.
        default: 1.0e-6
      dt_max:
        type: number
        exclusiveMinimum: 0.0
        maximum: 1.0
        description: >
          Largest step of the implicit scheme, units of 1/gdot_ref (strain per step at the
          peak rate). In an absorbing state uniform steps of 0.0063 strain make a first
          spurious contact after 26 periods, 0.0031 after 222 (benchmarks/irreversibility_floor.py);
          0.05 also lags the load of a pressed contact sixfold (tests/test_integrators.py).
        default: 0.0035
      dt_min:
        type: number
        exclusiveMinimum: 0.0
        maximum: 0.01
        description: Smallest step of the implicit scheme; needing a shorter one is an error.
        default: 1.0e-9
      tolerance:
        type: number
        exclusiveMinimum: 0.0
        maximum: 1.0
        description: >
          Displacement budget of the implicit scheme per step: non-affine displacement
          <= tolerance * a_1 and gap closure <= tolerance * max(h, h_inner). The default is the
          cheapest setting within 1% of the converged eta' in benchmarks/work_precision.py.
        default: 0.5
      cg_tolerance:
        type: number
        exclusiveMinimum: 0.0
        maximum: 0.01
        description: >
          Relative residual at which the conjugate-gradient solve stops (chosen by
          benchmarks/work_precision.py).
        default: 1.0e-5
      preconditioner:
        type: string
        enum: [incomplete_cholesky, block_jacobi]
        description: >
          Preconditioner of the conjugate-gradient solve (refactored as preconditioner_refresh
          says):
          incomplete_cholesky = block incomplete Cholesky over the pair pattern (6x6 blocks;
          falls back to block_jacobi for a step where it breaks down); block_jacobi = the 6x6
          diagonal blocks only. Both solve to cg_tolerance; they differ in cost
          (benchmarks/linear_solvers.py, docs/integrators.md).
        default: incomplete_cholesky
      preconditioner_refresh:
        type: string
        enum: [contact_solves, step]
        description: >
          implicit: when the preconditioner is refactored. step = once per step, at its first
          stage; contact_solves = also at every further solve of a stage with contacts, whose
          springs (dt k_n, dt k_t) are the stiffest terms of the matrix and are switched on and
          off by the active-set sweeps. Measured on contact-rich states: 2.3 times less CPU at
          N = 500 with 230 contacts, 1.7 times at N = 100 with 5 (docs/integrators.md).
          Contact-free solves are the same either way.
        default: contact_solves
      lazy_preconditioner:
        type: boolean
        description: >
          implicit: a refactoring that preconditioner_refresh asks for waits until a solve of
          the step needs a CG iteration, and is then built from that solve's matrix. With the
          trapezoidal stepper's period recall most solves start converged and need none, so
          most factorisations, a fifth of an idle step, are never built (docs/integrators.md).
          false = factor at once, as before 2026-12-24. Either way CG solves to cg_tolerance.
        default: true
      predict_slides:
        type: boolean
        description: >
          Experimental, off by default: start each stage's contact active set with the
          contacts whose trial tangential force at the warm-start velocities exceeds the
          Coulomb limit as sliding (a first check may return them to sticking). It saves the
          second solve of most stages with sliding contacts (1.2 times less CPU), but the
          Coulomb force then points along the trial force at the warm start, and that costs
          accuracy: eta' 0.65% and MSD +109% against Verlet, instead of 0.09% and +17%
          (docs/integrators.md).
        default: false
      stepper:
        type: string
        enum: [heun, trapezoidal]
        description: >
          implicit: heun = predictor-corrector, two solves per step; trapezoidal = the corrector
          iterated to the trapezoidal rule's fixed point, time-symmetric, so an absorbing state
          does not creep (docs/integrators.md; use it with lubrication_taper > 0).
        default: heun
      fp_tolerance:
        type: number
        exclusiveMinimum: 0.0
        maximum: 0.01
        description: >
          trapezoidal: position change (a_1) at which the corrector iteration stops; what is
          left is a creep of up to this much per step.
        default: 1.0e-11
      fp_max_iterations:
        type: integer
        minimum: 1
        maximum: 100
        description: "trapezoidal: most extra corrector solves per step."
        default: 30
      fp_anderson_depth:
        type: integer
        minimum: 0
        maximum: 10
        description: >
          trapezoidal: earlier iterates combined by Anderson acceleration of the corrector
          iteration (0 = plain fixed-point iteration).
        default: 3
      recall_period:
        type: boolean
        description: >
          trapezoidal, oscillatory: start the corrector iteration of each contact-free step
          from the same step of the last simulated period (its end point and velocities),
          which a near-periodic state repeats to within its drift, instead of the Euler
          predictor. Fewer and cheaper solves to the same fixed point: the result changes
          only within fp_tolerance and cg_tolerance (docs/integrators.md).
        default: true
      fp_stall_iterations:
        type: integer
        minimum: 0
        maximum: 100
        description: >
          trapezoidal: stop the corrector iteration after this many extra solves that did not
          halve the smallest position change so far (0 = only fp_max_iterations stops it).
          Frictional contacts can make the iteration stagnate; such a step counts as
          unconverged (fp_unconverged), as one that reaches fp_max_iterations does
          (docs/integrators.md, "Contact-rich steps").
        default: 3
      fp_contact_steps:
        type: string
        enum: [iterate, heun]
        description: >
          trapezoidal: what a step that starts with a contact does. iterate: the corrector
          iteration, as in every other step; heun: Heun's single corrector, no iteration.
          Contacts make a step irreversible, so the iteration buys no symmetry there, and
          with friction it stalls (docs/integrators.md). heun measured 3.7 times cheaper in
          contact-rich states, with eta', f_a and contacts within their statistical error
          and as close to a 4-times-finer reference as iterate; contact-free steps, and so
          the creep and the contact onsets, are the same either way.
        default: heun
      skin:
        type: number
        exclusiveMinimum: 0.0
        maximum: 5.0
        description: Neighbour-list skin (a_1) beyond the largest interaction range.
        default: 0.3
      period_skipping:
        type: object
        additionalProperties: false
        description: >
          Envelope following of the stroboscopic map (sheared.envelope, docs/integrators.md):
          in contact-free stretches of an oscillatory implicit run (and, with
          through_contacts, in stretches with a steady contact pattern), one simulated period gives
          the increment Delta of the stroboscopic positions and K periods are extrapolated,
          x += K Delta, with K from an error control; a jump whose check fails is undone.
          Extrapolated periods are flagged in the run file (period_extrapolated) and carry no
          stress or stroboscopic frame. Off by default.
        default: {}
        properties:
          enabled:
            type: boolean
            description: Skip periods (oscillatory protocol, implicit scheme only).
            default: false
          tolerance:
            type: number
            exclusiveMinimum: 0.0
            maximum: 0.01
            description: >
              Largest estimated position error (a_1) of one jump, K (K + 1) / 2 max|x''|,
              x'' the change of the per-period increment per period; a jump whose check
              exceeds it is rejected. The default, 1% of the authors' h_inner, reproduced
              brute force's eta' per period to 1e-4 and its contact onset
              (tests/test_envelope.py, benchmarks/long_runs.py).
            default: 1.0e-5
          max_skip:
            type: integer
            minimum: 1
            maximum: 100000
            description: Most periods extrapolated in one jump.
            default: 64
          min_skip:
            type: integer
            minimum: 1
            maximum: 100000
            description: Fewest periods worth a jump (shorter allowed jumps are simulated).
            default: 2
          gap_fraction:
            type: number
            exclusiveMinimum: 0.0
            maximum: 1.0
            description: >
              A jump closes no tracked pair by more than this fraction of max(h_min, h_inner),
              h_min its smallest gap over the simulated period; untracked pairs by no more than
              this fraction of track_range.
            default: 0.1
          contact_guard:
            type: number
            minimum: 0.0
            maximum: 0.5
            description: >
              Gaps below this (a_1) at any sample or step of a simulated period are near
              contact: a jump may close such a pair by at most near_fraction of its own gap (no
              h_inner floor), from its measured closing per period, and its position error is
              held to gap_fraction of the gap; a pair first seen near contact allows no
              jump. Half the authors' h_inner. For contacts (negative gaps) see
              through_contacts.
            default: 0.0005
          near_fraction:
            type: number
            exclusiveMinimum: 0.0
            maximum: 0.9
            description: >
              A jump closes a pair near contact (below contact_guard) by at most this fraction
              of its own gap, from its measured closing per period (its position error stays
              held to gap_fraction of the gap). Each jump then leaves at least 1 -
              near_fraction of the gap: a pair closing at a steady rate approaches contact in
              geometrically shrinking jumps, about ln(h0/h1)/near_fraction of them from h0 to
              h1, each checked by a simulated period.
            default: 0.1
          track_range:
            type: number
            exclusiveMinimum: 0.0
            maximum: 5.0
            description: Pairs with a stroboscopic gap below this (a_1) are tracked every sample.
            default: 0.5
          settle_periods:
            type: integer
            minimum: 2
            maximum: 100000
            description: >
              Consecutive simulated periods with the same contact pattern (contact-free,
              or steady contacts: through_contacts) before a jump (also after a change of
              pattern or a rejected jump); at least two, for the first curvature estimate.
              Each jump rejected for its error doubles this wait (up to 256 periods) until a
              jump is accepted.
            default: 3
          growth:
            type: number
            minimum: 1.0
            maximum: 10.0
            description: A jump is at most this many times the last accepted one.
            default: 2.0
          through_contacts:
            type: boolean
            description: >
              Allow jumps from periods with contacts whose pattern is known and steady: the
              spheres the kernels saw touch are those of the tracked pairs in contact, and the
              same pairs were in contact in the previous simulated periods (settle_periods of
              them). The jump's position error is then held to gap_fraction of the shallowest
              contact's depth, each contact's depth may change by at most near_fraction of it
              over the jump, and the check period must show the same pattern, else the jump is
              rejected. False: a contact allows no jump at all (the behaviour before
              2026-12-25).
            default: true
  length:
    type: object
    additionalProperties: false
    description: Length of the run.
    default: {}
    properties:
      periods:
        type: integer
        minimum: 1
        maximum: 1000000
        description: Number of oscillation periods (oscillatory protocol).
        default: 2
      strain:
        type: number
        exclusiveMinimum: 0.0
        maximum: 1.0e+6
        description: Total strain (steady protocol).
        default: 1.0
  sampling:
    type: object
    additionalProperties: false
    description: Stress and diagnostics sampling.
    default: {}
    properties:
      per_period:
        type: integer
        minimum: 8
        maximum: 100000
        description: Stress samples per oscillation period (equally spaced, the last at t = kT).
        default: 50
      per_strain:
        type: integer
        minimum: 1
        maximum: 100000
        description: Stress samples per unit strain in steady shear.
        default: 100
  record:
    type: object
    additionalProperties: false
    description: What the run file stores beyond the stress series.
    default: {}
    properties:
      stroboscopic:
        type: boolean
        description: >
          Positions, contact pairs and per-period active flags at stroboscopic instants (needed
          for diffusivity, active fraction and clusters).
        default: true
      frame_strain:
        type: number
        exclusiveMinimum: 0.0
        maximum: 1000.0
        description: Strain between stroboscopic frames in steady shear.
        default: 1.0
  initial:
    type: object
    additionalProperties: false
    description: Initial configuration.
    default: {}
    properties:
      packing:
        type: string
        enum: [random, file]
        description: random = a seeded random packing; file = read a seed file.
        default: random
      file:
        type: string
        pattern: "^.*$"
        description: Seed file (authors' / LF_DEM text format) when packing = file.
        default: ""
      min_gap:
        type: number
        minimum: 0.0
        maximum: 0.5
        description: >
          Smallest surface gap (a_1) of a random packing (sheared.packing.DEFAULT_MIN_GAP; the
          authors' seeds have none below 0.012). With packing = file it records the gap the
          file was made with, for the run's provenance, and is not used.
        default: 0.01
      pre_shear_strain:
        type: integer
        minimum: 0
        maximum: 1000
        description: >
          Oscillatory runs: whole strain units of steady shear at the peak rate gamma0 omega and
          the same Hamaker constant applied to the initial packing before the oscillation
          (0 = none; sheared.preshear). Whole units keep the Lees-Edwards images in register.
        default: 0
  seed:
    type: integer
    minimum: 0
    maximum: 4294967295
    description: Seed of the random packing.
    default: 1
  limits:
    type: object
    additionalProperties: false
    description: Health limits that stop a run.
    default: {}
    properties:
      max_overlap:
        type: number
        exclusiveMinimum: 0.0
        maximum: 1.0
        description: Overlap (a_1) at which the run stops with an error.
        default: 0.1
      large_overlap:
        type: number
        exclusiveMinimum: 0.0
        maximum: 1.0
        description: Overlaps above this (a_1) are counted in n_large_overlaps.
        default: 0.05
      max_neighbours:
        type: integer
        minimum: 4
        maximum: 10000
        description: Capacity of the pair list per particle; exceeding it stops the run.
        default: 40
  checkpoint:
    type: object
    additionalProperties: false
    description: Checkpointing of long runs.
    default: {}
    properties:
      every_seconds:
        type: number
        minimum: 0.0
        maximum: 1.0e+6
        description: Wall-time interval between checkpoints (0 = only by sample count).
        default: 600.0
      every_samples:
        type: integer
        minimum: 0
        maximum: 100000000
        description: Also checkpoint every this many stress samples (0 = off).
        default: 0
  progress:
    type: boolean
    description: Show a progress bar with ETA on stderr.
    default: true
