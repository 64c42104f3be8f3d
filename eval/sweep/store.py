"""A sweep's folder: its grid, one result file per cell, one report per failed cell.

Layout: ``grid.json`` (the cells), ``cells/KEY.json`` (``cell.CELL_SCHEMA``, written
atomically as each result arrives), ``failed/KEY.json`` (the cell's config and traceback),
then ``sweep.json``, the figure and ``report.md``. The folder carries ifc-bench's marker;
one made by another grid, or holding files ifc-bench did not make, is refused.
"""

from __future__ import annotations

import json
from pathlib import Path

from ..files import write_json_atomic
from ..output import MARKER, OutputError, check_writable, claim
from .cell import CELL_SCHEMA
from .grid import Cell, Grid, stored_grid

__all__ = ["SweepFolder"]


class SweepFolder:
    """The folder ``path`` of ``grid``'s sweep, created or resumed (``OutputError`` if it is
    another grid's, or not ifc-bench's). With ``create=False`` a new folder is only checked,
    and ``create()`` makes it: ``run_sweep`` does so once its cluster answers."""

    def __init__(self, path, grid: Grid, create=True):
        self.path, self.grid = Path(path), grid
        check_writable(self.path, folder=True)
        grid_file = self.path / "grid.json"
        self.resumed = self.path.is_dir() and any(self.path.iterdir())
        if self.resumed:
            if not (self.path / MARKER).is_file():
                raise OutputError(f"--out: {self.path} holds files ifc-bench did not make; "
                                  f"expected a missing path, an empty folder or a sweep folder")
            if not grid_file.is_file():
                raise OutputError(f"--out: {self.path} is an ifc-bench folder but not a sweep "
                                  f"(no grid.json); expected a new --out")
            stored = stored_grid(json.loads(grid_file.read_text()))
            if stored != grid.as_dict():
                raise OutputError(
                    f"--out: {self.path} holds another grid's sweep ({len(stored['cells'])} "
                    f"cells, preset {stored['preset']}), not these {len(grid.cells)} cells; "
                    f"expected the same options to resume it, or a new --out")
        if create:
            self.create()

    def create(self):
        """Make a new folder (marker, grid.json) and its cells/; a resumed one has them."""
        if not self.resumed:
            claim(self.path)
            write_json_atomic(self.path / "grid.json", self.grid.as_dict())
        (self.path / "cells").mkdir(exist_ok=True)

    def clean(self):
        """Remove the temporaries of writes that a killed client left (hold the lock)."""
        for temporary in (self.path / "cells").glob("*.tmp"):
            temporary.unlink(missing_ok=True)

    def cell_path(self, key) -> Path:
        return self.path / "cells" / f"{key}.json"

    def failure_path(self, key) -> Path:
        return self.path / "failed" / f"{key}.json"

    def done(self) -> dict:
        """Key → record of every cell of the grid already computed (a complete file)."""
        out = {}
        for cell in self.grid.cells:
            path = self.cell_path(cell.key)
            if path.is_file():
                record = json.loads(path.read_text())
                if record.get("schema") == CELL_SCHEMA and (Cell.stored(record["cell"])
                                                          == cell.as_dict()):
                    out[cell.key] = record
        return out

    def missing(self):
        """The cells still to compute, in grid order."""
        done = self.done()
        return [cell for cell in self.grid.cells if cell.key not in done]

    def write(self, outcome):
        """Store one ``compute_cell`` outcome: its record, or its failure report."""
        key = outcome["key"]
        if outcome["ok"]:
            write_json_atomic(self.cell_path(key), outcome["record"])
            self.failure_path(key).unlink(missing_ok=True)
        else:
            write_json_atomic(self.failure_path(key),
                              {k: outcome[k] for k in ("key", "cell", "error", "traceback")})
