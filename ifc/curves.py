"""The LASA benchmark's trajectory metrics: DTW distance, swept error area, velocity RMSE.

- ``dtw_distance``: the least sum, over monotone alignments of two trajectories' samples
  (both ends aligned), of the Euclidean distances of the aligned points.
- ``swept_error_area``: Σ_t the area of the quadrilateral (q_t, q_{t+1}, q̂_{t+1}, q̂_t)
  between a demonstration and its reproduction sampled at the same instants (shoelace
  formula, MATLAB's ``polyarea``), after Khansari-Zadeh & Billard (2014).
- ``velocity_rmse``: √(mean_t ‖v̂(q_t) − q̇_t‖²), the commanded velocity at a
  demonstration's states against the demonstrated one.
"""

from __future__ import annotations

import numpy as np

__all__ = ["dtw_distance", "swept_error_area", "velocity_rmse"]


def _curve(q, name):
    q = np.asarray(q, dtype=float)
    if q.ndim != 2 or q.shape[0] < 1 or not np.all(np.isfinite(q)):
        raise ValueError(f"{name}: expected a finite trajectory of shape (T + 1, S), got "
                         f"{q.shape}")
    return q


def dtw_distance(a, b):
    """DTW distance of trajectory a (T_a, S) to b (T_b, S), or to a batch b (M, T_b, S).

    Returns a float, or (M,) for a batch. The dynamic programme runs row by row, each row
    one running minimum (vectorised over the batch).
    """
    a = _curve(a, "a")
    b = np.asarray(b, dtype=float)
    single = b.ndim == 2
    b = b[None] if single else b
    if b.ndim != 3 or b.shape[1] < 1 or b.shape[2] != a.shape[1] or not np.all(np.isfinite(b)):
        raise ValueError(f"b: expected finite trajectories (T_b, {a.shape[1]}) or "
                         f"(M, T_b, {a.shape[1]}), got {b.shape}")
    cost = np.linalg.norm(a[None, :, None, :] - b[:, None, :, :], axis=-1)   # (M, T_a, T_b)
    # Row i: D_j = c_j + min(p_j, D_{j-1}), p_j = min(D'_{j-1}, D'_j) from the row above,
    # unrolls to D_j = S_j + min_{k<=j} (p_k - S_{k-1}), S the running sum of c: a cummin.
    above = np.full((len(b), cost.shape[2] + 1), np.inf)
    above[:, 0] = 0.0
    for row in np.moveaxis(cost, 1, 0):                                      # (M, T_b)
        total = np.cumsum(row, axis=1)
        best = np.minimum(above[:, :-1], above[:, 1:])
        above[:, 1:] = total + np.minimum.accumulate(best - (total - row), axis=1)
        above[:, 0] = np.inf
    out = above[:, -1]
    return float(out[0]) if single else out


def swept_error_area(reference, reproduction):
    """Swept error area between reference and reproduction, both (T + 1, 2): float.

    Sampled at the same instants; the sum of the quadrilaterals' areas (module docstring).
    """
    q, r = _curve(reference, "reference"), _curve(reproduction, "reproduction")
    if q.shape != r.shape or q.shape[1] != 2:
        raise ValueError(f"reproduction: expected the reference's shape (T + 1, 2) = {q.shape}, "
                         f"got {r.shape}")
    corners = np.stack([q[:-1], q[1:], r[1:], r[:-1]], axis=1)          # (T, 4, 2)
    x, y = corners[..., 0], corners[..., 1]
    twice = (x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y).sum(axis=1)
    return float(0.5 * np.abs(twice).sum())


def velocity_rmse(commanded, demonstrated):
    """√(mean_t ‖v̂_t − v_t‖²) of velocities (T, S) at the same states: float."""
    v_hat, v = _curve(commanded, "commanded"), _curve(demonstrated, "demonstrated")
    if v_hat.shape != v.shape:
        raise ValueError(f"commanded: expected the demonstrated shape {v.shape}, got "
                         f"{v_hat.shape}")
    return float(np.sqrt(np.mean(np.sum((v_hat - v) ** 2, axis=-1))))
