"""The LASA shapes as the learners see them: each demonstration's statistics, and its halves.

Everything here is on the first-order agent of eq. 2 (response (1,)): a hand moved the pen,
not the slider's servo. ``ShapeData`` is built once and shared by every held-out shape.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ifc_bench.ifc import DemoStats, RBFFeatures, Trajectory, demo_stats

__all__ = ["ShapeData", "shape_data", "pooled", "starts_of"]


@dataclasses.dataclass(frozen=True)
class ShapeData:
    """Per shape: its demonstrations, their statistics (eq. 2), and those of their halves."""

    names: tuple
    trajectories: tuple
    """Per shape, a tuple of ``ifc.Trajectory`` (7)."""
    stats: tuple
    """Per shape, ``DemoStats`` of its 7 demonstrations."""
    first: tuple
    """Per shape, ``DemoStats`` of each demonstration's first half (model selection)."""
    second: tuple
    """Per shape, the second halves."""
    features: RBFFeatures
    lam: float

    def __len__(self):
        return len(self.names)

    def concatenate(self, indices, part="stats"):
        """The ``part`` statistics of the shapes ``indices``, stacked: DemoStats."""
        parts = getattr(self, part)
        return DemoStats.concatenate([parts[i] for i in indices])


def _half(trajectory: Trajectory, first):
    """The trajectory with the other half of its transitions masked."""
    late = np.arange(len(trajectory)) >= len(trajectory) // 2
    return Trajectory(trajectory.positions, trajectory.commands,
                      trajectory.mask | (late if first else ~late), trajectory.dt)


def shape_data(lasa, features: RBFFeatures, lam=1.0) -> ShapeData:
    """The statistics of every shape of a ``data.LasaSet`` on ``features``."""
    trajectories = tuple(shape.trajectories for shape in lasa.shapes)

    def stats(transform):
        return tuple(demo_stats([transform(t) for t in trajs], features, lam)
                     for trajs in trajectories)

    return ShapeData(tuple(lasa.names), trajectories, stats(lambda t: t),
                     stats(lambda t: _half(t, True)), stats(lambda t: _half(t, False)),
                     features, float(lam))


def pooled(stats: DemoStats) -> DemoStats:
    """One demonstration's statistics from several: the sums (one potential for all)."""
    return DemoStats(stats.gram.sum(0)[None], stats.moment.sum(0)[None], stats.yy.sum()[None],
                     stats.n_samples.sum()[None])


def starts_of(trajectories):
    """The first positions of trajectories: (N, S)."""
    return np.array([t.positions[0] for t in trajectories])
