"""Tasks: linear cost functions f(q) = φ(q)ᵀβ, their mixing β = D a, and the descent policy.

A primitive task is a column of the dictionary D (F×K); a mixed task has coefficients a (K,)
and parameter β = D a (section 3.3). The demonstrator and the imitator both move by local
descent on f: dq/dt = −λ J(q)ᵀ β (eq. 1).
"""

from __future__ import annotations

import numpy as np

from .features import RBFFeatures
from .validation import check_lam

__all__ = ["CostFunction", "GradientPolicy", "mix", "descent_velocity"]


def _as_beta(beta, features, name="beta"):
    beta = np.asarray(beta, dtype=float)
    if beta.shape[-1:] != (features.n_features,):
        raise ValueError(f"{name}: expected shape (..., {features.n_features}), got {beta.shape}")
    if not np.all(np.isfinite(beta)):
        raise ValueError(f"{name}: expected finite values, got non-finite entries")
    return beta


def mix(dictionary, coefficients):
    """Mixed task parameters β = D a (section 3.3): eq. 2 with them is eq. 4, Yⁱ = ΦⁱDaⁱ.

    Parameters
    ----------
    dictionary : array of shape (F, K)
    coefficients : array of shape (K,) or (N, K)

    Returns
    -------
    beta : array of shape (F,) or (N, F)
    """
    dictionary = np.asarray(dictionary, dtype=float)
    coefficients = np.asarray(coefficients, dtype=float)
    if dictionary.ndim != 2:
        raise ValueError(f"dictionary: expected shape (F, K), got {dictionary.shape}")
    if coefficients.shape[-1:] != dictionary.shape[1:] or coefficients.ndim > 2:
        raise ValueError(
            f"coefficients: expected shape ({dictionary.shape[1]},) or "
            f"(N, {dictionary.shape[1]}) to match dictionary {dictionary.shape}, "
            f"got {coefficients.shape}")
    return coefficients @ dictionary.T


def descent_velocity(features, beta, q, lam=1.0):
    """The descent command v = −λ J(q)ᵀ β (eq. 1).

    Parameters
    ----------
    features : RBFFeatures
    beta : array of shape (F,) or (..., F), broadcast against the batch of ``q``
    q : array of shape (..., S)
    lam : float

    Returns
    -------
    v : array of shape (..., S)
    """
    jac = features.jacobian(q)
    return -lam * np.einsum("...fs,...f->...s", jac, beta)


class CostFunction:
    """f(q) = φ(q)ᵀ β.

    Parameters
    ----------
    features : RBFFeatures
    beta : array of shape (F,)
    """

    def __init__(self, features: RBFFeatures, beta):
        self.features = features
        self.beta = _as_beta(beta, features)

    def __call__(self, q):
        """Cost values: shape (..., S) → (...)."""
        return self.features.phi(q) @ self.beta

    def gradient(self, q):
        """∇f(q) = J(q)ᵀ β: shape (..., S) → (..., S)."""
        return np.einsum("...fs,f->...s", self.features.jacobian(q), self.beta)

    def grid_values(self, resolution=64):
        """Cost on a resolution² grid over the feature box, for maps: shape (res, res), [iy, ix]."""
        xs = np.linspace(self.features.low[0], self.features.high[0], resolution)
        ys = np.linspace(self.features.low[1], self.features.high[1], resolution)
        qx, qy = np.meshgrid(xs, ys, indexing="xy")
        return self(np.stack([qx, qy], axis=-1))


class GradientPolicy:
    """The demonstrator's (and imitator's) policy v(q) = −λ J(q)ᵀ β (eq. 1).

    A plain callable from states (..., S) to velocity commands (..., S). With ``ctrl_range``
    the command is clipped to the actuator range, elementwise; ``raw(q)`` gives it unclipped.

    Parameters
    ----------
    features : RBFFeatures
    beta : array of shape (F,) or (N, F), one task per row of a batch of N states
    lam : float, > 0
    ctrl_range : array of shape (S, 2) or None
    """

    def __init__(self, features: RBFFeatures, beta, lam=1.0, ctrl_range=None):
        lam = check_lam(lam)
        self.features = features
        self.beta = _as_beta(beta, features)
        self.lam = lam
        if ctrl_range is not None:
            ctrl_range = np.asarray(ctrl_range, dtype=float)
            if ctrl_range.shape != (features.n_states, 2):
                raise ValueError(f"ctrl_range: expected shape ({features.n_states}, 2), "
                                 f"got {ctrl_range.shape}")
        self.ctrl_range = ctrl_range

    def raw(self, q):
        """The unclipped command −λ J(q)ᵀ β: (..., S) → (..., S)."""
        return descent_velocity(self.features, self.beta, q, self.lam)

    def __call__(self, q):
        v = self.raw(q)
        if self.ctrl_range is not None:
            v = np.clip(v, self.ctrl_range[:, 0], self.ctrl_range[:, 1])
        return v
