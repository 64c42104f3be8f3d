"""Trajectory data: what a demonstration records, and which of its transitions eq. 1 explains.

After imitation's ``data/types.py``. ``unexplained`` is the one definition of the mask that
every recorder (the kinematic rollout, the MuJoCo body, the dataset) should build.
"""

from __future__ import annotations

import dataclasses

import numpy as np

__all__ = ["Trajectory", "unexplained", "as_trajectories"]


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
        if not np.all(np.isfinite(commands)):
            bad = np.flatnonzero(~np.all(np.isfinite(commands), axis=1))
            raise ValueError(f"commands: expected finite values, got non-finite ones in "
                             f"transitions {bad[:10].tolist()}")
        if mask.shape != (n_steps,) or mask.dtype != bool:
            raise ValueError(f"mask: expected bool of shape ({n_steps},), "
                             f"got {mask.dtype} {mask.shape}")
        if not (isinstance(self.dt, (int, float, np.number)) and np.isfinite(self.dt)
                and self.dt > 0):
            raise ValueError(f"dt: expected a finite value > 0, got {self.dt!r}")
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


def _described(value):
    """A value as an error message shows it: arrays by dtype and shape, others by type."""
    if isinstance(value, np.ndarray):
        return f"an ndarray of shape {value.shape}"
    return f"a {type(value).__name__}"


def as_trajectories(value, name="demonstrations", expected="a Trajectory or a sequence of "
                    "Trajectory"):
    """``value`` as a non-empty list of Trajectory (a lone Trajectory becomes a list of one).

    Anything else raises a ValueError naming ``name``, what came and what was ``expected``.
    """
    if isinstance(value, Trajectory):
        return [value]
    if isinstance(value, (str, bytes, np.ndarray, dict)) or not hasattr(value, "__len__") \
            or not hasattr(value, "__getitem__"):
        raise ValueError(f"{name}: expected {expected}, got {_described(value)}")
    value = list(value)
    if not value:
        raise ValueError(f"{name}: expected at least one demonstration, got none")
    for i, item in enumerate(value):
        if not isinstance(item, Trajectory):
            raise ValueError(f"{name}[{i}]: expected a Trajectory, got {_described(item)}")
    return value
