"""``python -m ifc_bench``: the ``ifc-bench`` command line."""

import sys

from ifc_bench.eval.cli import main

sys.exit(main())
