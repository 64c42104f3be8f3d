"""Incremental discovery: new primitives learned from what the known ones leave unexplained.

Section 5: "if one already knows all but one primitive behavior present in the scene, it is
possible to identify the unexplained parts of the behavior and learn it as a new primitive."
The known atoms stay fixed; only the new ones move, by Levenberg–Marquardt steps on the
variable-projection loss L(D, A*(D)) restricted to their block (the full learner's
"projected" D-step). They start from the leading directions of the per-demonstration residual
estimates, and from ``n_init − 1`` random directions; the lowest loss is kept.
"""

from __future__ import annotations

import numpy as np

from .estimator import DictionaryEstimator
from .features import RBFFeatures
from .optimize import best_of
from .regression import as_demo_stats
from .steps import AStep, PackedGram, lm_step, unit_atoms
from .validation import check_dictionary, check_nonneg, check_positive_int

__all__ = ["IncrementalDictionaryLearner"]


def _residual_directions(stats, known, n_new, ridge, rel=1e-3):
    """Leading directions, orthogonal to span(known), of the ridge estimates of what the
    known atoms leave unexplained in each demonstration: (F, n_new)."""
    a = AStep(stats, known, ridge).coefficients
    residual = stats.moment - np.matmul(stats.gram, (a @ known.T)[..., None])[..., 0]
    eps = max(stats.relative_ridge(rel), 1e-300)
    betas = np.linalg.solve(stats.gram + eps * np.eye(stats.n_features),
                            residual[..., None])[..., 0]
    basis, _ = np.linalg.qr(known)
    betas -= (betas @ basis) @ basis.T
    _, _, vt = np.linalg.svd(betas, full_matrices=False)
    return vt[:n_new].T.copy()


class IncrementalDictionaryLearner(DictionaryEstimator):
    """Learn ``n_new`` atoms beside K₀ known ones, which stay fixed (section 5).

    Parameters
    ----------
    features : RBFFeatures
    known : array of shape (F, K₀)
        The primitives already known.
    n_new : int, default 1
    lam : float, default 1.0
    ridge : float, default 0.0
        Ridge on the coefficients.
    positive : bool, default False
        Non-negative coefficients.
    max_iter : int, default 200
    tol : float, default 1e-8
        Stop when a step lowers the loss by less than tol times the loss.
    n_init : int, default 3
        Starts: the residual directions, then random ones.
    random_state : None, int or numpy.random.Generator

    Attributes
    ----------
    components_ : ndarray of shape (F, K₀ + n_new)
        The known atoms, then the new ones (unit norm).
    new_atoms_ : ndarray of shape (F, n_new)
    coefficients_ : ndarray of shape (N, K₀ + n_new)
    loss_history_ : list of float
    n_iter_ : int
    """

    def __init__(self, features: RBFFeatures, known, n_new=1, *, lam=1.0, ridge=0.0,
                 positive=False, max_iter=200, tol=1e-8, n_init=3, random_state=None):
        self.features = features
        self.known = known
        self.n_new = n_new
        self.lam = lam
        self.ridge = ridge
        self.positive = positive
        self.max_iter = max_iter
        self.tol = tol
        self.n_init = n_init
        self.random_state = random_state

    def fit(self, demonstrations):
        """Learn the new atoms from demonstrations (Trajectory sequence or DemoStats)."""
        stats = as_demo_stats(demonstrations, self.features, self.lam)
        f = stats.n_features
        known = check_dictionary(self.known, f, "known")
        n_new = check_positive_int(self.n_new, "n_new")
        if known.shape[1] + n_new > f:
            raise ValueError(f"n_new: expected K₀ + n_new <= F = {f}, got "
                             f"{known.shape[1]} + {n_new}")
        ridge = check_nonneg(self.ridge, "ridge")
        max_iter = check_positive_int(self.max_iter, "max_iter")
        tol = check_nonneg(self.tol, "tol")
        n_init = check_positive_int(self.n_init, "n_init")
        packed = PackedGram(stats)
        rng = np.random.default_rng(self.random_state)

        def run(index):
            start = (_residual_directions(stats, known, n_new, ridge) if index == 0
                     else rng.standard_normal((f, n_new)))
            return self._descend(stats, packed, known, unit_atoms(start), ridge, max_iter, tol)

        new, step, history, n_iter = best_of(n_init, run, lambda result: result[2][-1])
        self.components_ = np.hstack([known, new])
        self.new_atoms_ = new
        self.coefficients_ = step.coefficients
        self.loss_history_ = history
        self.n_iter_ = n_iter
        return self

    def _descend(self, stats, packed, known, new, ridge, max_iter, tol):
        """LM steps on the new atoms only, from ``new``: (new, last A-step, history, n_iter)."""
        positive = bool(self.positive)
        k0 = known.shape[1]
        dictionary = np.hstack([known, new])
        moving = np.arange(k0, dictionary.shape[1])
        step = AStep(stats, dictionary, ridge, positive)
        history, mu, n_iter = [step.objective], 1e-3, 0
        while n_iter < max_iter:
            n_iter += 1
            dictionary, step, mu = lm_step(packed, stats, dictionary, step, mu, ridge=ridge,
                                            positive=positive, l1=0.0, moving=moving)
            history.append(step.objective)
            if history[-2] - history[-1] <= tol * abs(history[-2]):
                break
        return dictionary[:, k0:], step, history, n_iter
