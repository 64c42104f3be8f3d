"""``HandTask``: a cost task written on the hand, for a body whose joint state is not the hand's.

The slider's tasks (``envs.task``) read the state q as the point the cost is written on. On
the arm that point is the hand, x = FK(q): ``HandTask`` wraps a ``CostTask`` (one body) or a
``CostTaskBatch`` (N) and maps every state it is given through the forward kinematics first,
so the reward is −(f(x_{t+1}) + α ‖(x_{t+1} − x_t) / dt‖²) with the hand's velocity.
"""

from __future__ import annotations

import numpy as np

__all__ = ["HandTask"]


class HandTask:
    """A CostTask or CostTaskBatch whose states are joint states q, mapped to x = forward(q).

    Parameters
    ----------
    task : envs.task.CostTask or CostTaskBatch
        The task on the hand's position (its features live on the task box).
    forward : callable (..., J) -> (..., 2)
        The forward kinematics.
    """

    def __init__(self, task, forward):
        self._inner, self.forward = task, forward

    def __getattr__(self, name):
        """Everything that takes no state (features, alpha, beta, set, draw, ...) is the task's."""
        if name == "_inner":  # not yet set (e.g. while copying): no recursion
            raise AttributeError(name)
        return getattr(self._inner, name)

    def cost(self, q):
        """f(FK(q)): (..., J) -> (...)."""
        return self._inner.cost(self.forward(q))

    def start_info(self, *args):
        """The task's reset info at the hand: (q) for one body, (which, q, coefficients) for N."""
        if len(args) == 1:
            return self._inner.start_info(self.forward(args[0]))
        which, q, *rest = args
        return self._inner.start_info(which, self.forward(q), *rest)

    def reward(self, q, before, after, dt):
        """One body's (reward, terms) for the step to q from ``before`` to ``after`` (joint
        states), on the hand."""
        hands = self.forward(np.array([before, after]))
        return self._inner.reward(hands[1], hands[0].tolist(), hands[1].tolist(), dt)

    def rewards(self, stepped, before, after, dt):
        """N bodies' (rewards, terms) from joint states before, after (N, J), on the hands."""
        return self._inner.rewards(stepped, self.forward(before), self.forward(after), dt)

    def image(self, low, high, width: int, height: int):
        """The cost on the task box [low, high] (the hand's, not the joints'): (height, width)."""
        return self._inner.image(low, high, width, height)
