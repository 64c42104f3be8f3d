"""``python -m eval``: the ``ifc-bench`` command line."""

import sys

from .cli import main

sys.exit(main())
