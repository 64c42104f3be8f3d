"""The sparsest change of basis of a factorization β_i = D a_i (section 5: saliency by sparsity).

Without constraints the full learner recovers span(D) but not D itself: D R and R⁻¹ a_i fit
the data as well for any invertible K×K R. If the demonstrator's coefficients are sparse,
each true primitive k is absent from many demonstrations, so some direction w_k makes a_iᵀw_k
vanish for all of those. Following ER-SpUD (Spielman, Wang & Wright, 2012), each candidate w
is the solution of one linear program, min_w ‖A w‖₁ subject to cᵀw = 1, for c taken from the
rows of A and from random Gaussian directions (rows alone favour the primitives with the
smallest coefficients); the K candidates that zero the most rows, and are far enough from
each other, make W; then A W and D W⁻ᵀ are the sparsest factorization.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog

from .regression import DemoStats

__all__ = ["sparsest_rotation"]


def _l1_direction(rows, c):
    """argmin_w ‖rows · w‖₁ subject to cᵀw = 1, by HiGHS; None if the LP fails."""
    n, k = rows.shape
    cost = np.concatenate([np.zeros(k), np.ones(n)])
    a_ub = np.block([[rows, -np.eye(n)], [-rows, -np.eye(n)]])
    a_eq = np.concatenate([c, np.zeros(n)])[None]
    result = linprog(cost, A_ub=a_ub, b_ub=np.zeros(2 * n), A_eq=a_eq, b_eq=[1.0],
                     bounds=[(None, None)] * k + [(0, None)] * n, method="highs")
    return result.x[:k] if result.status == 0 else None


def sparsest_rotation(dictionary, coefficients, stats: DemoStats | None = None, *,
                      well_conditioned=0.5, zero_tol=1e-4, max_cosine=0.99, random_state=0):
    """Rotate a factorization so that its coefficients are as sparse as possible.

    Parameters
    ----------
    dictionary : array of shape (F, K)
    coefficients : array of shape (N, K)
    stats : DemoStats, optional
        The demonstrations' statistics. When given, only the ``well_conditioned`` fraction of
        demonstrations whose DᵀG_iD is best conditioned propose and score directions: the
        others' coefficients are barely determined, and their near-zeros are not to be
        trusted.
    zero_tol : float
        A coefficient counts as zero below ``zero_tol`` times its column's largest.
    max_cosine : float
        Two directions closer than this (|cosine|) count as one.
    random_state : None, int or numpy.random.Generator
        For the random constraint directions c.

    Returns
    -------
    dictionary : array of shape (F, K), unit-norm atoms
    coefficients : array of shape (N, K), signs flipped so that each column sums ≥ 0
    zeros : int array of shape (K,)
        How many of the scoring rows each direction makes vanish.
    """
    dictionary = np.asarray(dictionary, dtype=float)
    coefficients = np.asarray(coefficients, dtype=float)
    k = dictionary.shape[1]
    if coefficients.ndim != 2 or coefficients.shape[1] != k:
        raise ValueError(f"coefficients: expected shape (N, {k}), got {coefficients.shape}")
    rows = coefficients
    if stats is not None:
        m = np.einsum("fk,nfg,gl->nkl", dictionary, stats.gram, dictionary)
        eig = np.linalg.eigvalsh(m)
        cond = eig[:, -1] / np.maximum(eig[:, 0], 1e-300)
        keep = max(k, int(round(well_conditioned * len(cond))))
        rows = coefficients[np.argsort(cond, kind="stable")[:keep]]
    rows = rows / np.maximum(np.linalg.norm(rows, axis=1, keepdims=True), 1e-300)
    rng = np.random.default_rng(random_state)
    candidates = []
    for c in np.vstack([rows, rng.standard_normal(rows.shape)]):
        w = _l1_direction(rows, c)
        if w is None or not np.any(w):
            continue
        s = np.abs(rows @ w)
        candidates.append(((s < zero_tol * s.max()).sum(), w / np.linalg.norm(w)))
    candidates.sort(key=lambda item: -item[0])
    chosen, zeros = [], []
    for count, w in candidates:
        if all(abs(w @ v) < max_cosine for v in chosen):
            chosen.append(w)
            zeros.append(count)
        if len(chosen) == k:
            break
    if len(chosen) < k:
        raise ValueError(f"coefficients: found only {len(chosen)} distinct sparse directions "
                         f"for K = {k}")
    w = np.array(chosen).T                                          # (K, K), columns w_k
    new_coefficients = coefficients @ w
    signs = np.where(new_coefficients.sum(axis=0) < 0, -1.0, 1.0)
    new_coefficients = new_coefficients * signs
    new_dictionary = dictionary @ np.linalg.inv(w * signs).T
    norms = np.linalg.norm(new_dictionary, axis=0)
    return new_dictionary / norms, new_coefficients * norms, np.array(zeros)
