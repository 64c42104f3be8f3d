"""``OneMassLimit``: the limit mask of a one-mass model, read in plain Python (SliderEnv.step)."""

from __future__ import annotations

import numpy as np

__all__ = ["OneMassLimit"]


class OneMassLimit:
    """``MassIndex.limit_active`` for the one mass of a model, a few µs cheaper per step.

    Parameters
    ----------
    index : envs.model.MassIndex
        The model's index, with one mass.
    """

    def __init__(self, index):
        """Read the history slices, ranges and margins once (None if not contiguous)."""
        self._index = index
        self._bounds = _limit_bounds(index)

    def __call__(self, data) -> np.ndarray:
        """Whether each joint's limit was active during the last step: bool (2,)."""
        if self._bounds is None:
            return self._index.limit_active(data)[0]
        history = data.history
        flags = []
        for samples, low, high, margin in self._bounds:
            q = history[samples].tolist()
            # min(q) - low == min(q - low) exactly: rounding is monotonic
            flags.append(min(q) - low < margin or high - max(q) < margin)
        return np.array(flags)


def _limit_bounds(index):
    """[(history slice, range low, range high, margin)] per joint, if the samples are contiguous."""
    bounds = []
    for j, samples in enumerate(index.position_history[0]):
        if np.any(np.diff(samples) != 1):
            return None
        bounds.append((slice(int(samples[0]), int(samples[-1]) + 1),
                       float(index.range_low[0, j, 0]), float(index.range_high[0, j, 0]),
                       float(index.margin[0, j, 0])))
    return bounds
