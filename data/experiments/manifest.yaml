# Manifest of the rheometer exports in this folder (schema: src/sheared/schemas/manifest.schema.yaml).
# Every export (*.txt, *.csv, *.tsv here) needs an entry; the sample metadata come only from here.
# Units: eta0 Pa s, temperature degC, particle_radius m, phi a fraction.
#
# The three files below are synthetic demonstration data, not the seed paper's measurements
# (written by generate_synthetic.py from synthetic_model.yaml; see data/README.md). To use real
# measurements, put the TRIOS exports here, replace these entries with theirs (synthetic: false)
# and re-run `snakemake`: no code change is needed.

manifest_version: 1
description: >
  Synthetic demonstration data set in the TRIOS 5 LIMS layout: steady-rate sweeps and
  oscillatory time sweeps (gamma0 = 0.5 % to 200 %, omega = 5, 50, 200 rad/s) at phi = 20, 30
  and 40 %, mimicking the ARES-G2 tests of Ge, Martone, Brandt & Minale, PRF 6, L101301 (2021).
data_label: "synthetic demonstration data, not the seed paper's measurements"
export_patterns: ["*.txt", "*.csv", "*.tsv"]

exports:
  - file: synthetic_phi20.txt
    sample: "synthetic: phi = 20 % spheres (a = 7.7 um) in a 15.8 Pa s Newtonian fluid"
    phi: 0.20
    eta0: 15.8
    temperature: 21.2
    particle_radius: 7.7e-6
    protocol: auto
    synthetic: true
    notes: steady-rate sweep, then 27 time sweeps each after a 120 s pre-shear at 1 1/s
  - file: synthetic_phi30.txt
    sample: "synthetic: phi = 30 % spheres (a = 7.7 um) in a 15.8 Pa s Newtonian fluid"
    phi: 0.30
    eta0: 15.8
    temperature: 21.2
    particle_radius: 7.7e-6
    protocol: auto
    synthetic: true
    notes: steady-rate sweep, then 27 time sweeps each after a 120 s pre-shear at 1 1/s
  - file: synthetic_phi40.txt
    sample: "synthetic: phi = 40 % spheres (a = 7.7 um) in a 15.8 Pa s Newtonian fluid"
    phi: 0.40
    eta0: 15.8
    temperature: 21.2
    particle_radius: 7.7e-6
    protocol: auto
    synthetic: true
    notes: steady-rate sweep, then 27 time sweeps each after a 120 s pre-shear at 1 1/s
