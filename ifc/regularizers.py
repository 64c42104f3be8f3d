"""Regressions beyond least squares for eq. 3 and eq. 6: non-negative, lasso and Huber.

Section 5: "our algorithm is compatible with any regression method". Each solves the linear
model Y = X w, X being Φ (flat imitator, eq. 3) or Φ D (coefficients, eq. 6). The quadratic
ones work on the normal equations, min_w wᵀMw − 2bᵀw (+ penalty), with M = XᵀX and b = XᵀY:
the non-negative one by NNLS on a square root of M, the lasso as a non-negative problem of
twice the size on w = w⁺ − w⁻ (for w ≥ 0, l1·‖w‖₁ = l1·1ᵀw is linear). Huber's works on the
samples, by iteratively reweighted least squares.
"""

from __future__ import annotations

import itertools

import numpy as np
from scipy.optimize import nnls

from .regression import DemoStats
from .validation import check_nonneg

__all__ = ["nonneg_qp", "sparse_nonneg_qp", "lasso_qp", "huber_fit", "lasso_from_stats"]


MAX_CONDITION = 1e8
"""``nonneg_qp`` pivots on problems whose M has a condition number up to this, and hands the
others to NNLS."""
SWAPS = 3
"""``nonneg_qp`` hands a problem to NNLS after ``SWAPS`` × K swaps."""


def nonneg_qp(m, b, support=None):
    """min_{a ≥ 0} aᵀ M a − 2bᵀa for each of N problems (M PSD): M (N, K, K), b (N, K) → a (N, K).

    M gets a jitter of 1e-12 times its mean diagonal, so that a singular M (a demonstration
    that barely moved) still gives a bounded problem. The N problems are solved together by
    block principal pivoting (Kim & Park, SIAM J. Sci. Comput. 2011): guess each support
    (``support`` (N, K) bool, by default every index; a nearby problem's support saves
    swaps), solve on it, swap the indices that break the optimality conditions (a ≥ 0 on the
    support, gradient ≥ 0 off it) until none does. A problem whose M has a condition number
    over ``MAX_CONDITION``, or that still pivots after ``SWAPS`` × K swaps, is solved by NNLS
    on a square root of M (``_nnls_each``), as every problem once was. Either answer meets the
    conditions: it is the one minimum, up to rounding. On the A-steps of
    ``ifc.sparse.identify_sparse``'s non-negative stage (150 problems of K = 6) a call takes
    a fifth of NNLS's time, and the objectives agree to 1e-13 (``benchmarks/bench_nonneg.py``).
    """
    m = _jittered(m)
    n, k = b.shape
    out = np.zeros_like(b)
    # a support's solve loses what NNLS on the square root keeps when M is ill-conditioned
    eigenvalues = np.linalg.eigvalsh(m)
    hard = eigenvalues[:, -1] > MAX_CONDITION * eigenvalues[:, 0]
    if hard.any():
        out[hard] = _nnls_each(m[hard], b[hard], jittered=True)
    todo = np.flatnonzero(~hard)
    if support is None:
        free = np.ones((n, k), dtype=bool)
    else:
        free = np.array(support, dtype=bool)
        if free.shape != (n, k):
            raise ValueError(f"support: expected shape {(n, k)}, like b, got {free.shape}")
    best = np.full(n, k + 1)                             # fewest violations seen
    grace = np.full(n, 3)                                # full swaps left without progress
    eye = np.eye(k, dtype=bool)
    for _ in range(SWAPS * k):
        if not len(todo):
            return out
        mt, bt, ft = m[todo], b[todo], free[todo]
        # on the support: M_SS a_S = b_S; off it, a = 0 (an identity row keeps S solvable)
        system = np.where(ft[:, :, None] & ft[:, None, :], mt, eye.astype(float))
        a = np.linalg.solve(system, np.where(ft, bt, 0.0)[..., None])[..., 0]
        a[~ft] = 0.0
        gradient = np.einsum("nij,nj->ni", mt, a) - bt
        wrong = (ft & (a < 0)) | (~ft & (gradient < 0))
        count = wrong.sum(axis=1)
        done = count == 0
        out[todo[done]] = a[done]
        # Kim & Park's rule: swap every wrong index while their number falls (or for 3
        # more swaps), then only the last one, which cannot cycle
        better = count < best[todo]
        best[todo[better]] = count[better]
        grace[todo[better]] = 3
        full = better | (grace[todo] > 0)
        grace[todo[~better & full]] -= 1
        last = k - 1 - np.argmax(wrong[:, ::-1], axis=1)
        swap = np.where(full[:, None], wrong, eye[last])
        free[todo] = ft ^ (swap & ~done[:, None])
        todo = todo[~done]
    out[todo] = _nnls_each(m[todo], b[todo], jittered=True)
    return out


def sparse_nonneg_qp(m, b, max_support):
    """min aᵀMa − 2bᵀa over a ≥ 0 with at most ``max_support`` non-zeros, for each of N
    problems: M (N, K, K) positive definite, b (N, K) → a (N, K).

    Exact, by every support: on each, the unconstrained solution is kept only if every entry
    is positive and it lowers the objective more than any kept so far (a non-negative optimum
    with a zero entry is the solution on a smaller support, which is tried too). A problem
    no support improves on keeps a = 0. M gets ``nonneg_qp``'s jitter on each support.
    """
    n, k = b.shape
    coefficients, gain = np.zeros((n, k)), np.zeros(n)
    for size in range(1, max_support + 1):
        for support in itertools.combinations(range(k), size):
            idx = np.array(support)
            system = m[:, idx[:, None], idx[None, :]]
            jitter = 1e-12 * np.maximum(np.trace(system, axis1=1, axis2=2) / size, 1e-300)
            a = np.linalg.solve(system + jitter[:, None, None] * np.eye(size),
                                b[:, idx, None])[..., 0]
            # the objective's fall from a = 0: 2bᵀa − aᵀMa = bᵀa at the solution
            g = np.einsum("nk,nk->n", b[:, idx], a)
            better = (a > 0).all(axis=1) & (g > gain)
            coefficients[better] = 0.0
            coefficients[np.ix_(better, idx)] = a[better]
            gain[better] = g[better]
    return coefficients


def _jittered(m):
    k = m.shape[1]
    scale = np.maximum(np.trace(m, axis1=1, axis2=2) / k, 1e-300)
    return m + 1e-12 * scale[:, None, None] * np.eye(k)


def _nnls_each(m, b, jittered=False):
    """``nonneg_qp`` by scipy's NNLS on a square root of each M, one problem at a time."""
    m = m if jittered else _jittered(m)
    out = np.empty_like(b)
    for i in range(m.shape[0]):
        chol = np.linalg.cholesky(m[i])                               # M = L Lᵀ
        # ‖Lᵀ a − L⁻¹ b‖² = aᵀMa − 2bᵀa + const
        out[i] = nnls(chol.T, np.linalg.solve(chol, b[i]))[0]
    return out


def lasso_qp(m, b, l1):
    """min_a aᵀ M a − 2bᵀa + l1‖a‖₁ for each of N problems, M (N, K, K), b (N, K) → (N, K).

    Solved exactly as a 2K-dimensional non-negative problem on a = a⁺ − a⁻, both ≥ 0.
    """
    k = m.shape[1]
    split = np.block([[m, -m], [-m, m]])
    # a = a⁺ − a⁻ makes the split singular, which pivoting handles less well than NNLS
    both = _nnls_each(split, np.concatenate([b, -b], axis=1) - l1 / 2)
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
