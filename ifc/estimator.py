"""The estimator contract every learner follows: parameters, repr, and a dictionary's transform.

After scikit-learn's ``BaseEstimator``, without importing it: ``__init__`` only stores its
keyword arguments under their own names, so the signature alone gives ``get_params`` (and,
with ``deep=True``, the ``name__sub`` parameters of any parameter that has ``get_params``
itself), ``set_params`` and a ``__repr__`` that shows, as keywords, the arguments that differ
from their defaults (arrays by their shape). ``DictionaryEstimator`` adds, once, what every
learner of a dictionary D offers once fitted: ``transform`` (eq. 6 on D, with the learner's
own coefficient penalties and roughness prior), ``betas`` (β = D a, eq. 4) and ``score`` (minus
eq. 5's loss on held-out demonstrations).

Every learner of a cost has one ``betas(demonstrations=None)``: the task parameters β (N, F)
it infers from demonstrations, or, with none given, those of the demonstrations it was fitted
on. Behavior cloning learns no cost, so it has no ``betas``.
"""

from __future__ import annotations

import inspect

import numpy as np

from .regression import as_demo_stats
from .steps import dictionary_loss, infer_coefficients
from .validation import check_is_fitted

__all__ = ["Estimator", "DictionaryEstimator"]


def _param_names(cls):
    """The names of ``cls.__init__``'s arguments, in order, without ``self``."""
    parameters = inspect.signature(cls.__init__).parameters.values()
    return [p.name for p in parameters if p.name != "self"
            and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]


def _is_default(value, default):
    """Whether an argument still has its default (arrays never count as defaults)."""
    if default is inspect.Parameter.empty or isinstance(value, np.ndarray):
        return False
    if value is default:
        return True
    try:
        return type(value) is type(default) and bool(value == default)
    except (TypeError, ValueError):
        return False


def _short_repr(value):
    """An argument as the repr shows it: arrays by their shape, others by their repr."""
    if isinstance(value, np.ndarray):
        return f"array(shape={value.shape})"
    return repr(value)


class Estimator:
    """Base of the learners: ``get_params``, ``set_params`` and ``__repr__`` from ``__init__``."""

    def get_params(self, deep=True):
        """The ``__init__`` arguments as stored, by name (and ``name__sub`` if ``deep``)."""
        params = {}
        for name in _param_names(type(self)):
            value = getattr(self, name)
            if deep and hasattr(value, "get_params") and not isinstance(value, type):
                params.update((f"{name}__{key}", sub) for key, sub in value.get_params().items())
            params[name] = value
        return params

    def set_params(self, **params):
        """Set ``__init__`` arguments (``name__sub`` for a nested one); returns ``self``."""
        valid = self.get_params(deep=False)
        nested = {}
        for key, value in params.items():
            name, nest, sub = key.partition("__")
            if name not in valid:
                raise ValueError(f"{key}: not a parameter of {type(self).__name__}; expected "
                                 f"one of {sorted(valid)}")
            if nest:
                nested.setdefault(name, {})[sub] = value
            else:
                setattr(self, name, value)
                valid[name] = value
        for name, sub_params in nested.items():
            valid[name].set_params(**sub_params)
        return self

    def __repr__(self):
        defaults = {name: p.default
                    for name, p in inspect.signature(type(self).__init__).parameters.items()}
        shown = [f"{name}={_short_repr(value)}"
                 for name, value in self.get_params(deep=False).items()
                 if not _is_default(value, defaults[name])]
        return f"{type(self).__name__}({', '.join(shown)})"


class DictionaryEstimator(Estimator):
    """Base of the learners of a dictionary D, ``components_`` (F, K)."""

    def transform(self, demonstrations):
        """Coefficients of demonstrations on the learned D (eq. 6): (M, K)."""
        check_is_fitted(self, "components_")
        stats = as_demo_stats(demonstrations, self.features, self.lam)
        stats = stats.with_roughness(self.features, getattr(self, "roughness_penalty_", 0.0))
        return infer_coefficients(stats, self.components_, self.ridge,
                                  getattr(self, "positive", False), getattr(self, "l1", 0.0))

    def betas(self, demonstrations=None):
        """Task parameters β_i = D a_i (eq. 4): (N, F).

        a_i are the coefficients ``transform`` infers for ``demonstrations`` (eq. 6), or, if
        None, the training demonstrations' ``coefficients_``.
        """
        check_is_fitted(self, "components_")
        if demonstrations is not None:
            return self.transform(demonstrations) @ self.components_.T
        if not hasattr(self, "coefficients_"):
            raise ValueError(f"demonstrations: {type(self).__name__} keeps no coefficients of "
                             f"the demonstrations it was fitted on; expected demonstrations "
                             f"(a Trajectory sequence or DemoStats), got None")
        return self.coefficients_ @ self.components_.T

    def score(self, demonstrations):
        """Minus eq. 5's loss, −Σ_i ‖Y_i − Φ_i D a_i‖², on demonstrations (e.g. held out).

        a_i are inferred by ``transform`` (eq. 6, with the learner's penalties); the loss has no
        penalty. Higher is better, as scikit-learn's model selection expects.
        """
        check_is_fitted(self, "components_")
        stats = as_demo_stats(demonstrations, self.features, self.lam)
        return -dictionary_loss(stats, self.components_, self.transform(stats))
