"""How well an imitator of a shape seen once reproduces the shape's other demonstrations.

The validation score of every method is the benchmark's rule made observable: with no
demonstrator's field to compare with, the field is compared where the human went. A policy
inferred from demonstration s is scored on the shape's other demonstrations j ≠ s by its
relative velocity error √(Σ_j Σ_t ‖v̂(q_t) − q̇_t‖² / Σ_j Σ_t ‖q̇_t‖²) (standing still
scores 1). For a cost β the sums are closed-form in the statistics (eq. 5's quadratic).
"""

from __future__ import annotations

import numpy as np

from ifc_bench.ifc import BehaviorCloning, DemoStats
from ifc_bench.ifc.curves import dtw_distance, swept_error_area
from ifc_bench.ifc.metrics import displacement_l2

__all__ = ["cost_losses", "cloning_losses", "seen_once_errors", "trajectory_scores"]


def cost_losses(betas, stats: DemoStats):
    """L[s, j] = ‖Y_j − Φ_j β_s‖² for β (M, F) on the demonstrations of ``stats``: (M, N)."""
    betas = np.asarray(betas, dtype=float)
    quad = np.einsum("mf,nfg,mg->mn", betas, stats.gram, betas)
    return np.maximum(stats.yy[None] - 2 * betas @ stats.moment.T + quad, 0.0)


def cloning_losses(cloner: BehaviorCloning, trajectories):
    """L[s, j] = Σ_t ‖W_sᵀφ(q_t) − q̇_t‖² over trajectory j's kept transitions: (M, N)."""
    out = np.empty((len(cloner.coef_), len(trajectories)))
    for j, traj in enumerate(trajectories):
        keep = ~traj.mask
        v = cloner.field(traj.positions[:-1][keep])                       # (M, T_j, S)
        out[:, j] = np.sum((v - traj.commands[keep][None]) ** 2, axis=(1, 2))
    return out


def seen_once_errors(losses, yy):
    """Each seen demonstration s's relative velocity error on the others, pooled: (N,).

    ``losses`` (N, N): L[s, j]; ``yy`` (N,): Σ_t ‖q̇_t‖² of each demonstration.
    """
    losses = np.asarray(losses, dtype=float)
    n = len(yy)
    off = ~np.eye(n, dtype=bool)
    return np.sqrt(np.where(off, losses, 0).sum(1) / np.where(off, yy[None], 0).sum(1))


def trajectory_scores(reference, reproductions):
    """The field's trajectory metrics of reproductions (M, T + 1, 2) of one demonstration
    (T + 1, 2), each from its start for its T steps: dict of (M,) arrays."""
    reproductions = np.asarray(reproductions, dtype=float)
    return {"dtw": np.atleast_1d(dtw_distance(reference, reproductions)),
            "swept_area": np.array([swept_error_area(reference, r) for r in reproductions]),
            "displacement_l2": np.atleast_1d(displacement_l2(
                np.broadcast_to(reference, reproductions.shape), reproductions))}
