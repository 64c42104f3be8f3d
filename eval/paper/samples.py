"""samples.npz: per-trajectory errors and example trajectories, and the one spelling of its keys.

Writers (``paper.experiments``) and readers (the figures and videos) build keys with
``error_key`` and ``example_key`` alone, so no one parses a key back.
"""

from __future__ import annotations

from ifc import displacement_l2, relative_l2

from ..stats import summarize

__all__ = ["error_key", "example_key", "Samples"]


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
