"""Experimental data: rheometer exports (TA Instruments TRIOS, CSV), their manifest and the
derived datasets.

* :mod:`~sheared.experiments.trios` reads TRIOS 5 / TRIOS 4 text exports and bracketed-unit
  CSV tables, converting every column to SI and checking the rheometric identities;
* :mod:`~sheared.experiments.units` parses units;
* :mod:`~sheared.experiments.manifest` loads and checks ``data/experiments/manifest.yaml``;
* :mod:`~sheared.experiments.derive` makes the oscillatory, master-curve and steady-shear
  products (``sheared ingest``);
* Fig. 1 is drawn from them by :mod:`sheared.figures.fig1` (``sheared figure fig1``).

The defaults below are shared by the modules and the command line; they live here so that
registering the subcommands imports nothing heavy.
"""

#: Relative tolerance of the identity checks. TRIOS stores single-precision values, so the
#: identities hold to ~1e-7 on genuine files; 1e-3 leaves room for rounded re-exports.
DEFAULT_RTOL = 1e-3
#: Steady-state window of the master curve: the last fraction of a time sweep's gamma_tot.
DEFAULT_LAST_FRACTION = 0.2
#: Fewest points in that window.
DEFAULT_MIN_POINTS = 3
#: Label of every product and figure panel made from synthetic demonstration data.
SYNTHETIC_LABEL = "synthetic demonstration data, not the seed paper's measurements"
