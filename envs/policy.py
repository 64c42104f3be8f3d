"""``DemonstratorPolicy``: the demonstrator of eq. 1, −λ J(q)ᵀ β clipped to the actuator range."""

from __future__ import annotations

import numpy as np

from ifc import GradientPolicy

__all__ = ["DemonstratorPolicy"]


class DemonstratorPolicy(GradientPolicy):
    """The demonstrator's policy: observation q (2,) -> −λ J(q)ᵀ β clipped to ctrl_range.

    Parameters
    ----------
    features : ifc.RBFFeatures
    beta : array of shape (F,)
        The task.
    lam : float, > 0
        λ of eq. 1.
    ctrl_range : array of shape (2, 2)
        [[lo, hi]] per actuator (``SliderEnv.ctrl_range``), m/s.
    """

    def __init__(self, features, beta, lam, ctrl_range):
        """Validate and store (see the class docstring); ctrl_range is required."""
        if ctrl_range is None:
            raise ValueError("ctrl_range: expected the actuator ranges, shape (2, 2), got None")
        super().__init__(features, beta, lam, ctrl_range)

    @classmethod
    def for_env(cls, env, beta, lam):
        """The policy with the features and actuator ranges of a SliderEnv (or wrapper)."""
        base = env.unwrapped
        return cls(base.features, beta, lam, base.ctrl_range)

    def command(self, obs):
        """(clipped, raw) commands for observation(s) obs (..., 2): both (..., 2)."""
        raw = self.raw(obs)
        return np.clip(raw, self.ctrl_range[:, 0], self.ctrl_range[:, 1]), raw
