"""Trajectory data: what a demonstration records, and which of its transitions eq. 1 explains.

After imitation's ``data/types.py``. ``unexplained`` is the one definition of the mask that
every recorder (the kinematic rollout, the MuJoCo body, the dataset) should build.
"""

from __future__ import annotations

import dataclasses

import numpy as np

__all__ = ["Trajectory", "unexplained"]


@dataclasses.dataclass(frozen=True)
class Trajectory:
    """One recorded trajectory q_0..q_T of a body driven at a fixed control period.

    ``mask[t]`` marks the transition q_t → q_{t+1} as one the first-order model of eq. 1
    cannot explain (``unexplained``: a joint limit was active, or the command was clipped to
    the actuator range); the regressions drop those samples.
    """

    positions: np.ndarray
    """States q_0..q_T, shape (T + 1, S)."""

    commands: np.ndarray
    """Velocity commands sent during each transition, shape (T, S)."""

    mask: np.ndarray
    """Transitions the first-order model cannot explain, bool, shape (T,)."""

    dt: float
    """Time between q_t and q_{t+1} (the control period), in seconds."""

    def __post_init__(self):
        positions = np.asarray(self.positions, dtype=float)
        commands = np.asarray(self.commands, dtype=float)
        mask = np.asarray(self.mask)
        if positions.ndim != 2 or positions.shape[0] < 2:
            raise ValueError(f"positions: expected shape (T + 1, S) with T >= 1, "
                             f"got {positions.shape}")
        n_steps, n_states = positions.shape[0] - 1, positions.shape[1]
        if commands.shape != (n_steps, n_states):
            raise ValueError(
                f"commands: expected one fewer commands than positions, shape "
                f"({n_steps}, {n_states}); got {commands.shape} for positions {positions.shape}")
        if mask.shape != (n_steps,) or mask.dtype != bool:
            raise ValueError(f"mask: expected bool of shape ({n_steps},), "
                             f"got {mask.dtype} {mask.shape}")
        if not (np.isfinite(self.dt) and self.dt > 0):
            raise ValueError(f"dt: expected a finite value > 0, got {self.dt}")
        object.__setattr__(self, "positions", positions)
        object.__setattr__(self, "commands", commands)
        object.__setattr__(self, "mask", mask)

    def __len__(self):
        """The number of transitions T."""
        return self.commands.shape[0]


def unexplained(limit, clipped):
    """Transitions eq. 1 cannot explain: a joint limit was active or the command was clipped.

    ``limit`` and ``clipped`` are bool arrays of one shape, (T,) or (N, T); returns
    ``limit | clipped``, the ``Trajectory.mask``.
    """
    return limit | clipped
