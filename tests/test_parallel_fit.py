"""Validation fitted in parallel processes: the same bits, memory-aware, stopped by Ctrl-C."""

import dataclasses
import multiprocessing
import os
import signal
import subprocess
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from ifc_bench.eval.blas import one_blas_thread
from ifc_bench.eval.config import LEAST_SQUARES, QUICK, Config
from ifc_bench.eval.files import atomic_write
from ifc_bench.eval.memory import (PER_NOISE_MODEL_TRANSITION, PER_TRAIN_TRANSITION,
                                   PICTURE_PROCESS, WORKER_BASE, estimate_bytes, fit_workers,
                                   picture_processes, worker_bytes)
from ifc_bench.eval.paper import fit_models, fit_tasks, fitting
from ifc_bench.eval.pipeline import record
from ifc_bench.eval.processes import ProcessDied, beside, map_in_processes

from conftest import EXE


def _leaves(value, path=""):
    """Every array and number of ``fit_models``' output, by path."""
    if isinstance(value, dict):
        for key in sorted(value):
            yield from _leaves(value[key], f"{path}/{key}")
    elif isinstance(value, (list, tuple)):
        for i, item in enumerate(value):
            yield from _leaves(item, f"{path}[{i}]")
    elif dataclasses.is_dataclass(value):
        yield from _leaves(dataclasses.asdict(value), path)
    else:
        yield path, value


@pytest.mark.slow  # two fits at the --quick sizes: over 5 s idle
def test_the_levels_fitted_in_two_processes_are_the_same_bits():
    config = dataclasses.replace(Config(**QUICK), noise_levels=(0.0, 0.002),
                                 position_noise=(0.0, 100.0))
    dataset = record(config)
    said = []
    with one_blas_thread():                        # as every command fits, and each process
        serial = dict(_leaves(fit_models(dataset, config, said.append)))
    # four validation tasks (2 levels × 2 noise models) in two processes; the caller's BLAS
    # threads left as they are: fit_models fits on one thread itself
    messages = []
    parallel = dict(_leaves(fit_models(dataset, config, messages.append, workers=2)))
    assert serial.keys() == parallel.keys() and len(serial) > 50
    for path, value in serial.items():
        if isinstance(value, np.ndarray):
            np.testing.assert_array_equal(parallel[path], value, err_msg=path)
        else:
            assert parallel[path] == value, path
    # the same messages, each level's in its order, the levels' interleaved as they came
    assert len(said) == 6 and sorted(messages) == sorted(said)
    for level in ("noise 0:", "noise 0.002:"):
        assert ([m for m in messages if m.startswith(level)]
                == [m for m in said if m.startswith(level)])


@pytest.mark.slow  # the first level's validation at the --quick sizes, in two processes
def test_an_error_while_a_level_is_fitted_stops_the_processes(monkeypatch):
    """The main process fits each level while the processes validate the next: an error
    there (Ctrl-C, say) stops them at once, not when its traceback is let go."""
    config = dataclasses.replace(Config(**QUICK), noise_levels=(0.0, 0.002),
                                 position_noise=(0.0, 100.0))
    dataset = record(config)

    def interrupted(*args, **kwargs):
        assert len(multiprocessing.active_children()) == 2     # the second level's tasks
        raise KeyboardInterrupt
    monkeypatch.setattr(fitting, "_fit_level", interrupted)
    with pytest.raises(KeyboardInterrupt) as caught:
        fit_models(dataset, config, workers=2)
    assert caught.traceback and not multiprocessing.active_children()


@pytest.mark.parametrize("workers", [1, 2])
def test_on_level_takes_each_level_once_a_core_would_idle(monkeypatch, workers):
    """``fit_models`` fits a level as soon as its tasks are done, and hands it to
    ``on_level`` (the evaluation) only once fewer tasks are left than processes, so that
    work does not slow the validation; in one process, after the last fit."""
    config = dataclasses.replace(Config(**QUICK), noise_levels=(0.0, 0.002),
                                 position_noise=(0.0, 100.0))
    dataset = SimpleNamespace(positions=np.zeros((config.n_train, 3, 2)),
                              dictionary=np.zeros((25, 6)))
    events = []

    def tune(train, config, level, split, model, say=None):
        events.append(f"validate {level},{model}")
        return {"flat": [(level, model)]}, None

    def in_order(function, arguments, workers, on_message=None):
        for index, args in enumerate(arguments):    # the processes' results, in order
            table = function(*args)
            events.append(f"result {index}")
            yield table
    monkeypatch.setattr(fitting, "_tune_model", tune)
    monkeypatch.setattr(fitting, "map_in_processes", in_order)
    monkeypatch.setattr(fitting, "_fit_level", lambda train, config, level, table, say, starts:
                        events.append(f"fit {level}") or {"level": level, "table": table})
    levels = fit_models(dataset, config, workers=workers,
                        on_level=lambda models: events.append(f"on_level {models['level']}"))
    assert [level["table"] for level in levels] == [{"flat": [(0, 0), (0, 1)]},
                                                    {"flat": [(1, 0), (1, 1)]}]
    if workers == 1:
        assert events == ["validate 0,0", "validate 0,1", "fit 0", "validate 1,0",
                          "validate 1,1", "fit 1", "on_level 0", "on_level 1"]
    else:   # four tasks in two processes: a core idles once the fourth is the last left
        assert [e for e in events if not e.startswith("validate")] == [
            "result 0", "result 1", "fit 0", "result 2", "on_level 0", "result 3", "fit 1",
            "on_level 1"]


def _say_then_wait(path, say):
    """Says it is waiting, then waits up to 60 s for ``path``, which the message's receiver
    creates: only a message delivered while the task runs lets it finish in time."""
    say(f"waiting for {path}")
    deadline = time.monotonic() + 60
    while not os.path.exists(path):
        if time.monotonic() > deadline:
            return "the message came too late"
        time.sleep(0.01)
    return "released"


def test_a_task_s_messages_arrive_while_it_runs(tmp_path):
    heard = []

    def release(index, message):
        heard.append((index, message))
        Path(message.removeprefix("waiting for ")).touch()
    gates = [(str(tmp_path / "a"),), (str(tmp_path / "b"),)]
    assert list(map_in_processes(_say_then_wait, gates, 2, on_message=release)) == [
        "released", "released"]
    assert sorted(heard) == [(0, f"waiting for {tmp_path / 'a'}"),
                             (1, f"waiting for {tmp_path / 'b'}")]


def test_fit_workers_follows_the_cores_the_tasks_and_the_memory():
    config = Config()                      # three noise levels × three noise models: 9 tasks
    plenty = 64 * 2**30
    tasks = fit_tasks(config)
    assert tasks == 9
    assert fit_workers(config, 2, tasks, available=plenty) == 2
    assert fit_workers(config, 16, tasks, available=plenty) == 9
    assert fit_workers(config, 1, tasks, available=plenty) == 1
    one_level = dataclasses.replace(config, noise_levels=(0.0,))
    assert fit_tasks(one_level) == 3 and fit_workers(one_level, 4, 3, plenty) == 3
    plain = dataclasses.replace(one_level, position_noise=LEAST_SQUARES)
    assert fit_tasks(plain) == 1 and fit_workers(plain, 4, 1, plenty) == 1
    two = estimate_bytes(config) + 2 * worker_bytes(config)
    assert fit_workers(config, 4, tasks, available=two) == 2
    assert fit_workers(config, 4, tasks, available=two - 1) == 1


def test_the_noise_models_count_in_the_memory_estimates():
    # r > 0 solves a copy of the design (measured: 409 MB a worker at N = T = 400 with the
    # default models, 358 MB by least squares alone; eval.memory)
    noisy = Config(n_train=400, n_steps=400)
    plain = dataclasses.replace(noisy, position_noise=LEAST_SQUARES)
    transitions = noisy.n_train * noisy.n_steps
    assert worker_bytes(plain) == WORKER_BASE + PER_TRAIN_TRANSITION * transitions
    assert worker_bytes(noisy) - worker_bytes(plain) == PER_NOISE_MODEL_TRANSITION * transitions
    tests = noisy.n_test * noisy.n_steps
    assert (estimate_bytes(noisy) - estimate_bytes(plain)
            == PER_NOISE_MODEL_TRANSITION * (transitions + tests))
    one_model = dataclasses.replace(noisy, position_noise=(100.0,))
    assert worker_bytes(one_model) == worker_bytes(noisy)
    # where a second worker's share does not fit, the levels are fitted in one process
    room = estimate_bytes(noisy) + 2 * worker_bytes(plain)
    assert fit_workers(plain, 2, fit_tasks(plain), available=room) == 2
    assert fit_workers(noisy, 2, fit_tasks(noisy), available=room) == 1


def test_the_processes_keep_the_order_and_raise_a_task_error():
    assert list(map_in_processes(pow, [(2, 10), (3, 2), (5, 1)], workers=2)) == [1024, 9, 5]
    with pytest.raises(ValueError, match="invalid literal"):
        list(map_in_processes(int, [("7",), ("seven",)], workers=2))


def test_a_process_that_dies_is_an_error_not_a_wait():
    """A worker killed without a word (as the kernel kills one out of memory) ends the map
    with ProcessDied naming its exit code and the task it was running; a pool that does
    not watch its processes would wait for it for ever."""
    with pytest.raises(ProcessDied, match="task 1 of 1.*exit code 3"):
        list(map_in_processes(os._exit, [(3,)], workers=1))
    with pytest.raises(ProcessDied, match="task 3 of 4.*exit code 5"):
        list(map_in_processes(_pid_or_exit, [(0,), (0,), (5,), (0,)], workers=1))


def _pid_or_exit(code):
    """The process's id, or its death with exit code ``code`` if that is not 0."""
    if code:
        os._exit(code)
    return os.getpid()


def test_each_process_takes_task_after_task():
    """Six tasks on two workers: two spawns (each over a second of imports), not six, and
    every result in the order of its task."""
    pids = list(map_in_processes(_pid_or_exit, [(0,)] * 6, workers=2))
    assert len(pids) == 6 and len(set(pids)) == 2 and os.getpid() not in pids
    assert list(map_in_processes(pow, [(2, k) for k in range(7)], workers=3)) == [
        2**k for k in range(7)]


def test_a_process_beside_gives_its_result_or_its_error_and_stops_with_the_block():
    with beside(_pid_or_exit, (0,)) as result:
        here = os.getpid()
        assert result() not in (here, None)
    with pytest.raises(ValueError, match="invalid literal"):
        with beside(int, ("seven",)):
            pass                               # its result is asked for when the block ends
    with pytest.raises(ProcessDied, match="exit code 4"):
        with beside(_pid_or_exit, (4,)) as result:
            result()
    # an error here terminates the process at once: it would sleep for a minute
    started = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        with beside(time.sleep, (60,)):
            raise KeyboardInterrupt
    assert time.monotonic() - started < 30 and not multiprocessing.active_children()


def _write_for_a_minute(path):
    """An atomic write of ``path`` that takes a minute."""
    atomic_write(path, lambda f: time.sleep(60))


def test_a_process_stopped_mid_write_leaves_no_temporary(tmp_path):
    """Ctrl-C here while the process beside writes a file (a video, say, into the user's
    folder): it is stopped, and its write's temporary file is gone with it."""
    with pytest.raises(KeyboardInterrupt):
        with beside(_write_for_a_minute, (tmp_path / "video.mp4",)):
            deadline = time.monotonic() + 30
            while not list(tmp_path.iterdir()) and time.monotonic() < deadline:
                time.sleep(0.01)
            assert list(tmp_path.iterdir()), "the write did not start"
            raise KeyboardInterrupt
    assert not multiprocessing.active_children() and list(tmp_path.iterdir()) == []


def test_the_pictures_are_drawn_beside_where_there_are_two_cores_and_the_memory():
    assert picture_processes(2, available=PICTURE_PROCESS) == 2
    assert picture_processes(8, available=None) == 2       # unknown memory, as fit_workers
    assert picture_processes(1, available=10 * PICTURE_PROCESS) == 1
    assert picture_processes(2, available=PICTURE_PROCESS - 1) == 1


def _workers_of(session):
    """The pids of the spawned worker processes in process group ``session``."""
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
            cmdline = (stat.parent / "cmdline").read_bytes()
        except OSError:
            continue
        if int(fields[2]) == session and b"spawn_main" in cmdline:
            found.append(int(stat.parent.name))
    return found


@pytest.mark.slow  # a --quick reproduction interrupted mid-fit
def test_ctrl_c_while_the_levels_fit_stops_every_process(tmp_path):
    """Ctrl-C reaches the whole process group, as a terminal sends it: the command says one
    line, exits 130, leaves no results and no fitting process behind. The command starts
    with SIGINT's default action, as a shell gives it: a suite run in the background without
    job control inherits SIGINT ignored, and Python then installs no handler for it."""
    out = tmp_path / "r"
    proc = subprocess.Popen([str(EXE), "reproduce", "--quick", "--no-videos", "--out",
                             str(out)], stderr=subprocess.PIPE, text=True,
                            start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + 120
    while len(_workers_of(proc.pid)) < 2:          # the levels are being fitted
        assert proc.poll() is None and time.monotonic() < deadline, "no fitting processes"
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGINT)
    rest = proc.stderr.read()
    assert proc.wait(timeout=60) == 130, rest
    assert rest.strip().splitlines()[-1] == "ifc-bench: interrupted; the old results are untouched"
    assert "Traceback" not in rest
    assert not out.exists()
    deadline = time.monotonic() + 10
    while True:                                    # the group is empty once the workers end
        try:
            os.killpg(proc.pid, 0)
        except ProcessLookupError:
            break
        assert time.monotonic() < deadline, "fitting processes outlived the command"
        time.sleep(0.1)


@pytest.mark.slow  # a --quick reproduction whose fitting process is killed
def test_a_killed_fitting_process_is_one_line_and_exit_1(tmp_path):
    """As the kernel kills a process out of memory: the command does not wait for it, says
    which task died in one line, exits 1 and leaves no results."""
    out = tmp_path / "r"
    proc = subprocess.Popen([str(EXE), "reproduce", "--quick", "--no-videos", "--out",
                             str(out)], stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    deadline = time.monotonic() + 120
    while not (workers := _workers_of(proc.pid)):
        assert proc.poll() is None and time.monotonic() < deadline, "no fitting process"
        time.sleep(0.05)
    os.kill(workers[0], signal.SIGKILL)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 1, err
    last = err.strip().splitlines()[-1]
    assert last.startswith("ifc-bench: error: a worker process (task ") and "exit code -9" in last
    assert "Traceback" not in err and not out.exists()
