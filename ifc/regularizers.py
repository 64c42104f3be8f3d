"""Regressions beyond least squares for eq. 3 and eq. 6: non-negative, lasso and Huber.

Section 5: "our algorithm is compatible with any regression method". Each solves the linear
model Y = X w, X being Φ (flat imitator, eq. 3) or Φ D (coefficients, eq. 6). The quadratic
ones work on the normal equations, min_w wᵀMw − 2bᵀw (+ penalty), with M = XᵀX and b = XᵀY:
the non-negative one by NNLS on a square root of M, the lasso as a non-negative problem of
twice the size on w = w⁺ − w⁻ (for w ≥ 0, l1·‖w‖₁ = l1·1ᵀw is linear). Huber's works on the
samples, by iteratively reweighted least squares.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import nnls

from .regression import DemoStats
from .validation import check_nonneg

__all__ = ["nonneg_qp", "lasso_qp", "huber_fit", "lasso_from_stats"]


def nonneg_qp(m, b):
    """min_{a ≥ 0} aᵀ M a − 2bᵀa for each of N problems (M PSD), by NNLS on a square root.

    M (N, K, K), b (N, K) → a (N, K). M gets a jitter of 1e-12 times its mean diagonal, so
    that a singular M (a demonstration that barely moved) still gives a bounded problem.
    """
    k = m.shape[1]
    out = np.empty_like(b)
    for i in range(m.shape[0]):
        jitter = 1e-12 * max(np.trace(m[i]) / k, 1e-300)
        chol = np.linalg.cholesky(m[i] + jitter * np.eye(k))        # M = L Lᵀ
        # ‖Lᵀ a − L⁻¹ b‖² = aᵀMa − 2bᵀa + const
        out[i] = nnls(chol.T, np.linalg.solve(chol, b[i]))[0]
    return out


def lasso_qp(m, b, l1):
    """min_a aᵀ M a − 2bᵀa + l1‖a‖₁ for each of N problems, M (N, K, K), b (N, K) → (N, K).

    Solved exactly as a 2K-dimensional ``nonneg_qp`` on a = a⁺ − a⁻, both ≥ 0.
    """
    k = m.shape[1]
    split = np.block([[m, -m], [-m, m]])
    both = nonneg_qp(split, np.concatenate([b, -b], axis=1) - l1 / 2)
    return both[:, :k] - both[:, k:]


def lasso_from_stats(stats: DemoStats, l1):
    """argmin_β ‖Y_i − Φ_i β‖² + l1‖β‖₁ for every demonstration, from G_i and h_i: (N, F)."""
    l1 = check_nonneg(l1, "l1")
    return lasso_qp(stats.gram, stats.moment, l1)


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
