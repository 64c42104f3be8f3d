"""Iteration schemes the learners share: accelerated gradient, damped steps, best of n starts.

Nesterov's accelerated gradient, Levenberg–Marquardt damping and the best of several starts:
each is written once so that every learner that uses it does the same IEEE operations in the
same order: the batch learner's gradient D-step and ``DictionaryFromCoefficients``' gradient
solver share ``nesterov``; the projected D-step, incremental discovery and the online
``"recursive"`` solver share ``levenberg_marquardt``; ``DictionaryLearner`` and
``IncrementalDictionaryLearner`` keep their best run with ``best_of``.
"""

from __future__ import annotations

import numpy as np

from .linalg import solve_psd

__all__ = ["nesterov", "damped_solve", "levenberg_marquardt", "best_of"]


def nesterov(gradient, start, step, n_steps, *, restart=False, tol=None):
    """Accelerated gradient descent (FISTA momentum) with a fixed step, from ``start``.

    ``gradient(z)`` returns ∇ at z, of the shape of ``start``. With ``restart``, the momentum
    is reset whenever it points against the last step (O'Donoghue & Candès' adaptive
    restart); with ``tol``, it stops once ‖Δx‖ <= tol·‖x‖. Returns (x, steps taken).
    """
    x = start.copy()
    z, t, n_iter = x.copy(), 1.0, 0
    while n_iter < n_steps:
        n_iter += 1
        x_next = z - step * gradient(z)
        if tol is not None:
            change = np.linalg.norm(x_next - x)
        t_next = 0.5 * (1.0 + np.sqrt(1.0 + 4.0 * t * t))
        z = x_next + ((t - 1.0) / t_next) * (x_next - x)
        if restart and np.vdot(x_next - x, z - x_next) < 0:
            z, t_next = x_next.copy(), 1.0
        x, t = x_next, t_next
        if tol is not None and change <= tol * max(np.linalg.norm(x), 1e-300):
            break
    return x, n_iter


def damped_solve(s, r, mu):
    """(S + μ·mean(diag S)·I)⁻¹ r: a Levenberg–Marquardt step, S (P, P), r (P,) → (P,)."""
    s = s.copy()
    diag = np.diag_indices_from(s)
    s[diag] += mu * max(s[diag].mean(), 1e-300)
    return solve_psd(s, r)


def levenberg_marquardt(system, rhs, mu, attempt, current):
    """Damped steps of ``system`` δ = ``rhs``, μ raised fivefold up to 1e6 until one is taken.

    ``attempt(delta)`` → (objective, trial); the first trial whose objective is <= ``current``
    is taken. Returns (that trial, its μ), or (None, the first μ above 1e6) if none was.
    """
    while mu <= 1e6:
        objective, trial = attempt(damped_solve(system, rhs, mu))
        if objective <= current:
            return trial, mu
        mu *= 5.0
    return None, mu


def best_of(n_init, run, score):
    """``run(i)`` for i < ``n_init``; the result with the lowest ``score``, the first on ties."""
    best = None
    for i in range(n_init):
        result = run(i)
        if best is None or score(result) < score(best):
            best = result
    return best
