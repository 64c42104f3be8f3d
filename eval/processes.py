"""Work spread over processes of this machine: results in order, Ctrl-C stops them all.

The processes are spawned, not forked, so none inherits a MuJoCo context or a BLAS thread
pool; each runs its tasks with BLAS on one thread, as the parent does (``blas``), so the
results are the bits the parent would have computed itself. A process takes its next task
when it has sent the last one's result, so many small tasks cost one spawn (and its imports,
over a second) per process, not per task; the parent watches every busy process, so one that
dies (killed for memory, say) is an error here, never a wait.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import multiprocessing.connection
import multiprocessing.resource_tracker
import os
import signal
import traceback

from .blas import one_blas_thread

__all__ = ["usable_cores", "map_in_processes", "beside", "ProcessDied"]


class ProcessDied(RuntimeError):
    """A task's process ended without a result or an exception (killed, out of memory)."""


def usable_cores() -> int:
    """The cores this process may run on (its CPU affinity), at least 1."""
    try:
        return max(len(os.sched_getaffinity(0)), 1)
    except (AttributeError, OSError):
        return max(os.cpu_count() or 1, 1)


def _exit_quietly(signum, frame):
    """SIGTERM's handler in a worker: SystemExit, through every ``finally`` of its task."""
    raise SystemExit(1)


def _serve(tasks, results, function, talks):
    """A worker's loop: run ``function`` on each argument tuple that arrives, until its pipe
    is closed, and send back each outcome (and, if ``talks``, its messages first)."""
    # The parent sees Ctrl-C and terminates the workers; they print nothing of their own.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    # Terminated, a task still runs its cleanups: an atomic write leaves no temporary file.
    signal.signal(signal.SIGTERM, _exit_quietly)
    kwargs = {"say": lambda message: results.send((None, message))} if talks else {}
    while True:
        try:
            args = tasks.recv()
        except EOFError:                           # no task left, or the parent stopped
            break
        try:
            with one_blas_thread():
                outcome = (True, function(*args, **kwargs))
        except Exception as exc:                   # raised again in the parent
            outcome = (False, exc)
        try:
            results.send(outcome)
        except Exception:                          # an exception that does not pickle
            results.send((False, RuntimeError(traceback.format_exc())))
    tasks.close()
    results.close()


def _start(context, function, talks):
    """A process that will run ``function`` on each argument tuple ``_send`` gives it: the
    process, the end its outcomes arrive on, and the end its arguments go in.

    The arguments go through a pipe once it runs, not with the process object: CPython
    writes that to the new process while still holding the pipe's other end, so a process
    killed before it read a large object would leave this one writing for ever.
    """
    task_out, task_in = context.Pipe(duplex=False)
    result_out, result_in = context.Pipe(duplex=False)
    process = context.Process(target=_serve, daemon=True,
                              args=(task_out, result_in, function, talks))
    # Started with SIGINT blocked, a mask that fork and exec keep: a Ctrl-C while it imports
    # prints nothing there, and one here waits until the mask is restored, then is raised.
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        process.start()
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)
    task_out.close()
    result_in.close()
    return process, result_out, task_in


def _send(task_in, args):
    """Give a started process its next arguments; it reads them once its imports, or its
    last task, are done."""
    try:
        task_in.send(args)
    except OSError:                                # it died first: its sentinel tells
        pass


def map_in_processes(function, arguments, workers, on_message=None):
    """``function(*args)`` for each tuple of ``arguments``, in up to ``workers`` spawned
    processes, each taking the next task as it finishes one; yields the results in the order
    of ``arguments``.

    With ``on_message``, the tasks run as ``function(*args, say=say)``, and each message a
    task says reaches ``on_message(index, message)`` here as it is said (index: the task's
    place in ``arguments``).

    A task's exception is raised here, and ``ProcessDied`` if its process ends without its
    result. On any exception in the parent, Ctrl-C included, or if the caller stops early,
    the running processes are terminated before it propagates.
    """
    arguments = list(arguments)
    context = multiprocessing.get_context("spawn")
    # Every spawn needs multiprocessing's resource tracker, and the spawn that first starts
    # it unblocks SIGINT on its way out, so a worker started then could die of a Ctrl-C
    # while it imports: it is started here, before any SIGINT is blocked.
    multiprocessing.resource_tracker.ensure_running()
    busy = {}          # task index → (process, its outcomes' end, its arguments' end)
    idle = []          # processes whose last task is done and who were given no other
    done, next_task, given = {}, 0, 0
    try:
        # Start every process first, so that their imports overlap, then send each its first
        # task (a send waits until that process is ready to read).
        while next_task < len(arguments) and len(busy) < max(workers, 1):
            busy[next_task] = _start(context, function, on_message is not None)
            next_task += 1
        for index, (_, _, task_in) in list(busy.items()):
            _send(task_in, arguments[index])
        while given < len(arguments):
            multiprocessing.connection.wait(
                [w for process, receive, _ in busy.values() for w in (receive, process.sentinel)])
            for index, (process, receive, task_in) in list(busy.items()):
                if receive.poll():
                    try:
                        ok, value = receive.recv()
                    except EOFError:                 # it died while sending
                        ok, value = False, None
                    if ok is None:                   # a message; the task goes on
                        on_message(index, value)
                        continue
                elif process.is_alive():
                    continue
                else:
                    ok, value = False, None
                del busy[index]
                if not ok:
                    task_in.close()
                    process.join()
                    receive.close()
                    raise value or ProcessDied(
                        f"a worker process (task {index + 1} of {len(arguments)}) ended with "
                        f"exit code {process.exitcode} before its result; if the machine ran "
                        f"out of memory, run fewer noise levels or smaller sizes")
                done[index] = value
                if next_task < len(arguments):
                    busy[next_task] = process, receive, task_in
                    _send(task_in, arguments[next_task])
                    next_task += 1
                else:
                    task_in.close()                  # no task left: it ends
                    idle.append((process, receive))
            while given in done:
                yield done.pop(given)
                given += 1
    except BaseException:
        for process, _, _ in busy.values():
            process.terminate()
        raise
    finally:
        for process, receive, task_in in busy.values():
            task_in.close()
            process.join()
            receive.close()
        for process, receive in idle:
            process.join()
            receive.close()


@contextlib.contextmanager
def beside(function, args):
    """Run ``function(*args)`` in one spawned process while the ``with`` block runs here.

    Yields ``result``, a callable that waits for the process and returns what the function
    returned, raising its exception, or ``ProcessDied`` if the process ends without a
    result; the block's end calls it if the block did not. On any exception in the block,
    Ctrl-C included, the process is terminated before it propagates.
    """
    context = multiprocessing.get_context("spawn")
    multiprocessing.resource_tracker.ensure_running()    # as in map_in_processes
    process, receive, task_in = _start(context, function, False)
    outcome = []

    def result():
        if not outcome:
            multiprocessing.connection.wait([receive, process.sentinel])
            try:
                outcome.append(receive.recv() if receive.poll() else (False, None))
            except EOFError:                             # it died while sending
                outcome.append((False, None))
        ok, value = outcome[0]
        if not ok:
            process.join()                               # for its exit code
            raise value or ProcessDied(
                f"the process beside this one ended with exit code {process.exitcode} "
                f"before its result (killed, or out of memory)")
        return value
    try:
        _send(task_in, args)
        task_in.close()                                  # its one task: it ends after it
        yield result
        result()
    except BaseException:
        process.terminate()
        raise
    finally:
        task_in.close()
        process.join()
        receive.close()
