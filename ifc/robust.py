"""Other regressions for equations 3 and 6: Huber (robust to outlying samples) and the lasso.

Section 5: "our algorithm is compatible with any regression method". Both solve the same
linear model Y = X w, X being Φ (flat imitator, eq. 3) or Φ D (coefficients, eq. 6).
"""

from __future__ import annotations

import numpy as np

from .dictionary import _nonneg_qp
from .regression import DemoStats
from .validation import check_nonneg

__all__ = ["huber_fit", "lasso_from_stats"]


def huber_fit(y, x, *, delta=1.345, ridge=0.0, max_iter=50, tol=1e-10):
    """argmin_w Σ_t ρ_c(y_t − x_tᵀw) + ridge‖w‖², Huber's ρ with c = delta·scale.

    The scale is the residuals' median absolute deviation (×1.4826), re-estimated at each
    iteratively-reweighted least-squares step, starting from least squares.

    Parameters
    ----------
    y : array of shape (M,)
    x : array of shape (M, P)
    delta : float, default 1.345 (95% efficiency for Gaussian residuals)
    ridge : float, default 0.0

    Returns
    -------
    w : array of shape (P,)
    """
    y = np.asarray(y, dtype=float)
    x = np.asarray(x, dtype=float)
    if x.ndim != 2 or y.shape != (x.shape[0],):
        raise ValueError(f"y, x: expected shapes (M,) and (M, P), got {y.shape} and {x.shape}")
    delta = check_nonneg(delta, "delta")
    ridge = check_nonneg(ridge, "ridge")
    eye = ridge * np.eye(x.shape[1])
    weights = np.ones_like(y)
    w = np.zeros(x.shape[1])
    for _ in range(max_iter):
        xw = x * weights[:, None]
        w_next = np.linalg.lstsq(x.T @ xw + eye, xw.T @ y, rcond=None)[0]
        residual = y - x @ w_next
        scale = 1.4826 * np.median(np.abs(residual - np.median(residual)))
        cutoff = delta * max(scale, 1e-300)
        weights = np.minimum(1.0, cutoff / np.maximum(np.abs(residual), 1e-300))
        converged = np.linalg.norm(w_next - w) <= tol * max(np.linalg.norm(w_next), 1e-300)
        w = w_next
        if converged:
            break
    return w


def lasso_from_stats(stats: DemoStats, l1):
    """argmin_β ‖Y_i − Φ_i β‖² + l1‖β‖₁ for every demonstration, from G_i and h_i: (N, F).

    Solved exactly as a 2F-dimensional NNLS on β = β⁺ − β⁻.
    """
    l1 = check_nonneg(l1, "l1")
    gram = stats.gram
    split = np.block([[gram, -gram], [-gram, gram]])
    both = _nonneg_qp(split, np.concatenate([stats.moment, -stats.moment], axis=1) - l1 / 2)
    f = stats.n_features
    return both[:, :f] - both[:, f:]
