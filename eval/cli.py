"""The ``ifc-bench`` command line."""

import sys


def main(argv=None):
    """Entry point of ``ifc-bench``."""
    print("ifc-bench: the reproduction is not implemented yet", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
