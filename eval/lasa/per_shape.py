"""Per shape: one potential from 6 demonstrations (eq. 3), imitating the 7th (leave one out).

For each shape and each left-out demonstration d, the flat imitator fits one β on the other
6 pooled; its ridge is chosen by the benchmark's rule on those 6 alone (``validation_split``
holds out a quarter of them, every ridge of ``tuning.GRIDS["flat"]`` is fitted on the rest
and scored by its relative velocity error on the held-out ones). It then reproduces d on the
MuJoCo body from d's start for d's steps. Standing still is the reference.
"""

from __future__ import annotations

import numpy as np

from ifc_bench.ifc import flat_betas

from ..body import Body
from ..paper.tuning import best_params, candidates, validation_split
from .scores import cost_losses, trajectory_scores
from .shapes import pooled, starts_of

__all__ = ["leave_one_demonstration_out"]


def _fit(stats, ridge):
    """One β from the pooled statistics, ridge relative to their mean diagonal: (F,)."""
    joint = pooled(stats)
    return flat_betas(joint, joint.relative_ridge(ridge))[0]


def _relative(beta, stats):
    return float(np.sqrt(cost_losses(beta[None], stats).sum() / stats.yy.sum()))


def _choose(stats, starts, seed):
    """The ridge with the lowest validation error on these demonstrations: (ridge, rows)."""
    fit, held = validation_split(starts, 0.25, seed)
    rows = [{"params": p, "score": _relative(_fit(stats[fit], p["ridge"]), stats[held])}
            for p in candidates("flat")]
    return best_params(rows)["ridge"], rows


def leave_one_demonstration_out(data, seed=0, progress=None):
    """Every shape of ``data`` (``shapes.ShapeData``): a JSON-able dict per shape name with,
    per left-out demonstration, the chosen ridge and the flat imitator's and standing
    still's metrics; and the reproductions, shape → (7 of (T_d + 1, 2))."""
    out, reproductions = {}, {}
    for index, name in enumerate(data.names):
        stats, trajs = data.stats[index], data.trajectories[index]
        starts, n = starts_of(trajs), len(trajs)
        betas, ridges = [], []
        for d in range(n):
            others = np.flatnonzero(np.arange(n) != d)
            ridge, _ = _choose(stats[others], starts[others], seed)
            ridges.append(ridge)
            betas.append(_fit(stats[others], ridge))
        betas = np.array(betas)
        lengths = np.array([len(t) for t in trajs])
        runs = Body(data.features, lam=data.lam, n_steps=int(lengths.max())).run_betas(
            betas, starts).positions
        rows = {"ridge": ridges, "flat": {}, "stand_still": {}}
        losses = np.diagonal(cost_losses(betas, stats))
        transitions = stats.n_samples / data.features.n_states
        for method, loss, reps in (
                ("flat", losses, [runs[d][: lengths[d] + 1] for d in range(n)]),
                ("stand_still", stats.yy,
                 [np.repeat(starts[d][None], lengths[d] + 1, axis=0) for d in range(n)])):
            scores = [trajectory_scores(trajs[d].positions, reps[d][None]) for d in range(n)]
            rows[method] = {"velocity_rmse": np.sqrt(loss / transitions).tolist(),
                            "velocity_relative": np.sqrt(loss / stats.yy).tolist(),
                            **{k: [float(s[k][0]) for s in scores]
                               for k in ("dtw", "swept_area", "displacement_l2")}}
            if method == "flat":
                reproductions[name] = reps
        out[name] = rows
        if progress:
            progress(f"per shape: {name}")
    return out, reproductions
