"""A whole sweep: its folder opened or resumed, the missing cells run on Dask, the aggregate."""

from __future__ import annotations

from ..files import write_json_atomic
from ..output import locked
from .aggregate import aggregate
from .engine import connect, run_cells
from .grid import Grid
from .report import write_report
from .store import SweepFolder

__all__ = ["run_sweep"]


def run_sweep(grid: Grid, out, scheduler=None, n_workers=None, progress=None, started=None):
    """Run ``grid``'s missing cells into folder ``out``, then write sweep.json, the figure and
    report.md from every completed cell; returns the engine's ``SweepRun``.

    ``scheduler``: a dask address (else ``DASK_SCHEDULER_ADDRESS``, else a new LocalCluster of
    ``n_workers``). ``started(run_info)``: called once connected, with the counts to say.
    """
    folder = SweepFolder(out, grid, create=False)
    # Connect before a new folder is made: a cluster that does not answer leaves nothing.
    with connect(scheduler, n_workers) if folder.missing() else _nothing() as client:
        folder.create()
        with locked(folder.path):
            folder.clean()
            todo = folder.missing() if client is not None else []
            if started:
                started({"n_cells": len(grid.cells), "n_missing": len(todo),
                         "n_workers": None if client is None else len(
                             client.scheduler_info(n_workers=-1)["workers"])})
            run = run_cells(client, folder, progress) if todo else None
            records = folder.done()
            failed = sorted(path.stem for path in (folder.path / "failed").glob("*.json"))
            sweep = aggregate(grid, records, failed)
            write_json_atomic(folder.path / "sweep.json", sweep)
            write_report(folder.path, sweep)
            if run is not None:
                write_json_atomic(folder.path / "timings.json",
                                  {"wall_s": run.wall_s, "n_workers": run.n_workers,
                                   "compute_s": run.compute_s, "cpu_s": run.cpu_s})
    return run, sweep


class _nothing:
    """No client: every cell is already in the folder."""

    def __enter__(self):
        return None

    def __exit__(self, *exc):
        return False

