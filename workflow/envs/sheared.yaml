# Software environment of every rule, for `snakemake --sdm conda` (e.g. on a cluster without the
# package installed). The default local run uses the active Python environment instead.
channels:
  - conda-forge
  - nodefaults
dependencies:
  - python>=3.11
  - pip
  - numpy>=1.26
  - scipy>=1.11
  - numba>=0.59
  - xarray>=2024.1
  - netcdf4>=1.6.5
  - matplotlib-base>=3.8
  - pandas>=2.1
  - pyyaml>=6.0
  - jsonschema>=4.20
  - tqdm>=4.66
  - pip:
      - -e ../..
