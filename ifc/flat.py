"""The flat imitator: one task inferred from one demonstration (Brillinger; section 3.2, eq. 3).

Besides the imitator, the per-demonstration estimates give the batch learner its ``"flat"``
initialization: the leading K-dimensional subspace of the ridge estimates (``flat_subspace``).
"""

from __future__ import annotations

import numpy as np

from .features import RBFFeatures
from .estimator import Estimator
from .regression import DemoStats, as_demo_stats
from .validation import check_is_fitted, check_nonneg

__all__ = ["FlatImitator", "flat_betas", "flat_subspace"]


def flat_betas(stats: DemoStats, ridge=0.0):
    """β_i = (G_i + ridge·I)⁻¹ h_i for every demonstration (eq. 3, optionally ridge).

    Returns an array of shape (N, F).
    """
    ridge = check_nonneg(ridge, "ridge")
    n_features = stats.n_features
    if ridge == 0:
        short = np.flatnonzero(stats.n_samples < n_features)
        if short.size:
            i = short[0]
            raise ValueError(
                f"demonstrations: demonstration {i} has {stats.n_samples[i]} usable samples "
                f"for {n_features} unknowns; give a longer demonstration or ridge > 0")
    gram = stats.gram + ridge * np.eye(n_features)
    try:
        return np.linalg.solve(gram, stats.moment[..., None])[..., 0]
    except np.linalg.LinAlgError:
        # Exactly singular: the minimum-norm least-squares solution, one demonstration a time.
        return np.stack([np.linalg.lstsq(g, h, rcond=None)[0]
                         for g, h in zip(gram, stats.moment)])


def flat_subspace(stats: DemoStats, k, rel_ridge=1e-3):
    """The leading K-dimensional subspace of per-demonstration ridge flat estimates (F, K).

    The ridge is ``rel_ridge`` relative to the Gram matrices' mean diagonal.
    """
    betas = flat_betas(stats, max(stats.relative_ridge(rel_ridge), 1e-300))
    _, _, vt = np.linalg.svd(betas, full_matrices=False)
    return vt[:k].T.copy()


class FlatImitator(Estimator):
    """Infer each demonstration's task parameters β directly, with no dictionary (eq. 3).

    Parameters
    ----------
    features : RBFFeatures
        The cost features φ; F = features.n_features.
    lam : float, default 1.0
        The policy gain λ of eq. 1.
    ridge : float, default 0.0
        Ridge penalty added to ΦᵀΦ, in the units of ΦᵀΦ. 0 is the paper's least squares.

    Attributes
    ----------
    coef_ : ndarray of shape (N, F)
        β_i of each fitted demonstration.
    """

    def __init__(self, features: RBFFeatures, *, lam=1.0, ridge=0.0):
        self.features = features
        self.lam = lam
        self.ridge = ridge

    def fit(self, demonstrations):
        """Fit β for each demonstration (a Trajectory, a sequence of them, or DemoStats)."""
        stats = as_demo_stats(demonstrations, self.features, self.lam)
        self.coef_ = flat_betas(stats, self.ridge)
        return self

    def betas(self, demonstrations=None):
        """Task parameters β (N, F) of demonstrations by eq. 3, or, if None, the fitted ``coef_``.

        Each demonstration has its own β, so there is no held-out loss and no ``score``.
        """
        check_is_fitted(self, "coef_")
        if demonstrations is None:
            return self.coef_
        return flat_betas(as_demo_stats(demonstrations, self.features, self.lam), self.ridge)
