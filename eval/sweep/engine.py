"""Independent tasks on dask.distributed: the sweep's missing cells, LASA's held-out shapes.

``arrivals`` submits the tasks and yields each outcome as it comes; ``run_cells`` stores each
cell on arrival, ``run_tasks`` returns the results in the tasks' order. Dask is imported only
here, inside the functions, so that nothing else of ifc-bench needs it.
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
import time
import traceback
import uuid

from .cell import compute_cell
from .store import SweepFolder

__all__ = ["ONE_THREAD", "INSTALL", "SweepRun", "ClusterUnavailable", "TaskFailed",
           "needs_dask", "dask_available", "local_cluster", "connect", "n_workers", "arrivals",
           "run_cells", "run_tasks"]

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


class ClusterUnavailable(RuntimeError):
    """The dask cluster asked for cannot be had (no scheduler answers at the address, or no
    dask to reach it with): one line naming the option."""


INSTALL = "pip install 'ifc-bench[cluster]'"
"""How to install dask.distributed for the engine: the ``[cluster]`` extra."""


def needs_dask(origin) -> str:
    """The one line of a command or option (``origin``) that cannot run without dask."""
    return (f"{origin}: needs dask.distributed, which is not installed; install it with "
            f"{INSTALL}")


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
        try:
            client = Client(address, timeout="20s")
        except (OSError, ValueError) as exc:   # nothing listening, or no address dask reads
            origin = "--scheduler" if scheduler else "DASK_SCHEDULER_ADDRESS"
            raise ClusterUnavailable(f"{origin}: expected a dask scheduler answering at "
                                       f"{address}, got: {' '.join(str(exc).split())}") from None
        with client:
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


def n_workers(client) -> int:
    """The workers connected to ``client``'s scheduler now."""
    return len(client.scheduler_info(n_workers=-1)["workers"])


def arrivals(client, fn, tasks, names, shared=()):
    """Submit ``fn(task, *shared)`` for each task, keyed by its name; yield (index, result,
    None) or (index, None, exception) per task as each finishes, in arrival order.

    ``shared``: arguments every task gets (dask futures from ``client.scatter`` among them).
    Each future is released once yielded; closing the generator early cancels the rest.
    """
    from distributed import as_completed
    # keys unique to this call: on a scheduler shared with other clients an equal key would
    # hand over another call's result (a cell's name omits its grid's fixed sizes)
    run = uuid.uuid4().hex[:8]
    futures = [client.submit(fn, task, *shared, key=f"{name}-{run}", pure=False, retries=0)
               for task, name in zip(tasks, names, strict=True)]
    index = {future.key: i for i, future in enumerate(futures)}
    try:
        for future in as_completed(futures):
            try:
                outcome = (index[future.key], future.result(), None)
            except Exception as exc:  # the task raised, or KilledWorker: the scheduler gave up
                outcome = (index[future.key], None, exc)
            future.release()
            yield outcome
    finally:
        pending = [future for future in futures if not future.done()]
        if pending:
            client.cancel(pending)


def run_cells(client, folder: SweepFolder, progress=None) -> SweepRun:
    """Compute ``folder``'s missing cells on ``client``'s workers, storing each on arrival.

    A worker that dies has its cells rerun elsewhere by the scheduler; a cell that raises is
    stored as a failure and the others go on. ``progress(message)`` after each cell.
    """
    say = progress or (lambda message: None)
    todo = folder.missing()
    workers = n_workers(client)
    start = time.perf_counter()
    ran, failed, compute_s, cpu_s = [], [], {}, {}
    for i, outcome, exc in arrivals(client, compute_cell, todo,
                                    [f"cell-{cell.key}" for cell in todo]):
        cell = todo[i]
        if exc is not None:  # compute_cell catches a cell's own errors: this is dask's
            outcome = _lost(cell, exc)
        folder.write(outcome)
        ran.append(cell.key)
        compute_s[cell.key], cpu_s[cell.key] = outcome["compute_s"], outcome.get("cpu_s")
        if not outcome["ok"]:
            failed.append(cell.key)
        say(f"{cell.key}" + ("" if outcome["ok"] else f" FAILED: {outcome['error']}"))
    return SweepRun(len(folder.grid.cells), len(folder.grid.cells) - len(todo), ran, failed,
                    compute_s, cpu_s, time.perf_counter() - start, workers)


class TaskFailed(RuntimeError):
    """A task of ``run_tasks`` raised (or dask lost it); ``name`` says which, ``error`` why."""

    def __init__(self, name, error):
        super().__init__(f"{name}: {type(error).__name__}: {error}")
        self.name, self.error = name, error


def run_tasks(client, fn, tasks, names, shared=(), progress=None) -> list:
    """``[fn(task, *shared) for task in tasks]``, computed on ``client``'s workers.

    ``names``: one per task, unique, for the keys and messages. ``shared``: arguments every
    task gets, scattered to every worker once (not once per task). ``progress(name, result)``
    after each task, in arrival order. The first task that raises cancels the others and is
    raised as ``TaskFailed`` naming it.
    """
    names = list(names)
    if len(set(names)) != len(names) or len(names) != len(tasks):
        raise ValueError(f"names: expected one unique name per task ({len(tasks)}), got "
                         f"{len(names)} names, {len(set(names))} distinct")
    shared = client.scatter(list(shared), broadcast=True, hash=False) if shared else []
    results = [None] * len(tasks)
    stream = arrivals(client, fn, tasks, names, shared)
    with contextlib.closing(stream):
        for i, result, exc in stream:
            if exc is not None:
                raise TaskFailed(names[i], exc) from exc
            results[i] = result
            if progress:
                progress(names[i], result)
    return results
