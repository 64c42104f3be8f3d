"""Features of a body's joint angles through its kinematics: φ(FK(q)) and J(q) = ∂φ/∂x · J_FK(q).

The tasks stay costs f(x) = φ(x)ᵀβ on the task-space point x = FK(q) (an arm's hand); the
demonstrator of eq. 1 descends them in joint space, u = −λ J(q)ᵀβ, with the chain rule's
Jacobian. Eq. 2 and every learner only call ``phi`` and ``jacobian``, so they run unchanged on
these features. The kinematic map is supplied as functions: ``ifc`` never sees the body.
"""

from __future__ import annotations

import numpy as np

from .features import RBFFeatures

__all__ = ["KinematicFeatures"]


class KinematicFeatures:
    """Task-space features composed with a kinematic map.

    Parameters
    ----------
    features : RBFFeatures
        φ on the task space (S = 2 for a planar hand), its box and grid.
    forward : callable (..., J) → (..., S)
        The kinematic map x = FK(q).
    jacobian : callable (..., J) → (..., S, J)
        Its Jacobian J_FK(q) = ∂x/∂q.
    inverse : callable (..., S) → (..., J), optional
        A right inverse of ``forward`` on the box (FK(inverse(x)) = x); it defines the joint
        states of ``state_grid``. Without one, ``state_grid`` raises.
    n_joints : int
        J, the joint-space dimension.

    Attributes
    ----------
    n_features, n_states : int
        F (the task features') and J: φ maps joint states (..., J) to (..., F).
    """

    def __init__(self, features: RBFFeatures, forward, jacobian, *, n_joints, inverse=None):
        if not callable(forward) or not callable(jacobian):
            raise TypeError(f"forward, jacobian: expected callables, got "
                            f"{type(forward).__name__}, {type(jacobian).__name__}")
        if inverse is not None and not callable(inverse):
            raise TypeError(f"inverse: expected a callable or None, got {type(inverse).__name__}")
        n_joints = int(n_joints)
        if n_joints < 1:
            raise ValueError(f"n_joints: expected an int >= 1, got {n_joints}")
        self.task_features = features
        self.forward, self.fk_jacobian, self.inverse = forward, jacobian, inverse
        self.n_features, self.n_states = features.n_features, n_joints

    def __repr__(self):
        return (f"KinematicFeatures({self.task_features!r}, n_joints={self.n_states}, "
                f"forward={getattr(self.forward, '__self__', self.forward)!r})")

    def roughness(self):
        """The task features' thin-plate roughness R (F, F): smoothness of f over the task box."""
        return self.task_features.roughness()

    def _check(self, q):
        q = np.asarray(q, dtype=float)
        if q.ndim < 1 or q.shape[-1] != self.n_states:
            raise ValueError(f"q: expected joint states of shape (..., {self.n_states}), got "
                             f"{q.shape}")
        return q

    def phi(self, q):
        """φ(FK(q)): shape (..., J) → (..., F)."""
        return self.task_features.phi(self.forward(self._check(q)))

    def jacobian(self, q):
        """J(q) = ∂φ/∂x(FK(q)) · J_FK(q): shape (..., J) → (..., F, J) (eq. 1)."""
        return self.phi_and_jacobian(q)[1]

    def phi_and_jacobian(self, q):
        """Both φ(FK(q)) (..., F) and J(q) (..., F, J), with one FK and one exponential."""
        q = self._check(q)
        phi, dphi = self.task_features.phi_and_jacobian(self.forward(q))   # (..., F, S)
        jac = self.fk_jacobian(q)                                           # (..., S, J)
        return phi, np.einsum("...fs,...sj->...fj", dphi, jac)

    def state_grid(self, resolution=41):
        """The joint states whose task points are the task box's uniform grid: (G, J).

        The grid of ``fields.state_grid`` on the task features' box, mapped back by
        ``inverse``; so a field measured on it weighs the task box uniformly, as on a body
        whose joint space is the task space.
        """
        if self.inverse is None:
            raise ValueError("state_grid: these features have no inverse kinematics; pass "
                             "inverse= to KinematicFeatures")
        axes = [np.linspace(lo, hi, resolution)
                for lo, hi in zip(self.task_features.low, self.task_features.high)]
        points = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(
            -1, self.task_features.n_states)
        return np.asarray(self.inverse(points), dtype=float)
