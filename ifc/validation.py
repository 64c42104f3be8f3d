"""Input checks shared by the estimators (after scikit-learn's contract, without its helpers)."""

from __future__ import annotations

import numpy as np

from .regression import DemoStats, demo_stats

__all__ = ["NotFittedError", "check_is_fitted", "as_demo_stats", "check_coefficients"]


class NotFittedError(ValueError, AttributeError):
    """Raised when an estimator is used before ``fit``."""


def check_is_fitted(estimator, attribute):
    """Raise NotFittedError unless ``estimator`` has the learned ``attribute``."""
    if not hasattr(estimator, attribute):
        raise NotFittedError(f"This {type(estimator).__name__} instance is not fitted yet: "
                             f"call 'fit' before using it (no '{attribute}').")


def as_demo_stats(demonstrations, features, lam) -> DemoStats:
    """DemoStats of ``demonstrations``: a DemoStats, a Trajectory, or a sequence of them."""
    if isinstance(demonstrations, DemoStats):
        if demonstrations.n_features != features.n_features:
            raise ValueError(f"demonstrations: expected statistics of {features.n_features} "
                             f"features, got {demonstrations.n_features}")
        return demonstrations
    return demo_stats(demonstrations, features, lam)


def check_coefficients(coefficients, n_demos, name="coefficients"):
    """A finite (N, K) float array with one row per demonstration."""
    coefficients = np.asarray(coefficients, dtype=float)
    if coefficients.ndim != 2 or coefficients.shape[0] != n_demos:
        raise ValueError(f"{name}: expected shape ({n_demos}, K), one row per demonstration, "
                         f"got {coefficients.shape}")
    if not np.all(np.isfinite(coefficients)):
        raise ValueError(f"{name}: expected finite values, got non-finite entries")
    return coefficients


def check_nonneg(value, name):
    """A finite float >= 0."""
    value = float(value)
    if not np.isfinite(value) or value < 0:
        raise ValueError(f"{name}: expected a finite value >= 0, got {value}")
    return value


def check_positive(value, name, why=""):
    """A finite float > 0; ``why`` is added to the message."""
    value = float(value)
    if not (np.isfinite(value) and value > 0):
        raise ValueError(f"{name}: expected a finite value > 0{why}, got {value}")
    return value
