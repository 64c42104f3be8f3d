"""Work spread over processes of this machine: results in order, Ctrl-C stops them all.

The processes are spawned, not forked, so none inherits a MuJoCo context or a BLAS thread
pool; each runs its task with BLAS on one thread, as the parent does (``blas``), so the
results are the bits the parent would have computed itself.
"""

from __future__ import annotations

import multiprocessing
import os
import signal

from .blas import one_blas_thread

__all__ = ["usable_cores", "map_in_processes"]


def usable_cores() -> int:
    """The cores this process may run on (its CPU affinity), at least 1."""
    try:
        return max(len(os.sched_getaffinity(0)), 1)
    except (AttributeError, OSError):
        return max(os.cpu_count() or 1, 1)


def _ignore_interrupts():
    # The parent sees Ctrl-C and terminates the workers; they print nothing of their own.
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _with_one_blas_thread(task):
    function, args = task
    with one_blas_thread():
        return function(*args)


def map_in_processes(function, arguments, workers):
    """``function(*args)`` for each tuple of ``arguments``, in up to ``workers`` spawned
    processes; yields the results in the order of ``arguments`` as they are ready.

    A task's exception is raised here. On any exception in the parent, Ctrl-C included, or
    if the caller stops early, the workers are terminated before it propagates.
    """
    arguments = list(arguments)
    context = multiprocessing.get_context("spawn")
    pool = context.Pool(max(min(workers, len(arguments)), 1), initializer=_ignore_interrupts)
    try:
        pending = [pool.apply_async(_with_one_blas_thread, ((function, args),))
                   for args in arguments]
        for result in pending:
            yield result.get()
        pool.close()
    except BaseException:
        pool.terminate()
        raise
    finally:
        pool.join()
