"""Experimental data: rheometer exports (TA Instruments TRIOS, CSV), their manifest and the
derived datasets.

* :mod:`~sheared.experiments.exports` reads TRIOS 5 / TRIOS 4 text exports and bracketed-unit
  CSV tables (:mod:`~sheared.experiments.export_model` the parsed export,
  :mod:`~sheared.experiments.layouts` the three text layouts,
  :mod:`~sheared.experiments.columns` the conversion of every column to SI,
  :mod:`~sheared.experiments.identities` the rheometric identities checked on load;
  :mod:`~sheared.experiments.trios_writer` writes TRIOS 5 text);
* :mod:`~sheared.experiments.units` parses units;
* :mod:`~sheared.experiments.manifest` loads and checks ``data/experiments/manifest.yaml``;
* :mod:`~sheared.experiments.ingest` makes the products (``sheared ingest``) from the steps
  :mod:`~sheared.experiments.series` selects: :mod:`~sheared.experiments.oscillatory`,
  :mod:`~sheared.experiments.master_curve` and :mod:`~sheared.experiments.steady`, laid out by
  :mod:`~sheared.experiments.product_tables`; :mod:`~sheared.experiments.onset` fits the onset
  of rate dependence on the master curve (``sheared ingest --fit-onset``);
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
