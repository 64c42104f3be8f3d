"""The demonstrator's default dictionary: six primitive cost functions on the 5×5 RBF grid (§4).

Each primitive k is a recognizable objective h_k on [0, 1]², sampled at the grid centres:
β_k,f = scale · h_k(μ_f) / max|h_k|. Mixed tasks combine 2 or 3 of them with positive weights.
"""

from __future__ import annotations

import numpy as np

from .features import RBFFeatures

__all__ = ["PRIMITIVES", "MIXTURE_SIZES", "MIXTURE_WEIGHTS", "default_dictionary",
           "sample_mixtures"]


def _bump(center, width):
    center = np.asarray(center)
    return lambda mu: np.exp(-np.sum((mu - center) ** 2, axis=-1) / (2 * width**2))


PRIMITIVES = {
    "goal_south_west": lambda mu: -_bump((0.2, 0.2), 0.3)(mu),
    "goal_north_east": lambda mu: -_bump((0.8, 0.8), 0.3)(mu),
    "goal_north_west": lambda mu: -_bump((0.2, 0.8), 0.3)(mu),
    "avoid_center": _bump((0.5, 0.5), 0.2),
    "slope_east": lambda mu: -mu[..., 0],
    "valley_diagonal": lambda mu: (mu[..., 0] - mu[..., 1]) ** 2,
}
"""Name → h_k(μ): the objective each primitive's cost follows, on points (..., 2)."""

MIXTURE_SIZES = (2, 3)
"""Atoms a mixed task combines, fewest and most (at most K)."""
MIXTURE_WEIGHTS = (0.5, 1.5)
"""The range of a mixed task's positive weights."""


def default_dictionary(features: RBFFeatures | None = None, scale=0.12):
    """The demonstrator's dictionary D, shape (F, 6), columns in the order of PRIMITIVES.

    With λ = 1 the default scale gives median speeds ~0.4 s⁻¹ and at most ~1 s⁻¹ on [0, 1]²,
    within the actuators' range, so the demonstrator's commands are not clipped.
    """
    features = RBFFeatures() if features is None else features
    if features.n_states != 2:
        raise ValueError(f"features: expected a 2-D state space, got {features.n_states}")
    atoms = [h(features.centers) for h in PRIMITIVES.values()]
    return scale * np.stack([a / np.abs(a).max() for a in atoms], axis=1)


def sample_mixtures(rng: np.random.Generator, n, n_components=6, n_active=None,
                    weights=MIXTURE_WEIGHTS):
    """Coefficients of n mixed tasks: 2 or 3 primitives each, positive uniform weights.

    ``n_active`` defaults to MIXTURE_SIZES, each capped at ``n_components`` (a dictionary of
    one or two atoms mixes all of them). Returns an array of shape (n, n_components) with
    n_active[0]..n_active[-1] non-zeros a row.
    """
    if n_active is None:
        n_active = tuple(min(size, n_components) for size in MIXTURE_SIZES)
    low, high = min(n_active), max(n_active)
    if not 1 <= low <= high <= n_components:
        raise ValueError(f"n_active: expected counts within [1, {n_components}], got {n_active}")
    coefficients = np.zeros((n, n_components))
    for row in coefficients:
        used = rng.choice(n_components, size=rng.integers(low, high + 1), replace=False)
        row[used] = rng.uniform(*weights, size=used.size)
    return coefficients
