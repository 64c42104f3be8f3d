"""``DemonstratorPolicy``: the demonstrator of eq. 1, −λ J(q)ᵀ β clipped to the actuator range."""

from __future__ import annotations

import numpy as np

from ifc_bench.ifc import GradientPolicy

from .observation import position_of

__all__ = ["DemonstratorPolicy"]


class DemonstratorPolicy(GradientPolicy):
    """The demonstrator's policy: observation [q, q̇] (..., 4) -> −λ J(q)ᵀ β clipped to ctrl_range.

    It reads the position q only (eq. 1 is a state feedback on q); positions (..., 2) are
    accepted as well, as ``ifc.GradientPolicy`` takes them.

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
        """The policy with the features and actuator ranges of a SliderEnv or ArmEnv (or
        wrapper); the arm's are its ``joint_features``, φ(FK(q)) of the joint angles."""
        base = env.unwrapped
        return cls(getattr(base, "joint_features", base.features), beta, lam, base.ctrl_range)

    def raw(self, obs):
        """The unclipped command −λ J(q)ᵀ β at the positions of obs (..., 4) or (..., 2): (..., 2)."""
        return super().raw(position_of(obs))

    def command(self, obs):
        """(clipped, raw) commands for observation(s) obs (..., 4) or positions (..., 2)."""
        raw = self.raw(obs)
        return np.clip(raw, self.ctrl_range[:, 0], self.ctrl_range[:, 1]), raw
