"""Behavior cloning: a policy regressed from the cost features straight to the commands.

v(q) = Wᵀ φ(q) with W (F×S) fitted per demonstration by ridge least squares on the
demonstrator's recorded commands. It shares the features of the cost-based learners but has
no cost structure: nothing ties its S output maps to the gradient of one function.
"""

from __future__ import annotations

import numpy as np

from .estimator import Estimator
from .features import RBFFeatures
from .trajectory import as_trajectories
from .validation import check_is_fitted, check_nonneg

__all__ = ["BehaviorCloning"]


class BehaviorCloning(Estimator):
    """Per-demonstration linear policy on the features, v(q) = W_iᵀ φ(q).

    Parameters
    ----------
    features : RBFFeatures
    ridge : float, default 1e-6
        Ridge on φᵀφ, relative to its mean diagonal.

    Attributes
    ----------
    coef_ : ndarray of shape (N, F, S)
        W_i of each fitted demonstration.
    """

    def __init__(self, features: RBFFeatures, *, ridge=1e-6):
        self.features = features
        self.ridge = ridge

    def fit(self, demonstrations):
        """Fit W_i on every transition of each demonstration (a sequence of Trajectory)."""
        ridge = check_nonneg(self.ridge, "ridge")
        demonstrations = as_trajectories(demonstrations)
        coef = []
        for i, traj in enumerate(demonstrations):
            if not np.all(np.isfinite(traj.positions[:-1])):
                raise ValueError(f"demonstrations: demonstration {i} has non-finite positions")
            phi = self.features.phi(traj.positions[:-1])                  # (T, F)
            gram = phi.T @ phi
            gram[np.diag_indices_from(gram)] += ridge * max(np.trace(gram), 1e-300) / len(gram)
            coef.append(np.linalg.solve(gram, phi.T @ traj.commands))    # (F, S)
        self.coef_ = np.stack(coef)
        return self

    def policy(self, index=None):
        """The fitted policies as one batched callable q (M, S) → v (M, S).

        ``index`` (M,) picks the demonstration whose policy drives each row; by default row i
        follows demonstration i.
        """
        check_is_fitted(self, "coef_")
        weights = self.coef_ if index is None else self.coef_[np.asarray(index)]
        return lambda q: np.einsum("mf,mfs->ms", self.features.phi(q), weights)

    def field(self, q):
        """Every fitted policy's commands at the same G states q (G, S): (N, G, S)."""
        check_is_fitted(self, "coef_")
        return np.einsum("gf,nfs->ngs", self.features.phi(q), self.coef_)
