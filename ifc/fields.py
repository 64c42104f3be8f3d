"""Command fields on a grid of the state square: the policy-field error and the policy metric M.

A task is imitated well when the imitator commands what the demonstrator would, everywhere,
not only along the trajectories that happened to be drawn. For the descent policy of eq. 1,
v_β(q) = −λ J(q)ᵀ β, the policy-field error of an inferred β̂ against the true β is

    e = sqrt(mean_q ‖v̂(q) − v_β(q)‖²) / sqrt(mean_q ‖v_β(q)‖²),

over a uniform grid of the features' box; standing still (v̂ = 0) scores 1. Since v is
linear in β, mean_q ‖v_β̂ − v_β‖² = λ² (β̂ − β)ᵀ M (β̂ − β) with M = mean_q J(q) J(q)ᵀ (F×F):
the metric in which a dictionary's directions count as much as the policy uses them.
"""

from __future__ import annotations

import numpy as np

from .features import RBFFeatures

__all__ = ["state_grid", "descent_field", "field_error", "policy_metric"]


def state_grid(features: RBFFeatures, resolution=41):
    """A uniform resolution^S grid over the features' box, borders included: (G, S).

    Features of joint states through a kinematic map (``ifc.kinematic``) give their own:
    the joint states whose task points form this grid on the task box.
    """
    if hasattr(features, "state_grid"):
        return features.state_grid(resolution)
    axes = [np.linspace(lo, hi, resolution) for lo, hi in zip(features.low, features.high)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, features.n_states)


def descent_field(features: RBFFeatures, betas, q, lam=1.0, jacobian=None):
    """v_β(q) = −λ J(q)ᵀ β_i (eq. 1, unclipped) for N tasks at G states: (N, G, S).

    ``jacobian``: J(q) (G, F, S) if already computed, for a caller that scores many β's at
    the same states (it is most of the cost).
    """
    betas = np.atleast_2d(np.asarray(betas, dtype=float))
    if betas.ndim != 2 or betas.shape[1] != features.n_features:
        raise ValueError(f"betas: expected shape (N, {features.n_features}), got {betas.shape}")
    if jacobian is None:
        jac = features.jacobian(q)                                        # (G, F, S)
    else:
        jac = np.asarray(jacobian, dtype=float)
        expected = (len(np.asarray(q).reshape(-1, features.n_states)), features.n_features,
                    features.n_states)
        if jac.shape != expected:
            raise ValueError(f"jacobian: expected J(q) of shape (G, F, S) = {expected} for "
                             f"the {expected[0]} states q, got {jac.shape}")
    g, f, s = jac.shape
    # one matrix product: einsum's unblocked loop took 10× as long at the 41² grid
    return -lam * (betas @ np.swapaxes(jac, 0, 1).reshape(f, g * s)).reshape(len(betas), g, s)


def field_error(reference, field):
    """The policy-field error of each task: fields (N, G, S) → (N,); 0 is exact, 1 is still.

    A reference field that is zero everywhere gives inf (or nan where the field is zero too).
    """
    reference = np.asarray(reference, dtype=float)
    field = np.asarray(field, dtype=float)
    if reference.shape != field.shape or reference.ndim != 3:
        raise ValueError(f"field: expected the reference's shape (N, G, S) = {reference.shape}, "
                         f"got {field.shape}")
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.sqrt(np.mean(np.sum((field - reference) ** 2, axis=-1), axis=-1)
                       / np.mean(np.sum(reference ** 2, axis=-1), axis=-1))


def policy_metric(features: RBFFeatures, q):
    """M = mean_q J(q) J(q)ᵀ over states q (G, S): (F, F), symmetric positive semidefinite."""
    jac = features.jacobian(q)                                   # (G, F, S)
    return np.einsum("gfs,ghs->fh", jac, jac) / len(jac)
