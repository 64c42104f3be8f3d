"""Can a gradient field of an RBF cost draw the LASA shapes? The fit on a shape's own demonstrations.

For each shape and each grid of g×g RBFs (σ the grid step, as the paper's 5×5 has), one
potential is fitted on all 7 of its demonstrations pooled (eq. 3 on the summed statistics),
and its relative velocity error on those same demonstrations is measured,
√(Σ‖Φβ − Y‖² / Σ‖Y‖²); a linear policy on the same features, with no gradient structure
(behavior cloning's v = Wᵀφ), is fitted the same way. Where the policy fits and the gradient
does not, the shape curls; where neither fits, the grid is too coarse. A demonstration that
crosses itself cannot be drawn by any autonomous first-order field: the crossings are counted.
"""

from __future__ import annotations

import numpy as np

from ifc_bench.ifc import RBFFeatures, demo_stats, flat_betas

__all__ = ["GRIDS", "RIDGE", "grid_features", "crossings", "fit_shape", "representability"]

GRIDS = (5, 7, 10, 15)
"""RBFs per axis tried; 5 is the paper's."""
RIDGE = 1e-8
"""Relative ridge of the own-data fits (only to keep far-away features determinate)."""


def grid_features(g):
    """g×g Gaussian RBFs on [0, 1]², σ the grid step (the paper's 5×5 at g = 5)."""
    return RBFFeatures(grid=(g, g), sigma=1.0 / (g - 1))


def crossings(q):
    """How many pairs of non-adjacent segments of the polyline q (T + 1, 2) cross."""
    q = np.asarray(q, dtype=float)
    p, r = q[:-1], np.diff(q, axis=0)
    n = len(p)
    i, j = np.triu_indices(n, k=2)
    denom = r[i, 0] * r[j, 1] - r[i, 1] * r[j, 0]
    d = p[j] - p[i]
    with np.errstate(divide="ignore", invalid="ignore"):
        s = (d[:, 0] * r[j, 1] - d[:, 1] * r[j, 0]) / denom
        u = (d[:, 0] * r[i, 1] - d[:, 1] * r[i, 0]) / denom
    hit = (denom != 0) & (s > 0) & (s < 1) & (u > 0) & (u < 1)
    return int(hit.sum())


def _policy_error(features, trajectories, ridge):
    """Relative velocity error of the one linear policy v = Wᵀφ fitted on all of them."""
    phi = np.concatenate([features.phi(t.positions[:-1][~t.mask]) for t in trajectories])
    y = np.concatenate([t.commands[~t.mask] for t in trajectories])
    gram = phi.T @ phi
    gram[np.diag_indices_from(gram)] += ridge * np.trace(gram) / len(gram)
    w = np.linalg.solve(gram, phi.T @ y)
    return float(np.sqrt(np.sum((phi @ w - y) ** 2) / np.sum(y ** 2)))


def fit_shape(trajectories, features, lam=1.0, ridge=RIDGE):
    """The own-data fits of one shape: {"gradient", "policy"} relative velocity errors."""
    stats = demo_stats(list(trajectories), features, lam)
    pooled = type(stats)(stats.gram.sum(0)[None], stats.moment.sum(0)[None],
                         stats.yy.sum()[None], stats.n_samples.sum()[None])
    beta = flat_betas(pooled, pooled.relative_ridge(ridge))[0]
    loss = pooled.yy[0] - 2 * pooled.moment[0] @ beta + beta @ pooled.gram[0] @ beta
    return {"gradient": float(np.sqrt(max(loss, 0.0) / pooled.yy[0])),
            "policy": _policy_error(features, trajectories, ridge)}


def representability(lasa, grids=GRIDS, lam=1.0):
    """The section of results.json: per grid and shape the two errors, each grid's ΦᵀΦ size
    per demonstration (the learners' F×F cost), and each shape's crossings."""
    rows = {}
    for g in grids:
        features = grid_features(g)
        per_shape = {shape.name: fit_shape(shape.trajectories, features, lam)
                     for shape in lasa.shapes}
        rows[str(g)] = {"n_features": features.n_features, "shapes": per_shape,
                        "gram_bytes_per_demo": 8 * features.n_features ** 2}
    return {"grids": rows,
            "crossings": {shape.name: [crossings(t.positions) for t in shape.trajectories]
                          for shape in lasa.shapes}}
