"""Sweeps over seeds, noise levels and sizes, each cell one run of the paper's protocol, on Dask.

``grid`` (the cells), ``cell`` (what a worker runs), ``store`` (the folder), ``engine``
(dask.distributed, imported only there), ``aggregate`` (sweep.json), ``report`` (the figure
and report section), ``presets`` (robustness). Importing this package imports no dask.
"""

from .aggregate import aggregate
from .cell import compute_cell, run_cell
from .grid import AXES, Cell, Grid, product_grid, star_grid
from .store import SweepFolder

__all__ = ["AXES", "Cell", "Grid", "product_grid", "star_grid", "compute_cell", "run_cell",
           "SweepFolder", "aggregate"]
