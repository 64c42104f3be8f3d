"""Metrics: trajectory errors (section 4.1) and dictionary comparisons (section 5)."""

from __future__ import annotations

import numpy as np
from scipy.linalg import subspace_angles
from scipy.optimize import linear_sum_assignment

__all__ = ["relative_l2", "displacement_l2", "match_atoms", "principal_angles"]


def _pair(reference, reproduction):
    reference = np.asarray(reference, dtype=float)
    reproduction = np.asarray(reproduction, dtype=float)
    if reference.shape != reproduction.shape or reference.ndim < 2:
        raise ValueError(f"reproduction: expected the reference's shape (..., T + 1, S) = "
                         f"{reference.shape}, got {reproduction.shape}")
    if not (np.all(np.isfinite(reference)) and np.all(np.isfinite(reproduction))):
        raise ValueError("reference, reproduction: expected finite trajectories")
    return reference, reproduction


def relative_l2(reference, reproduction):
    """The paper's relative L2 error ‖q − q̂‖₂ / ‖q‖₂ over whole trajectories.

    Parameters
    ----------
    reference, reproduction : arrays of shape (..., T + 1, S)

    Returns
    -------
    error : float or array of shape (...)
    """
    q, q_hat = _pair(reference, reproduction)
    return (np.linalg.norm((q - q_hat).reshape(*q.shape[:-2], -1), axis=-1)
            / np.linalg.norm(q.reshape(*q.shape[:-2], -1), axis=-1))


def displacement_l2(reference, reproduction):
    """‖q − q̂‖₂ / ‖q − q_0‖₂: the error relative to how far the reference moved.

    Unlike ``relative_l2`` it cannot be made small by staying still. Shapes as there; a
    reference that never moves gives inf (or nan when the reproduction matches it exactly).
    """
    q, q_hat = _pair(reference, reproduction)
    moved = q - q[..., :1, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        return (np.linalg.norm((q - q_hat).reshape(*q.shape[:-2], -1), axis=-1)
                / np.linalg.norm(moved.reshape(*q.shape[:-2], -1), axis=-1))


def _check_dictionaries(true, learned, metric=None):
    """Both dictionaries as arrays; with a metric M (F, F), seen through M^½ (Euclidean there)."""
    true = np.asarray(true, dtype=float)
    learned = np.asarray(learned, dtype=float)
    if true.ndim != 2 or learned.ndim != 2 or true.shape[0] != learned.shape[0]:
        raise ValueError(f"learned: expected (F, K') with the F of true {true.shape}, "
                         f"got {learned.shape}")
    if metric is None:
        return true, learned
    metric = np.asarray(metric, dtype=float)
    if metric.shape != (true.shape[0],) * 2 or not np.all(np.isfinite(metric)):
        raise ValueError(f"metric: expected a finite ({true.shape[0]}, {true.shape[0]}) matrix, "
                         f"got shape {metric.shape}")
    values, vectors = np.linalg.eigh(0.5 * (metric + metric.T))
    root = (vectors * np.sqrt(np.clip(values, 0.0, None))) @ vectors.T
    return root @ true, root @ learned


def match_atoms(true, learned, metric=None):
    """Match learned atoms to true ones, ignoring order and scale (and sign).

    Normalized atoms are paired by ``scipy.optimize.linear_sum_assignment`` on |cosine|.

    Parameters
    ----------
    true : array of shape (F, K)
    learned : array of shape (F, K')
    metric : array of shape (F, F) or None
        An inner product xᵀMy to measure cosines in (e.g. ``fields.policy_metric``);
        default the Euclidean one.

    Returns
    -------
    order : int array of shape (min(K, K'),)
        ``learned[:, order[j]]`` is matched to ``true[:, j]`` for the matched j.
    cosine : array of shape (min(K, K'),)
        |cosine similarity| of each matched pair, in the order of ``true``'s atoms.
    scale : array of shape (min(K, K'),)
        The least-squares factor c with true[:, j] ≈ c · learned[:, order[j]] (sign included).
    """
    true, learned = _check_dictionaries(true, learned, metric)
    tn = true / np.maximum(np.linalg.norm(true, axis=0), 1e-300)
    ln = learned / np.maximum(np.linalg.norm(learned, axis=0), 1e-300)
    cos = np.abs(tn.T @ ln)
    rows, cols = linear_sum_assignment(-cos)
    scale = (np.einsum("fk,fk->k", true[:, rows], learned[:, cols])
             / np.maximum(np.einsum("fk,fk->k", learned[:, cols], learned[:, cols]), 1e-300))
    return cols, cos[rows, cols], scale


def principal_angles(true, learned, metric=None):
    """Principal angles (radians, descending) between span(true) and span(learned).

    Without constraints on A the full learner is identifiable only up to an invertible K×K
    mixing, so the span is what it can recover. ``metric``: as in ``match_atoms``.
    """
    true, learned = _check_dictionaries(true, learned, metric)
    return subspace_angles(true, learned)
