"""Parsing ``reset(options=...)``: a start position and a task (β, or dictionary and coefficients).

Shared by the single env (one mass) and the vector env (N masses); all errors are ValueError
or TypeError naming the option, what was seen and what was expected.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from ifc import mix

__all__ = ["KEEP_TASK", "TASK_KEYS", "parse_reset_options"]

KEEP_TASK = object()
"""Returned as the task when the options do not mention one: the current task stays."""

TASK_KEYS = ("beta", "dictionary", "coefficients")
_KEYS = ("qpos", *TASK_KEYS)


def parse_reset_options(options, *, features, low, high, n=None, extra_keys=()):
    """Validate reset options.

    Parameters
    ----------
    options : Mapping or None
    features : ifc.RBFFeatures
        Fixes F, the length of β.
    low, high : array of shape (S,)
        The state space; a start position must lie inside it (bounds included).
    n : int or None
        None for one mass: qpos (S,), beta (F,), coefficients (K,). An int for N masses:
        qpos (N, S), and beta (N, F) or coefficients (N, K), or one task (F,)/(K,) for all.
    extra_keys : tuple of str
        Further keys the caller handles itself (ignored here).

    Returns
    -------
    qpos : ndarray of shape (S,) or (N, S), or None (draw a random start)
    beta : ndarray of shape (F,) or (N, F); None to clear the task; or KEEP_TASK
    """
    if options is None:
        return None, KEEP_TASK
    if not isinstance(options, Mapping):
        raise TypeError(f"options: expected a dict or None, got {type(options).__name__}")
    unknown = sorted(set(options) - set(_KEYS) - set(extra_keys))
    if unknown:
        raise ValueError(f"options: unknown key(s) {unknown}; expected some of "
                         f"{list(_KEYS) + list(extra_keys)}")
    qpos = options.get("qpos")
    if qpos is not None:
        qpos = _start(qpos, low, high, n)
    return qpos, _task(options, features, n)


def _start(qpos, low, high, n):
    """options['qpos'] as a finite float array of the right shape inside [low, high]."""
    shape = low.shape if n is None else (n, *low.shape)
    try:
        qpos = np.array(qpos, dtype=np.float64)
    except (TypeError, ValueError) as err:
        raise ValueError(f"options['qpos']: expected numbers of shape {shape}, got {qpos!r}") \
            from err
    if qpos.shape != shape:
        raise ValueError(f"options['qpos']: expected shape {shape}, got {qpos.shape}")
    if not np.all(np.isfinite(qpos)):
        raise ValueError(f"options['qpos']: expected finite values, got {qpos.tolist()}")
    outside = np.any((qpos < low) | (qpos > high), axis=-1)
    if np.any(outside):
        bad = qpos if n is None else qpos[outside]
        raise ValueError(f"options['qpos']: expected a position inside the state space "
                         f"[{low.tolist()}, {high.tolist()}] (the joint ranges), got "
                         f"{np.round(bad, 6).tolist()}")
    return qpos


def _task(options, features, n):
    """The task the options give: β, D a, None (clear) or KEEP_TASK."""
    given = [k for k in TASK_KEYS if k in options]
    if not given:
        return KEEP_TASK
    if "beta" in given:
        if len(given) > 1:
            raise ValueError(f"options: give either 'beta' or 'dictionary' with "
                             f"'coefficients', not {given}")
        beta = options["beta"]
        if beta is None:
            return None
        return _finite_array(beta, "options['beta']", features.n_features, n, "F")
    if len(given) != 2:
        missing = sorted(set(TASK_KEYS[1:]) - set(given))
        raise ValueError(f"options: 'dictionary' and 'coefficients' go together; "
                         f"missing {missing}")
    dictionary = np.asarray(options["dictionary"], dtype=np.float64)
    if dictionary.ndim != 2 or dictionary.shape[0] != features.n_features:
        raise ValueError(f"options['dictionary']: expected shape ({features.n_features}, K), "
                         f"got {dictionary.shape}")
    coefficients = _finite_array(options["coefficients"], "options['coefficients']",
                                 dictionary.shape[1], n, "K")
    if not np.all(np.isfinite(dictionary)):
        raise ValueError("options['dictionary']: expected finite values")
    return mix(dictionary, coefficients)


def _finite_array(value, name, width, n, letter):
    """value as finite (width,) — or for N masses (N, width), broadcast — else ValueError."""
    try:
        array = np.array(value, dtype=np.float64)
    except (TypeError, ValueError) as err:
        raise ValueError(f"{name}: expected numbers, got {value!r}") from err
    shapes = [(width,)] if n is None else [(width,), (n, width)]
    if array.shape not in shapes:
        expected = " or ".join(str(s) for s in shapes)
        raise ValueError(f"{name}: expected shape {expected} ({letter} = {width}), "
                         f"got {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name}: expected finite values, got non-finite entries")
    return array if n is None else np.broadcast_to(array, (n, width)).copy()
