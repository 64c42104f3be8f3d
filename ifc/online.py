"""Online dictionary learning: demonstrations arrive in batches (section 5; Mairal et al. 2010).

The exact D-step of equation 5 needs only Σ_i (a_i a_iᵀ) ⊗ G_i and Σ_i a_i ⊗ h_i. An online
learner keeps these two sums, of sizes (F·K)² and F·K, and adds each new batch's terms with
the coefficients it infers for it, as online dictionary learning does: its memory does not
grow with the number of demonstrations seen, and old demonstrations are never revisited.
"""

from __future__ import annotations

import numpy as np

from .dictionary import (_AStep, _check_n_components, _check_positive_int, _flat_subspace,
                         _Packed, _solve_psd, _unit_atoms, infer_coefficients)
from .features import RBFFeatures
from .validation import as_demo_stats, check_is_fitted, check_nonneg

__all__ = ["OnlineDictionaryLearner"]


class OnlineDictionaryLearner:
    """Learn D from demonstrations that arrive over time, in constant memory.

    Parameters
    ----------
    features : RBFFeatures
    n_components : int, default 6
        K, the number of primitive tasks.
    lam : float, default 1.0
        The policy gain λ of equation 1.
    ridge, positive, l1 :
        The coefficients' penalties and constraint, as in ``DictionaryLearner``.
    inner_iter : int, default 10
        Alternations between the new batch's A-step and the D-step per ``partial_fit``.
    forget : float, default 2.0
        Before a batch is added, the sums are scaled by (n_seen / (n_seen + n_batch))^forget
        (Mairal et al.'s β_t): 0 keeps every past term at full weight; larger values let the
        early demonstrations, coded with a poor dictionary, fade.
    random_state : None, int or numpy.random.Generator
        Used only when the first batch has fewer than K demonstrations (random atoms).

    Attributes
    ----------
    components_ : ndarray of shape (F, K)
    quadratic_ : ndarray of shape (F·K, F·K)
        The weighted Σ of (a_i a_iᵀ) ⊗ G_i over the demonstrations seen.
    linear_ : ndarray of shape (F·K,)
        The weighted Σ of a_i ⊗ h_i.
    n_seen_ : int
        Demonstrations seen so far.
    """

    def __init__(self, features: RBFFeatures, n_components=6, *, lam=1.0, ridge=0.0,
                 positive=False, l1=0.0, inner_iter=10, forget=2.0, random_state=None):
        self.features = features
        self.n_components = n_components
        self.lam = lam
        self.ridge = ridge
        self.positive = positive
        self.l1 = l1
        self.inner_iter = inner_iter
        self.forget = forget
        self.random_state = random_state

    def partial_fit(self, demonstrations):
        """Update D with a batch of demonstrations (Trajectory sequence or DemoStats)."""
        ridge = check_nonneg(self.ridge, "ridge")
        l1 = check_nonneg(self.l1, "l1")
        forget = check_nonneg(self.forget, "forget")
        inner_iter = _check_positive_int(self.inner_iter, "inner_iter")
        stats = as_demo_stats(demonstrations, self.features, self.lam)
        f = stats.n_features
        k = _check_n_components(self.n_components, f, f)
        if not hasattr(self, "components_"):
            if len(stats) >= k:
                dictionary = _flat_subspace(stats, k)
            else:
                dictionary = np.random.default_rng(self.random_state).standard_normal((f, k))
            self.components_ = _unit_atoms(dictionary)
            self.quadratic_ = np.zeros((f * k, f * k))
            self.linear_ = np.zeros(f * k)
            self.n_seen_ = 0
        decay = (self.n_seen_ / (self.n_seen_ + len(stats))) ** forget
        quadratic, linear = decay * self.quadratic_, decay * self.linear_
        packed = _Packed(stats)
        dictionary = self.components_
        for _ in range(inner_iter):
            a = _AStep(stats, dictionary, ridge, bool(self.positive), l1).coefficients
            q, r = packed.normal_equations(a)
            system = quadratic + q
            # A tiny jitter keeps the first, possibly rank-deficient, solves bounded.
            system[np.diag_indices_from(system)] += 1e-12 * max(np.trace(system) / len(system),
                                                                1e-300)
            dictionary = _solve_psd(system, linear + r).reshape(k, f).T
        self.quadratic_, self.linear_ = quadratic + q, linear + r
        self.components_ = dictionary
        self.n_seen_ += len(stats)
        return self

    def fit(self, demonstrations):
        """Forget what was learned, then learn from one batch."""
        for name in ("components_", "quadratic_", "linear_", "n_seen_"):
            if hasattr(self, name):
                delattr(self, name)
        return self.partial_fit(demonstrations)

    def transform(self, demonstrations):
        """Coefficients of demonstrations on the current D (equation 6): (M, K)."""
        check_is_fitted(self, "components_")
        stats = as_demo_stats(demonstrations, self.features, self.lam)
        return infer_coefficients(stats, self.components_, self.ridge, bool(self.positive),
                                  self.l1)
