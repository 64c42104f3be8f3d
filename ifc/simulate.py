"""A kinematic first-order demonstrator: explicit Euler on eq. 1, with hard walls.

No physics here; it gives ideal data for tests and for benchmarks of the learners. The
MuJoCo body lives in ``envs/``.
"""

from __future__ import annotations

import numpy as np

from .features import RBFFeatures
from .tasks import descent_velocity
from .validation import check_lam, check_positive

__all__ = ["first_order_rollout"]


def first_order_rollout(features: RBFFeatures, betas, q0, n_steps, dt=0.02, lam=1.0):
    """Roll out q_{t+1} = q_t − δt λ J(q_t)ᵀ β_i for N tasks at once (eq. 1, discretized).

    A step that would leave the features' box is stopped at the wall, and the transition is
    marked in the mask: the first-order model does not explain it.

    Parameters
    ----------
    features : RBFFeatures
    betas : array of shape (N, F)
    q0 : array of shape (N, S), inside the box
    n_steps : int, T >= 1
    dt, lam : float

    Returns
    -------
    positions : array of shape (N, T + 1, S)
    mask : bool array of shape (N, T)
    """
    betas = np.asarray(betas, dtype=float)
    q = np.array(q0, dtype=float)
    if betas.ndim != 2 or betas.shape[1] != features.n_features:
        raise ValueError(f"betas: expected shape (N, {features.n_features}), got {betas.shape}")
    if not np.all(np.isfinite(betas)):
        bad = np.flatnonzero(~np.all(np.isfinite(betas), axis=1))
        raise ValueError(f"betas: expected finite values, got non-finite ones in tasks "
                         f"{bad[:10].tolist()}")
    if q.shape != (betas.shape[0], features.n_states):
        raise ValueError(f"q0: expected shape {(betas.shape[0], features.n_states)}, "
                         f"got {q.shape}")
    if not np.all((q >= features.low) & (q <= features.high)):
        raise ValueError("q0: expected finite starts inside the features' box "
                         f"[{features.low}, {features.high}], got some outside or non-finite")
    if isinstance(n_steps, bool) or not isinstance(n_steps, (int, np.integer)) or n_steps < 1:
        raise ValueError(f"n_steps: expected an int >= 1, got {n_steps!r}")
    dt, lam = check_positive(dt, "dt"), check_lam(lam)
    positions = np.empty((q.shape[0], n_steps + 1, q.shape[1]))
    mask = np.zeros((q.shape[0], n_steps), dtype=bool)
    positions[:, 0] = q
    for t in range(n_steps):
        step = q + dt * descent_velocity(features, betas, q, lam)
        stopped = np.clip(step, features.low, features.high)
        mask[:, t] = np.any(stopped != step, axis=1)
        q = stopped
        positions[:, t + 1] = q
    return positions, mask
