run_defaults:
  N: 50
