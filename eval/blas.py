"""BLAS on one thread: a command computes the same bits whatever the machine's core count.

numpy and scipy may each load their own BLAS; threadpoolctl limits both at run time, after
they are imported, which setting ``OPENBLAS_NUM_THREADS`` cannot do. On this benchmark's
small F×F systems one thread is also the faster choice (the default run: 40 s against 49 s
on two threads).
"""

from __future__ import annotations

from threadpoolctl import threadpool_limits

__all__ = ["one_blas_thread"]


def one_blas_thread():
    """A context in which every loaded BLAS runs on one thread (restored on exit)."""
    return threadpool_limits(limits=1, user_api="blas")
