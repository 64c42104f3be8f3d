"""samples.npz: per-trajectory errors and example trajectories, the one spelling of its keys,
and its schema (a versioned header, every entry the figures and videos read, checked on load).

Writers (``paper.experiments``) and readers (the figures and videos) build keys with
``error_key`` and ``example_key`` alone, so no one parses a key back.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from ifc_bench.ifc import displacement_l2, relative_l2

from ..config import Config
from ..files import read_npz
from ..schema import Array, check_arrays, ifc_bench_version, position_range, read_header
from ..stats import summarize
from .protocol import METHODS, N_EXAMPLES

__all__ = ["SAMPLES_SCHEMA_VERSION", "error_key", "example_key", "Samples", "samples_header",
           "load_samples"]

SAMPLES_SCHEMA_VERSION = 1


def error_key(level, experiment, *path, metric):
    """Key of a per-trajectory error array: level index, "4.1" or "4.2", path, metric."""
    return "/".join((f"level{level}", experiment, *path, metric))


def example_key(*path):
    """Key of an example array, e.g. ``example_key("full", "new_start")``."""
    return "/".join(("examples", *path))


class Samples:
    """Per-trajectory errors, kept beside their summaries for the figures."""

    def __init__(self):
        self.arrays = {}

    def errors(self, level, experiment, *path, reference, reproduction):
        """Summaries of both metrics; the raw errors are stored under their ``error_key``."""
        rel = relative_l2(reference, reproduction)
        disp = displacement_l2(reference, reproduction)
        self.arrays[error_key(level, experiment, *path, metric="rel_l2")] = rel
        self.arrays[error_key(level, experiment, *path, metric="disp_l2")] = disp
        return {**summarize(rel, "rel_l2"), **summarize(disp, "disp_l2")}

    def field_errors(self, level, method, errors):
        """Summary of 4.2's policy-field errors (M,) of ``method``; the raw errors are kept."""
        self.arrays[error_key(level, "4.2", method, "policy_field", metric="field_error")] = errors
        return summarize(errors, "field_error")

    def example(self, *path, value):
        """Keep an example array under ``example_key(*path)``."""
        self.arrays[example_key(*path)] = value


def samples_header():
    """samples.npz's 'header' entry: its schema version and the ifc-bench that wrote it."""
    return np.array(json.dumps({"schema_version": SAMPLES_SCHEMA_VERSION,
                                "ifc_bench_version": ifc_bench_version()}, sort_keys=True,
                               allow_nan=False))


def _error(key, size=None):
    """An error array (size,): ≥ 0; disp_l2 may be inf or NaN (a reference that never moves)."""
    return Array("real", (size,), 0, math.inf, finite=not key.endswith("/disp_l2"))


def _entries(config: Config, dataset):
    """key → Array of every entry the figures and videos read, sized by the config and the
    dataset: F features, the demonstrator's K atoms, T + 1 positions in the features' box."""
    n, n41, n_new = (min(N_EXAMPLES, config.n_test), min(N_EXAMPLES, config.n_train),
                     config.n_new_starts)
    n_features, n_atoms = dataset.dictionary.shape
    box = position_range(dataset.state_box())
    t1 = config.n_steps + 1
    same, new = Array("real", (n, t1, 2), **box), Array("real", (n, n_new, t1, 2), **box)
    entries = {example_key("beta"): Array("real", (n, n_features)),
               example_key("4.1", "coefficients"): Array("real", (n41, n_atoms)),
               example_key("4.1", "demonstrator"): Array("real", (n41, t1, 2), **box),
               example_key("4.1", "imitator"): Array("real", (n41, t1, 2), **box)}
    for agent in ("demonstrator", *METHODS):
        entries[example_key(agent, "same_start")] = same
        entries[example_key(agent, "new_start")] = new
    for method in METHODS:
        if method != "behavior_cloning":
            entries[example_key(method, "beta")] = Array("real", (n, n_features))
    for level in range(len(config.noise_levels)):
        for method in METHODS:
            for start, size in (("same_start", config.n_test),
                                ("new_start", config.n_test * n_new)):
                for metric in ("rel_l2", "disp_l2"):
                    key = error_key(level, "4.2", method, start, metric=metric)
                    entries[key] = _error(key, size)
    return entries


def load_samples(path, config: Config, dataset):
    """samples.npz, checked against ``config`` and the ``DemoDataset`` of its reproduction:
    every entry the figures and videos read of its shape and range, every other entry a
    non-empty real array, finite but where it is a disp_l2 error. A dict key → array."""
    path = Path(path)
    contents = read_npz(path, "samples", "ifc-bench evaluate")
    read_header(path, contents, "samples", SAMPLES_SCHEMA_VERSION, "ifc-bench evaluate")
    entries = _entries(config, dataset)
    check_arrays(path, contents, entries)
    others = {key: (Array("index") if np.issubdtype(value.dtype, np.integer) else _error(key)
                    if key.startswith("level") else Array("real"))
              for key, value in contents.items() if key != "header" and key not in entries}
    check_arrays(path, contents, others)
    return {key: value for key, value in contents.items() if key != "header"}
