"""Input checks: every hyperparameter and array check the estimators make, with no ifc imports.

After scikit-learn's contract, without its helpers: each check returns the validated value, or
raises a ``ValueError`` that names the argument and shows what was expected and what came. It
imports nothing from ``ifc``, so every other module can import it without a cycle; the check
that needs ``demo_stats`` (``as_demo_stats``) lives beside it, in ``regression.py``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["NotFittedError", "check_is_fitted", "check_coefficients", "check_nonneg",
           "check_positive", "check_positive_int", "check_choice", "check_n_components",
           "check_max_support", "check_dictionary", "check_lam", "check_response"]


class NotFittedError(ValueError, AttributeError):
    """Raised when an estimator is used before ``fit``."""


def check_is_fitted(estimator, attribute):
    """Raise NotFittedError unless ``estimator`` has the learned ``attribute``."""
    if not hasattr(estimator, attribute):
        raise NotFittedError(f"This {type(estimator).__name__} instance is not fitted yet: "
                             f"call 'fit' before using it (no '{attribute}').")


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


def check_positive_int(value, name):
    """An int >= 1 (bool refused)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ValueError(f"{name}: expected an int >= 1, got {value!r}")
    return int(value)


def check_max_support(value, k):
    """``max_support``: an int from 1 to K = ``k``, the atoms a sparse mixture may use."""
    value = check_positive_int(value, "max_support")
    if value > k:
        raise ValueError(f"max_support: expected at most K = {k} atoms per task, got {value}")
    return value


def check_choice(value, name, choices):
    """One of ``choices``, returned unchanged."""
    if value not in choices:
        raise ValueError(f"{name}: expected one of {list(choices)}, got {value!r}")
    return value


def check_n_components(n_components, n_features, n_demos):
    """K, an int with 1 <= K <= min(F, N)."""
    if isinstance(n_components, bool) or not isinstance(n_components, (int, np.integer)):
        raise ValueError(f"n_components: expected an int, got {n_components!r}")
    upper = min(n_features, n_demos)
    if not 1 <= n_components <= upper:
        raise ValueError(f"n_components: expected 1 <= K <= min(F, N) = min({n_features}, "
                         f"{n_demos}) = {upper}, got {n_components}")
    return int(n_components)


def check_dictionary(dictionary, n_features, name="dictionary"):
    """A finite (F, K) float array."""
    dictionary = np.asarray(dictionary, dtype=float)
    if dictionary.ndim != 2 or dictionary.shape[0] != n_features:
        raise ValueError(f"{name}: expected shape ({n_features}, K), got {dictionary.shape}")
    if not np.all(np.isfinite(dictionary)):
        raise ValueError(f"{name}: expected finite values, got non-finite entries")
    return dictionary


def check_lam(lam):
    """The policy gain λ of eq. 1: a finite float > 0."""
    lam = float(lam)
    if not np.isfinite(lam) or lam <= 0:
        raise ValueError(f"lam: expected a finite value > 0, got {lam}")
    return lam


def check_response(response):
    """The actuator's velocity-response taps (h_0, ..., h_m): a finite 1-D float array."""
    response = np.atleast_1d(np.asarray(response, dtype=float))
    if response.ndim != 1 or not np.all(np.isfinite(response)) or response.size < 1:
        raise ValueError(f"response: expected a finite 1-D sequence of taps, got {response!r}")
    return response
