"""Continuation in the number of atoms: fit K + p atoms, then drop one atom at a time down to K.

At K atoms, eq. 5 has spurious minima that the projected D-step cannot leave: on the learner
benchmark's noise-free data (N = 200, K = 6, F = 25) the fit from each of 6 starts stopped at a
relative loss of 3e-6 to 2e-4, where the floor is ~1e-14. With p extra atoms the span has room
to cover every β_i = D a_i before it has to be exact, and those fits reach the floor. Each step
down starts the next fit from the leading directions of the last one's β's
(``leading_atoms``), which already lie near the K-dimensional span the data need.

``DictionaryLearner`` runs ``continuation`` by default (``overparam=4``): K + 4 → ... → K.
Two extra atoms were not always enough: on sparse mixtures of a random dictionary and on one
``--quick`` recorded dataset, K + 2 → K stopped at 3e-6 and 5e-9; K + 4 → K reached the floor.
The fits above K stop at a loose tolerance (``STAGE_TOL``) and see at most ``STAGE_DEMOS``
demonstrations, evenly spaced (``stage_demos``): they need only reach the right basin, which a
few thousand demonstrations already fix; the last fit, on all of them, converges to the
learner's own ``tol``.

It does not make one start enough everywhere: on 6 of 20 ``--quick`` recorded datasets
(N = 40, T = 60) one start stopped at 5e-10 to 2.5e-8, where the floor is ~1e-11
(``benchmarks/bench_fit_floor.py``), one direction of the span 8–72° off. ``escape`` then
leaves such a minimum: at K the span lacks the direction in which the loss still falls, so it
adds the p leading directions of the loss's gradients in β outside the span
(``gradient_atoms``), fits K + p atoms from there and continues down to K again; the result
is kept only if its objective is lower. ``DictionaryLearner`` tries p = 1, then p = 4
(``ESCAPES``), on its best run; on those 20 datasets every fit then ends within 3.4× of the
demonstrator's own loss (the round-off floor), and at the default sizes all 20 stay at or
below it.
"""

from __future__ import annotations

import numpy as np

from .regression import DemoStats

__all__ = ["STAGE_TOL", "STAGE_DEMOS", "ESCAPES", "check_overparam", "check_escapes",
           "leading_atoms", "gradient_atoms", "extra_atoms", "stage_demos", "continuation",
           "escape"]

STAGE_TOL = 1e-3
"""Relative decrease per alternation below which a fit above K atoms stops."""

STAGE_DEMOS = 2000
"""Demonstrations the fits above K atoms see at most."""

ESCAPES = (1, 4)
"""Extra atoms of each escape tried in turn after the fit at K (``escape``)."""


def check_overparam(value):
    """The number of extra atoms of the continuation: an int >= 0 (bool refused)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
        raise ValueError(f"overparam: expected an int >= 0 (extra atoms of the continuation), "
                         f"got {value!r}")
    return int(value)


def check_escapes(value):
    """The extra atoms of the escapes: a tuple of ints >= 1, possibly empty (bool refused)."""
    try:
        values = tuple(value)
    except TypeError:
        values = None
    if values is None or not all(isinstance(p, (int, np.integer)) and not isinstance(p, bool)
                                 and p >= 1 for p in values):
        raise ValueError(f"escapes: expected a sequence of ints >= 1 (extra atoms of each "
                         f"escape; empty for none), got {value!r}")
    return tuple(int(p) for p in values)


def leading_atoms(dictionary, coefficients, k):
    """The k leading right singular vectors of B = A Dᵀ (N, F), the fitted β_i = D a_i.

    D (F, K'), A (N, K') → (F, k), orthonormal columns: the k-dimensional subspace closest, in
    the least-squares sense, to the fit's task parameters.
    """
    betas = np.asarray(coefficients) @ np.asarray(dictionary).T
    return np.linalg.svd(betas, full_matrices=False)[2][:k].T.copy()


def gradient_atoms(stats: DemoStats, dictionary, coefficients, p):
    """The p leading directions outside span(D) of the loss's gradients in β: (F, p).

    −½∂L_i/∂β_i = h_i − G_i D a_i (eq. 5 from its sufficient statistics), one row per
    demonstration; projected off span(D), their leading right singular vectors are the
    directions in which the fits of the most demonstrations would still improve.
    """
    dictionary = np.asarray(dictionary)
    betas = np.asarray(coefficients) @ dictionary.T
    rows = stats.moment - np.einsum("nfg,ng->nf", stats.gram, betas)
    basis = np.linalg.qr(dictionary)[0]
    rows = rows - (rows @ basis) @ basis.T
    return np.linalg.svd(rows, full_matrices=False)[2][:p].T.copy()


def extra_atoms(stats: DemoStats, k, overparam, ridge):
    """How many of ``overparam`` extra atoms the demonstrations can carry, for K = ``k``.

    The largest p <= ``overparam`` with K + p <= min(F, N), at least F·(K+p) + N·(K+p)
    usable samples, and, without ridge, K + p samples in every demonstration.
    """
    n, f = len(stats), stats.n_features
    samples = stats.n_samples.sum()
    for p in range(overparam, 0, -1):
        atoms = k + p
        if (atoms <= min(f, n) and samples >= (f + n) * atoms
                and (ridge > 0 or stats.n_samples.min() >= atoms)):
            return p
    return 0


def stage_demos(stats: DemoStats, limit=STAGE_DEMOS):
    """The demonstrations the fits above K see: all, or ``limit`` of them evenly spaced."""
    if len(stats) <= limit:
        return stats
    return stats[np.unique(np.linspace(0, len(stats) - 1, limit).round().astype(int))]


def continuation(learn, k, n_extra, start, tol):
    """Fit K + ``n_extra`` atoms from ``start``, then K + n_extra − 1, ..., K from the last.

    ``learn(n_atoms, init, tol, last)`` runs one alternating minimization of eq. 5 (on all
    demonstrations if ``last``, else on ``stage_demos``) and returns (D (F, n_atoms),
    A (n, n_atoms), objective history, alternations, L(D, A)). The fits above
    K stop at ``max(tol, STAGE_TOL)``; the last at ``tol``. Returns the last fit's result, its
    alternations replaced by the total over all fits.
    """
    result = learn(k + n_extra, start, max(tol, STAGE_TOL), False)
    total = result[3]
    for atoms in range(k + n_extra - 1, k - 1, -1):
        init = leading_atoms(result[0], result[1], atoms)
        last = atoms == k
        result = learn(atoms, init, tol if last else max(tol, STAGE_TOL), last)
        total += result[3]
    return result[:3] + (total,) + result[4:]


def escape(learn, stats: DemoStats, result, k, extras, tol):
    """Try to leave the fit ``result`` at K atoms, once per p in ``extras`` (module docstring).

    ``stats`` are the statistics the fit at K minimized; ``learn`` and ``tol`` as in
    ``continuation``. Each try starts K + p atoms from D and ``gradient_atoms``, continues
    down to K, and replaces ``result`` if its objective is lower. Returns the kept result,
    its alternations replaced by the total over every fit, the tries included.
    """
    total = result[3]
    for p in extras:
        init = np.hstack([result[0], gradient_atoms(stats, result[0], result[1], p)])
        trial = continuation(learn, k, p, init, tol)
        total += trial[3]
        if trial[2][-1] < result[2][-1]:
            result = trial
    return result[:3] + (total,) + result[4:]
