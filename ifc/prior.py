"""A Gaussian prior on the mixing coefficients, fitted from the training demonstrations (eq. 6).

The flat A-step of eq. 6 infers a new task's coefficients from its one demonstration alone,
a_i = (DᵀG_iD)⁻¹Dᵀh_i. Under observation noise that estimate is poor along directions the
demonstration barely excites. The dictionary learner knows more: the training demonstrations'
coefficients A tell how tasks are distributed. Empirical Bayes turns that into a prior
a ~ N(μ, Σ), μ and Σ the mean and covariance of A, and the residual variance σ̂² of the
training fit into the noise level of eq. 5's Gaussian model. The posterior mode is

    a_i = argmin_a ‖Y_i − Φ_i D a‖² + s·σ̂²·(a − μ)ᵀΣ⁻¹(a − μ)
        = (DᵀG_iD + s·σ̂²·Σ⁻¹)⁻¹ (Dᵀh_i + s·σ̂²·Σ⁻¹μ),

with s = 1 the plain empirical-Bayes weight and s validated otherwise. Noise-free, σ̂² ≈ 0 and
this is eq. 6.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .linalg import batched_solve
from .regression import DemoStats
from .regularizers import nonneg_qp, sparse_nonneg_qp
from .steps import dictionary_loss, reduced_grams
from .validation import check_coefficients, check_dictionary, check_max_support, check_nonneg

__all__ = ["CoefficientPrior", "infer_with_prior"]


@dataclasses.dataclass(frozen=True)
class CoefficientPrior:
    """a ~ N(mean, precision⁻¹), and the training fit's residual variance per sample."""

    mean: np.ndarray
    """μ, shape (K,)."""
    precision: np.ndarray
    """Σ⁻¹, shape (K, K)."""
    noise_variance: float
    """σ̂², eq. 5's loss per scalar sample of the training fit."""

    @classmethod
    def fit(cls, stats: DemoStats, dictionary, coefficients, shrinkage=1e-3):
        """The prior of the training demonstrations' coefficients A (N, K) on D (F, K).

        Σ is A's covariance plus ``shrinkage`` times its mean variance on the diagonal, so
        that a direction no training task used is unlikely, not impossible.
        """
        dictionary = check_dictionary(dictionary, stats.n_features)
        coefficients = check_coefficients(coefficients, len(stats))
        if coefficients.shape[1] != dictionary.shape[1]:
            raise ValueError(f"coefficients: expected {dictionary.shape[1]} columns (the "
                             f"dictionary's atoms), got {coefficients.shape[1]}")
        shrinkage = check_nonneg(shrinkage, "shrinkage")
        centred = coefficients - coefficients.mean(axis=0)
        cov = centred.T @ centred / max(len(coefficients) - 1, 1)
        loss = max(dictionary_loss(stats, dictionary, coefficients), 0.0)
        return cls.from_moments(coefficients.mean(axis=0), cov,
                                loss / max(int(stats.n_samples.sum()), 1), shrinkage)

    @classmethod
    def from_moments(cls, mean, cov, noise_variance, shrinkage=1e-3):
        """The prior N(mean (K,), cov (K, K)), Σ's diagonal floored at ``shrinkage`` times
        its mean variance (``fit``), with σ² = ``noise_variance``."""
        k = len(mean)
        floor = max(np.trace(cov) / k, 1e-12) * max(shrinkage, 1e-12)
        precision = np.linalg.inv(cov + floor * np.eye(k))
        return cls(mean, (precision + precision.T) / 2, noise_variance)


def infer_with_prior(stats: DemoStats, dictionary, prior: CoefficientPrior, scale=1.0,
                     ridge=0.0, positive=False, max_support=None):
    """Each demonstration's posterior-mode coefficients (module docstring): (M, K).

    ``scale`` is s, the weight of the prior relative to empirical Bayes; 0 gives eq. 6.
    ``ridge`` adds ridge·‖D a‖², a ridge on the cost β = D a (it keeps a demonstration that
    barely moved determinate). Unlike the A-step's ridge·‖a‖² it does not depend on the
    atoms' basis: with ``scale`` 0, D R infers the same β as D for any invertible R (K, K).
    (The prior's Σ moves with the basis too, but not its floor, ``from_moments``.)
    ``positive`` keeps the coefficients non-negative; ``max_support`` s keeps them
    non-negative with at most s non-zeros (the best support, ``sparse_nonneg_qp``): the prior
    then holds back the large weights with which a few atoms can fit a demonstration that
    barely moved.
    """
    dictionary = check_dictionary(dictionary, stats.n_features)
    scale = check_nonneg(scale, "scale")
    ridge = check_nonneg(ridge, "ridge")
    k = dictionary.shape[1]
    if prior.mean.shape != (k,):
        raise ValueError(f"prior: expected {k} coefficients (the dictionary's atoms), got "
                         f"mean of shape {prior.mean.shape}")
    system = reduced_grams(stats, dictionary)[1]                          # Dᵀ G_i D
    weight = scale * prior.noise_variance * prior.precision              # (K, K)
    b = stats.moment @ dictionary + weight @ prior.mean
    system = system + weight + ridge * (dictionary.T @ dictionary)
    if max_support is not None:
        return sparse_nonneg_qp(system, b, check_max_support(max_support, k))
    if positive:
        return nonneg_qp(system, b)
    return batched_solve(system, b)
