$schema: "https://json-schema.org/draft/2020-12/schema"
title: sheared experimental-data manifest
description: >
  Lists every rheometer export of a data folder with the metadata of its sample. The metadata
  come only from here, never from file names. Paths are relative to the folder holding the
  manifest. SI units throughout, except temperatures in degrees Celsius.
type: object
additionalProperties: false
required: [manifest_version, exports]
properties:
  manifest_version:
    type: integer
    enum: [1]
    description: Version of this manifest layout.
    default: 1
  description:
    type: string
    maxLength: 2000
    description: What the data set is and where it comes from.
    default: ""
  data_label:
    type: string
    maxLength: 200
    description: >
      Label carried by every product (and figure panel) made from the synthetic entries of this
      manifest.
    default: "synthetic demonstration data, not the seed paper's measurements"
  export_patterns:
    type: array
    description: >
      Glob patterns (relative to the manifest's folder) of the files that are exports. Every
      file matching one of them must have an entry, so no export is forgotten silently.
    minItems: 0
    uniqueItems: true
    items: {type: string, pattern: "^[A-Za-z0-9_.*?/\\[\\]-]+$"}
    default: ["*.txt", "*.csv", "*.tsv"]
  exports:
    type: array
    description: One entry per export file.
    minItems: 0
    items:
      type: object
      additionalProperties: false
      required: [file, sample, phi, eta0, temperature, particle_radius]
      properties:
        file:
          type: string
          pattern: "^[A-Za-z0-9_][A-Za-z0-9_ .,()+-]*(/[A-Za-z0-9_][A-Za-z0-9_ .,()+-]*)*$"
          description: Export file, relative to the manifest's folder (no '..', no absolute path).
        sample:
          type: string
          minLength: 1
          maxLength: 200
          description: Sample name or description.
        phi:
          type: number
          exclusiveMinimum: 0.0
          maximum: 0.74
          description: Particle volume fraction (a fraction, 0.4 for 40%).
        eta0:
          type: number
          exclusiveMinimum: 0.0
          maximum: 1.0e+6
          description: Viscosity of the suspending fluid at the test temperature, Pa s.
        temperature:
          type: number
          minimum: -150.0
          maximum: 600.0
          description: Nominal test temperature, degrees Celsius.
        particle_radius:
          type: number
          exclusiveMinimum: 0.0
          maximum: 0.01
          description: Mean particle radius a, m (7.7e-6 for the seed paper's spheres).
        protocol:
          type: string
          enum: [auto, oscillation, steady_shear]
          description: >
            What the steps are. 'auto' classifies each step from its columns (oscillation if it
            has oscillation strain or moduli, steady shear if it has a shear rate and a
            viscosity or stress); otherwise every selected step must carry the columns of that
            protocol.
          default: auto
        layout:
          type: string
          enum: [auto, trios5, trios4, csv]
          description: Export layout; 'auto' detects it from the content.
          default: auto
        steps:
          type: array
          description: Names of the steps to use; empty means every step.
          minItems: 0
          uniqueItems: true
          items: {type: string, minLength: 1, maxLength: 300}
          default: []
        synthetic:
          type: boolean
          description: >
            True for synthetic demonstration data; its products carry the data_label.
          default: false
        notes:
          type: string
          maxLength: 2000
          description: Free-text notes (preparation, pre-shear, repeats).
          default: ""
