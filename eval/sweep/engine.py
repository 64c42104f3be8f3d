"""The sweep on dask.distributed: the missing cells submitted, their results stored as they come.

Dask is imported only here, inside the functions, so that nothing else of ifc-bench needs it.
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
import time
import traceback

from .cell import compute_cell
from .store import SweepFolder

__all__ = ["ONE_THREAD", "SweepRun", "dask_available", "local_cluster", "connect",
           "run_cells"]

ONE_THREAD = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
"""The environment of every worker process the engine starts: BLAS pinned to one thread."""


@dataclasses.dataclass
class SweepRun:
    """What one call of ``run_cells`` did."""

    n_cells: int
    n_done_before: int
    ran: list
    """Keys computed by this call (completed or failed), in arrival order."""
    failed: list
    compute_s: dict
    """Key → wall seconds inside the worker."""
    cpu_s: dict
    """Key → CPU seconds inside the worker (a cell's cost on an idle core)."""
    wall_s: float
    """From the first submission to the last result."""
    n_workers: int


def dask_available() -> bool:
    """Whether dask.distributed can be imported (the ``[cluster]`` extra)."""
    try:
        import distributed  # noqa: F401
    except ImportError:
        return False
    return True


def local_cluster(n_workers=None):
    """An in-process LocalCluster on 127.0.0.1: one single-threaded worker process per core."""
    from distributed import LocalCluster
    # the scheduler's HTTP server (health checks, and the dashboard if bokeh is installed)
    # on a free local port: with None it still takes 8787 and warns when that port is taken
    return LocalCluster(n_workers=n_workers or os.cpu_count(), threads_per_worker=1,
                        processes=True, host="127.0.0.1", dashboard_address="127.0.0.1:0",
                        env=ONE_THREAD)


@contextlib.contextmanager
def connect(scheduler=None, n_workers=None):
    """A dask Client: on the cluster at ``scheduler`` (``tcp://HOST:PORT``), or else at
    ``DASK_SCHEDULER_ADDRESS``, or else on a new ``local_cluster``, closed on exit."""
    from distributed import Client
    address = scheduler or os.environ.get("DASK_SCHEDULER_ADDRESS")
    if address:
        with Client(address, timeout="20s") as client:
            yield client
        return
    with local_cluster(n_workers) as cluster, Client(cluster) as client:
        yield client


def _lost(cell, exc):
    """The outcome of a cell dask could not run (its workers kept dying)."""
    return {"ok": False, "key": cell.key, "cell": cell.as_dict(),
            "error": f"{type(exc).__name__}: {exc}",
            "traceback": "".join(traceback.format_exception(exc)), "compute_s": None,
            "cpu_s": None}


def run_cells(client, folder: SweepFolder, progress=None) -> SweepRun:
    """Compute ``folder``'s missing cells on ``client``'s workers, storing each on arrival.

    A worker that dies has its cells rerun elsewhere by the scheduler; a cell that raises is
    stored as a failure and the others go on. ``progress(message)`` after each cell.
    """
    from distributed import as_completed
    say = progress or (lambda message: None)
    todo = folder.missing()
    by_key = {cell.key: cell for cell in todo}
    n_workers = len(client.scheduler_info(n_workers=-1)["workers"])
    start = time.perf_counter()
    # pure=False: a cell's result is never taken from another client's cache
    futures = [client.submit(compute_cell, cell, key=f"cell-{cell.key}", pure=False,
                             retries=0) for cell in todo]
    ran, failed, compute_s, cpu_s = [], [], {}, {}
    for future in as_completed(futures):
        cell = by_key[future.key.removeprefix("cell-")]
        try:
            outcome = future.result()
        except Exception as exc:  # KilledWorker and the like: the scheduler gave up
            outcome = _lost(cell, exc)
        folder.write(outcome)
        ran.append(cell.key)
        compute_s[cell.key], cpu_s[cell.key] = outcome["compute_s"], outcome.get("cpu_s")
        if not outcome["ok"]:
            failed.append(cell.key)
        say(f"{cell.key}" + ("" if outcome["ok"] else f" FAILED: {outcome['error']}"))
        future.release()
    return SweepRun(len(folder.grid.cells), len(folder.grid.cells) - len(todo), ran, failed,
                    compute_s, cpu_s, time.perf_counter() - start, n_workers)
