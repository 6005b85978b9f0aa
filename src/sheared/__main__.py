"""``python -m sheared`` runs the command line."""

import sys

from sheared.cli import main

sys.exit(main())
