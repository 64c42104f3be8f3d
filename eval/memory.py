"""The memory a run needs, estimated from its Config, against what the machine has available.

A run's peak resident memory is the interpreter with its libraries, plus the arrays that
grow with the training set and with the evaluation. The largest is eq. 2's design of every
demonstration, J(q_t) for all N × T transitions (F × S floats each, with its intermediate
copies) while the sufficient statistics are formed (``ifc.regression.demo_stats``); 4.2
does the same for the one demonstration of each of its M tasks. The rollouts from new starts
keep only positions (M × (1 + n_new_starts) × T × 2 floats), and the noise levels and K add
arrays of N × K² or fewer floats: the base covers them at the sizes the options allow.
Measured (peak RSS, ``ru_maxrss``; the least-squares figures with the machine loaded, the
noise models' on an idle one): demo_stats alone takes 1.28 kB per
transition at N × T from 2 × 10⁴ to 10⁶; ``reproduce --quick --no-videos --noise 0`` peaked at
207 MB and at N = T = 400 at 390 MB, by least squares alone. The generalized least squares of
the noise models (``Config.position_noise``, every r > 0) solves a copy of the design, and with
the default models the same N = T = 400 run peaked at 452 MB in one process (a second machine,
where ``--quick`` peaked at 224 MB: the base is set from it). The estimates: 583 MB (1.29×)
and 245 MB (1.09×).
The videos' rendering is not in the estimate.
"""

from __future__ import annotations

import os
from pathlib import Path

from .config import Config

__all__ = ["BASE", "PER_TRAIN_TRANSITION", "PER_TEST_TRANSITION", "PER_NOISE_MODEL_TRANSITION",
           "WORKER_BASE", "estimate_bytes", "worker_bytes", "available_bytes", "memory_refusal",
           "format_bytes", "fit_workers", "PICTURE_PROCESS", "picture_processes"]

BASE = 240 * 2**20
"""The interpreter, numpy, scipy, MuJoCo, matplotlib and a run's small arrays, in bytes."""
PER_TRAIN_TRANSITION = 1_400
"""Bytes per training transition (N × T): J(q) (F × S = 50 floats) and its copies."""
PER_TEST_TRANSITION = 1_400
"""Bytes per transition of 4.2's demonstrations (M × T), as the training ones."""
PER_NOISE_MODEL_TRANSITION = 400
"""Bytes more per transition, training and 4.2's alike, when a noise model has r > 0: the
generalized least squares' copy of the design (``ifc.demo_stats(position_noise=)``)."""


WORKER_BASE = 170 * 2**20
"""A fitting process's interpreter and libraries, in bytes. Measured (``ru_maxrss`` of the
children) when each process fitted a whole noise level under every noise model
(``paper.fit_models(workers=...)``): 132 MB at the ``--quick`` sizes on one machine and
168 MB on another, and on the second, at N = T = 400, 358 MB by least squares alone and
409 MB with the default noise models (``worker_bytes``: 384 and 445 MB). Each process
validates one noise model of a level at a time, with that model's design alone, so those
peaks bound its own."""


def _per_transition(config: Config, base):
    """Bytes per transition: ``base``, plus the noise models' if one has r > 0."""
    return base + (PER_NOISE_MODEL_TRANSITION if any(config.position_noise) else 0)


def estimate_bytes(config: Config) -> int:
    """The estimated peak resident memory of a run of ``config``, in bytes."""
    train = config.n_train * config.n_steps
    test = config.n_test * config.n_steps
    return int(BASE + _per_transition(config, PER_TRAIN_TRANSITION) * train
               + _per_transition(config, PER_TEST_TRANSITION) * test)


def worker_bytes(config: Config) -> int:
    """The estimated peak of one fitting process of ``config``, in bytes: its base and the
    design of the N × T training transitions."""
    return int(WORKER_BASE + _per_transition(config, PER_TRAIN_TRANSITION)
               * config.n_train * config.n_steps)


def _cgroup_room():
    """Bytes the process's cgroup (v2) may still use; None without a limit."""
    try:
        limit = Path("/sys/fs/cgroup/memory.max").read_text().strip()
        used = Path("/sys/fs/cgroup/memory.current").read_text().strip()
    except OSError:
        return None
    if limit == "max":
        return None
    try:
        return max(int(limit) - int(used), 0)
    except ValueError:
        return None


def available_bytes():
    """Memory available to a new run, in bytes: /proc/meminfo's MemAvailable (else the free
    physical pages), less a cgroup limit's headroom if smaller; None if unknown."""
    available = None
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                available = int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    if available is None:
        try:
            available = os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
        except (ValueError, OSError, AttributeError):
            return None
    room = _cgroup_room()
    return available if room is None else min(available, room)


def format_bytes(n) -> str:
    """``n`` bytes in words, e.g. '1.3 GB' (powers of 1024)."""
    for unit in ("B", "kB", "MB", "GB", "TB", "PB"):
        if abs(n) < 1024 or unit == "PB":
            return f"{n:.3g} {unit}" if unit != "B" else f"{int(n)} B"
        n /= 1024
    return f"{n:.3g} PB"


def memory_refusal(config: Config, available=None):
    """The one-line reason to refuse a run of ``config`` whose estimate exceeds the
    ``available`` bytes (default ``available_bytes()``), or None when it fits."""
    available = available_bytes() if available is None else available
    need = estimate_bytes(config)
    if available is None or need <= available:
        return None
    return (f"--n-train {config.n_train} --n-steps {config.n_steps} --n-test {config.n_test}: "
            f"the run needs about {format_bytes(need)} of memory (estimated from N × T and "
            f"M × T), and {format_bytes(available)} is available; "
            f"expected a smaller --n-train, --n-steps or --n-test")


def fit_workers(config: Config, cores, tasks, available=None) -> int:
    """How many processes to fit ``config``'s ``tasks`` in (``paper.fit_tasks``: one per
    noise level and noise model): the most, up to ``cores`` and to ``tasks``, whose estimate
    (the run's, plus ``worker_bytes`` per process) fits the ``available`` bytes; 1 if none
    does."""
    available = available_bytes() if available is None else available
    run = estimate_bytes(config)
    per_worker = worker_bytes(config)
    for workers in range(min(cores, tasks), 1, -1):
        if available is None or run + workers * per_worker <= available:
            return workers
    return 1


PICTURE_PROCESS = 640 * 2**20
"""The memory of the process that draws half the figures and videos beside the main one
(``report.make_pictures``), with the video encoder it runs, in bytes. Measured on the second
machine of the README (``ru_maxrss``): 179 MB for the process drawing one figure, and
370–400 MB for an ``ffmpeg`` encoding one of the default videos."""


def picture_processes(cores, available=None) -> int:
    """How many processes draw the figures and videos: 2 where there are 2 cores or more and
    the ``available`` bytes hold a ``PICTURE_PROCESS`` beside this one (unknown counts as
    enough, as in ``fit_workers``), else 1."""
    available = available_bytes() if available is None else available
    return 2 if cores >= 2 and (available is None or available >= PICTURE_PROCESS) else 1
