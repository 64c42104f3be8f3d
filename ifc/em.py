"""Dictionary learning by expectation–maximization on the Gaussian model of eq. 5.

Eq. 5 is the likelihood of Y_i = Φ_i D a_i + ε, ε ~ N(0, σ²I). Alternating minimization
(``dictionary``) fits each demonstration's a_i as a free parameter; under observation noise
the noisy a_i then pull D towards the noise. With a Gaussian prior a_i ~ N(μ, Σ) (the
empirical prior of ``ifc.prior``), EM integrates the coefficients out instead:

- E-step: the posterior of a_i is Gaussian, precision Λ_i = DᵀG_iD/σ² + Σ⁻¹, mean
  m_i = Λ_i⁻¹(Dᵀh_i/σ² + Σ⁻¹μ); its second moment is S_i = Λ_i⁻¹ + m_i m_iᵀ.
- M-step: D minimizes Σ_i E‖Y_i − Φ_i D a_i‖², one linear solve
  [Σ_i S_i ⊗ G_i] vec(D) = Σ_i m_i ⊗ h_i (``PackedGram.normal_equations``); then
  μ = mean m_i, Σ = mean S_i − μμᵀ (plus shrinkage), σ² = Σ_i E‖Y_i − Φ_i D a_i‖² per sample.

Without the roughness prior and the shrinkage, no iteration lowers the marginal likelihood.
Noise-free, σ² → 0 and EM is alternating least squares: started from an alternating fit it
stays there. Under noise it moves the atoms that the noisy coefficients had pulled astray.
"""

from __future__ import annotations

import numpy as np

from .linalg import solve_psd
from .prior import CoefficientPrior
from .regression import DemoStats
from .steps import PackedGram, reduced_grams
from .validation import check_coefficients, check_dictionary, check_nonneg, check_positive_int

__all__ = ["em_dictionary"]


def _posterior(stats: DemoStats, dictionary, prior: CoefficientPrior):
    """Posterior means (N, K) and second moments (N, K, K) of every a_i."""
    m = reduced_grams(stats, dictionary)[1]
    variance = max(prior.noise_variance, 1e-300)
    precision = m / variance + prior.precision
    cov = np.linalg.inv(precision)
    cov = (cov + np.swapaxes(cov, 1, 2)) / 2
    rhs = stats.moment @ dictionary / variance + prior.precision @ prior.mean
    mean = np.matmul(cov, rhs[..., None])[..., 0]
    return mean, cov + mean[:, :, None] * mean[:, None, :]


def em_dictionary(stats: DemoStats, dictionary, coefficients, *, penalized=None, n_iter=200,
                  tol=1e-7, shrinkage=1e-3):
    """Refine a dictionary by EM (module docstring), from D (F, K) and its coefficients A (N, K).

    Parameters
    ----------
    stats : DemoStats
        The demonstrations; σ² is measured on them.
    dictionary, coefficients : arrays (F, K), (N, K)
        The start, e.g. a ``DictionaryLearner``'s ``components_`` and ``coefficients_``.
    penalized : DemoStats or None
        The same statistics with a roughness prior (``DemoStats.with_roughness``), used in
        both steps as the learner uses them; default ``stats``.
    n_iter : int, default 200
        EM iterations at most.
    tol : float, default 1e-7
        Stop when an iteration moves the unit-norm atoms by less than this (Frobenius).
    shrinkage : float, default 1e-3
        Σ's diagonal floor, relative to its mean variance (``CoefficientPrior.fit``).

    Returns
    -------
    dictionary : array (F, K), unit-norm atoms
    prior : CoefficientPrior
        μ, Σ⁻¹ and σ² at the last iteration, in the returned dictionary's scale.
    n_iter : int
        Iterations run.
    """
    dictionary = check_dictionary(dictionary, stats.n_features)
    coefficients = check_coefficients(coefficients, len(stats))
    n_iter = check_positive_int(n_iter, "n_iter")
    tol = check_nonneg(tol, "tol")
    shrinkage = check_nonneg(shrinkage, "shrinkage")
    penalized = stats if penalized is None else penalized
    packed = PackedGram(penalized)
    prior = CoefficientPrior.fit(stats, dictionary, coefficients, shrinkage)
    k = dictionary.shape[1]
    n_samples = max(int(stats.n_samples.sum()), 1)
    done = 0
    for done in range(1, n_iter + 1):
        mean, second = _posterior(penalized, dictionary, prior)
        q, r = packed.normal_equations(mean, second=second)
        new = solve_psd(q, r).reshape(k, packed.f).T
        norms = np.linalg.norm(new, axis=0)
        norms = np.where(norms > 0, norms, 1.0)
        new = new / norms
        mean, second = mean * norms, second * np.outer(norms, norms)   # a in the new scale
        mu = mean.mean(axis=0)
        # E‖Y − ΦDa‖² = yy − 2 hᵀD m + tr(DᵀGD S), on the unpenalized data.
        expected = (stats.yy.sum() - 2 * np.vdot(stats.moment @ new, mean)
                    + np.einsum("nkl,nlk->", reduced_grams(stats, new)[1], second))
        prior = CoefficientPrior.from_moments(mu, second.mean(axis=0) - np.outer(mu, mu),
                                              max(float(expected), 0.0) / n_samples,
                                              shrinkage)
        moved = np.linalg.norm(new - dictionary)
        dictionary = new
        if moved < tol:
            break
    return dictionary, prior, done
