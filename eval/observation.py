"""The observation model: what a learner sees of the body's trajectories (noise, actuator taps)."""

from __future__ import annotations

from ifc_bench.ifc import DemoStats, demo_stats

from . import streams
from .dataset import DemoDataset

__all__ = ["observe", "response_of", "observed_train", "train_stats"]


def observe(positions, noise, rng):
    """Positions as a learner sees them: plus N(0, noise²) per coordinate, (N, T + 1, S)."""
    if noise == 0:
        return positions
    return positions + rng.normal(0.0, noise, positions.shape)


def response_of(dataset: DemoDataset):
    """The body's velocity-response taps recorded with the dataset (eq. 2 with actuator lag)."""
    return tuple(dataset.meta.get("velocity_response", (1.0,)))


def observed_train(train: DemoDataset, noise, level_index, seed):
    """The training positions as observed at one noise level, (N, T + 1, S).

    Their noise is stream ``TRAIN_NOISE`` at ``level_index`` (``streams``).
    """
    rng = streams.generator(seed, streams.TRAIN_NOISE, level_index)
    return observe(train.positions, noise, rng)


def train_stats(train: DemoDataset, noise, level_index, seed, response, positions=None,
                position_noise=0.0) -> DemoStats:
    """Sufficient statistics of the training set as observed at one noise level.

    ``positions``: the observed positions if already drawn (``observed_train``).
    ``position_noise``: the noise model's ratio r (``ifc.demo_stats``); 0 is least squares.
    """
    if positions is None:
        positions = observed_train(train, noise, level_index, seed)
    return demo_stats(None, train.make_features(), train.lam, mask=train.mask, dt=train.dt,
                      positions=positions, response=response, position_noise=position_noise)

