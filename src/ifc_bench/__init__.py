"""ifc-bench: one import namespace for the benchmark's four packages.

``ifc_bench.ifc`` (the algorithms, numpy/scipy only), ``ifc_bench.envs`` (the MuJoCo body and
its gymnasium envs), ``ifc_bench.eval`` (the ``ifc-bench`` command) and ``ifc_bench.assets``
(the MJCF models). In the repository they are the top-level folders ``ifc/``, ``envs/``,
``eval/`` and ``assets/``; ``pyproject.toml`` maps each under this package, so that an
installed ``envs`` or ``eval`` of someone else's is never shadowed, nor shadows ours.

Importing this package imports none of them (in particular not MuJoCo). ``main``, the
``ifc-bench`` script's entry point, imports the command line when it is called: the processes
that command spawns run the script again, without calling it, and so import only what their
tasks need (``eval.processes``).
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("ifc-bench")
except PackageNotFoundError:  # a source tree on sys.path, not installed
    __version__ = "0+unknown"

__all__ = ["__version__", "main"]


def main(argv=None):
    """The ``ifc-bench`` command line (``eval.cli.main``); returns the exit code."""
    from ifc_bench.eval.cli import main as cli_main
    return cli_main(argv)
