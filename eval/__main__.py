"""``python -m ifc_bench.eval``: the ``ifc-bench`` command line."""

import sys

from .cli import main

sys.exit(main())
