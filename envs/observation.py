"""The slider's observation: the state (q, q̇) of the joints slide_x, slide_y, as [x, y, ẋ, ẏ].

The velocity servos carry state: a mass moving at the start of a control step keeps moving
for part of it, so the position alone is not Markov. Position and velocity together are the
whole state MuJoCo steps from (no actuator activation, no contact), as in dm_control's
point_mass and Gymnasium's Reacher-v5.
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

__all__ = ["POSITION", "VELOCITY", "SIZE", "observation_space", "observe", "position_of"]

POSITION = slice(0, 2)
"""Where the position q (m) of slide_x, slide_y sits in an observation."""
VELOCITY = slice(2, 4)
"""Where the velocity q̇ (m/s) of slide_x, slide_y sits in an observation."""
SIZE = 4
"""Length of one mass's observation."""


def observation_space(low, high) -> spaces.Box:
    """Box (4,): positions within the joint ranges [low, high] (2,), velocities unbounded."""
    inf = np.full(2, np.inf)
    return spaces.Box(np.concatenate((low, -inf)), np.concatenate((high, inf)),
                      dtype=np.float64)


def observe(qpos, qvel) -> np.ndarray:
    """The observation [q, q̇] of positions and velocities (..., 2): a new array (..., 4)."""
    return np.concatenate((qpos, qvel), axis=-1)


def position_of(obs) -> np.ndarray:
    """The position q (..., 2) of observations (..., 4); positions (..., 2) pass through."""
    obs = np.asarray(obs, dtype=np.float64)
    if obs.shape[-1:] == (SIZE,):
        return obs[..., POSITION]
    if obs.shape[-1:] == (2,):
        return obs
    raise ValueError(f"obs: expected observations [x, y, ẋ, ẏ] of shape (..., {SIZE}) or "
                     f"positions (..., 2), got shape {obs.shape}")
