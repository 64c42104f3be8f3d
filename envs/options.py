"""Parsing ``reset(options=...)``: a start position and a task (β, or dictionary and coefficients).

Shared by the single env (one mass) and the vector env (N masses); all errors are ValueError
or TypeError naming the option, what was seen and what was expected.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from .task import DRAW_TASK, TASK_KEYS, task_from_options

__all__ = ["parse_reset_options"]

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
    task : (beta, coefficients) or DRAW_TASK
        beta (F,) or (N, F), or None for no task; coefficients (K,) or (N, K) when the options
        mix a dictionary, else None (``envs.task.task_from_options``). DRAW_TASK when the
        options set no task: the env draws its default one.
    """
    if options is None:
        return None, DRAW_TASK
    if not isinstance(options, Mapping):
        raise TypeError(f"options: expected a dict or None, got {type(options).__name__}")
    unknown = sorted(set(options) - set(_KEYS) - set(extra_keys))
    if unknown:
        raise ValueError(f"options: unknown key(s) {unknown}; expected some of "
                         f"{list(_KEYS) + list(extra_keys)}")
    qpos = options.get("qpos")
    if qpos is not None:
        qpos = _start(qpos, low, high, n)
    return qpos, task_from_options(options, features, n)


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
