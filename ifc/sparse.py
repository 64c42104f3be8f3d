"""Sparse non-negative mixtures: each task mixes at most s of the K atoms, with weights ≥ 0.

The demonstrator's tasks mix 2 or 3 of its 6 primitives with positive weights
(``primitives.sample_mixtures``). Eq. 5 with free coefficients cannot use that, and under
observation noise its optimum leaves one direction of the span far off (README, *Where the
dictionary does not help*). With each a_i restricted to at most s non-negative entries the
loss does single out the demonstrator's atoms: on 4.2's validation splits of seeds 0–4, the
fit below started from them stays there (worst atom cosine 0.99–1.00 at σ = 0.0005,
0.92–0.96 at σ = 0.002), and ``identify_sparse``, blind, ends in the same minimum on all 5
seeds at σ = 0.0005 and on 2 at σ = 0.002 (``benchmarks/bench_sparse_identification.py``;
docs/results.md).

- ``sparse_nonneg_code``: the A-step, exact: for each demonstration the best of the
  non-negative least-squares fits on every support of at most s atoms (eq. 6 restricted).
- ``sparse_dictionary_fit``: eq. 5 minimized under that constraint, by Levenberg–Marquardt
  steps on L(D, A*(D)) (as ``steps.lm_step``) or alternating exact D-steps; unit-norm atoms.
- ``identify_sparse``: the blind search, from an unconstrained fit: the smallest cone around
  its coefficients (``cone.cone_atoms``), a non-negative fit with a small L1 penalty from
  there, then ``sparse_dictionary_fit``.
"""

from __future__ import annotations

import numpy as np

from .cone import cone_atoms
from .dictionary import DictionaryLearner
from .linalg import solve_psd
from .optimize import levenberg_marquardt
from .regression import DemoStats
from .regularizers import sparse_nonneg_qp
from .steps import (PackedGram, a_step, projected_system_of, reduced_grams, reduced_loss,
                    unit_atoms)
from .validation import check_dictionary, check_max_support, check_nonneg, check_positive_int

__all__ = ["sparse_nonneg_code", "sparse_dictionary_fit", "identify_sparse"]


def sparse_nonneg_code(stats: DemoStats, dictionary, max_support, ridge=0.0):
    """argmin over a_i ≥ 0 with at most ``max_support`` non-zeros of ‖Y_i − Φ_i D a_i‖² +
    ridge·‖a_i‖², for every demonstration: (A (N, K), the summed loss L of eq. 5).

    Exact, by every support (``regularizers.sparse_nonneg_qp``). A demonstration no
    support fits better than a = 0 keeps a = 0.
    """
    dictionary = check_dictionary(dictionary, stats.n_features)
    k = dictionary.shape[1]
    max_support = check_max_support(max_support, k)
    ridge = check_nonneg(ridge, "ridge")
    _, m = reduced_grams(stats, dictionary)                                   # Dᵀ G_i D
    b = stats.moment @ dictionary                                             # Dᵀ h_i
    coefficients = sparse_nonneg_qp(m + ridge * np.eye(k), b, max_support)
    return coefficients, reduced_loss(stats, b, m, coefficients)


def _projected_system(packed: PackedGram, stats: DemoStats, dictionary, coefficients, ridge):
    """``steps.projected_system`` with each a_i free on its support only (its zeros held):
    P_i = G_i D_S (D_SᵀG_iD_S + ridge)⁻¹ D_SᵀG_i, S = the support of a_i. (S (FK, FK), r)."""
    k = dictionary.shape[1]
    g_d, m = reduced_grams(stats, dictionary)
    active = coefficients > 0
    both = active[:, :, None] & active[:, None, :]
    # off the support: no column in G_i D, and an identity that keeps the system invertible
    system = np.where(both, m + ridge * np.eye(k), 0.0) + np.eye(k) * ~active[:, None, :]
    return projected_system_of(packed, stats, g_d * active[:, None, :], system, coefficients)


def sparse_dictionary_fit(stats: DemoStats, init, max_support, *, ridge=0.0,
                          d_step="projected", max_iter=1000, tol=1e-9):
    """Minimize eq. 5 with at most ``max_support`` non-negative coefficients per
    demonstration, from the atoms ``init`` (F, K).

    ``d_step="projected"``: Levenberg–Marquardt on L(D, A*(D)) with each a_i free on its
    support (``steps.lm_step``'s damping), the supports chosen again by
    ``sparse_nonneg_code`` at every trial D; a step is taken only if it lowers the objective.
    ``"exact"``: alternating exact D-steps and codes, which crawl: on the default run's
    validation split at σ = 0.0005, from the same atoms, 1,000 alternations (5.6 s) ended
    at an objective 3e-4 above the one 19 projected steps (0.2 s) reached. Both keep the
    atoms at unit norm and stop once an iteration lowers the objective by less than ``tol``
    times itself, or takes no step. Returns (D (F, K), A (N, K), the objective L +
    ridge·‖A‖² after each iteration).
    """
    dictionary = unit_atoms(check_dictionary(init, stats.n_features, "init"))
    max_iter = check_positive_int(max_iter, "max_iter")
    tol = check_nonneg(tol, "tol")
    ridge = check_nonneg(ridge, "ridge")
    if d_step not in ("projected", "exact"):
        raise ValueError(f"d_step: expected 'projected' or 'exact', got {d_step!r}")
    packed = PackedGram(stats)
    f, k = dictionary.shape

    def code(atoms):
        coefficients, loss = sparse_nonneg_code(stats, atoms, max_support, ridge)
        objective = loss + ridge * float(np.vdot(coefficients, coefficients))
        return objective, (atoms, coefficients, objective)

    objective, (_, coefficients, _) = code(dictionary)
    history, mu = [objective], 1e-3
    for _ in range(max_iter):
        if d_step == "exact":
            q, r = packed.normal_equations(coefficients)
            trial_objective, trial = code(unit_atoms(solve_psd(q, r).reshape(k, f).T))
            taken = trial if trial_objective <= history[-1] else None
        else:
            system, rhs = _projected_system(packed, stats, dictionary, coefficients, ridge)
            taken, mu = levenberg_marquardt(
                system, rhs, mu,
                lambda delta: code(unit_atoms(dictionary + delta.reshape(k, f).T)),
                history[-1])
            mu = max(mu / 3.0, 1e-12)
        if taken is None:
            break
        dictionary, coefficients, objective = taken
        history.append(objective)
        if history[-2] - history[-1] <= tol * abs(history[-2]):
            break
    return dictionary, coefficients, history


def identify_sparse(stats: DemoStats, features, dictionary, max_support, *, ridge=0.0,
                    l1=3e-3, well_excited=0.5, l1_iter=300, max_iter=1000, tol=1e-9,
                    random_state=0):
    """The demonstrator's atoms from a fit D (F, K) of eq. 5 without constraints, blind.

    1. The smallest cone around D's coefficients (eq. 6, A-step ridge ``ridge``) on the
       ``well_excited`` demonstrations (``cone.cone_atoms``): atoms close to the
       demonstrator's inside D's span, whose direction the noise may have turned.
    2. From them, a non-negative fit with the L1 penalty ``l1`` times the median |Dᵀh_i|
       (``DictionaryLearner(positive=True, l1=...)``, ``l1_iter`` alternations at most),
       which moves the span towards sparse mixtures without forcing a support yet.
    3. ``sparse_dictionary_fit`` from there, at most ``max_support`` atoms a task.

    ``features`` are the demonstrations' (``RBFFeatures``). Returns (D (F, K), A (N, K),
    the last fit's objective history).
    """
    dictionary = check_dictionary(dictionary, stats.n_features)
    k = dictionary.shape[1]
    check_max_support(max_support, k)
    l1 = check_nonneg(l1, "l1")
    start = cone_atoms(stats, dictionary, a_step(stats, dictionary, ridge)[0],
                       well_excited=well_excited, random_state=random_state)
    moved = start
    if l1:
        scale = float(np.median(np.abs(stats.moment @ start)))
        moved = DictionaryLearner(features, k, ridge=ridge, positive=True, l1=l1 * scale,
                                  init=start, max_iter=l1_iter).fit(stats).components_
    return sparse_dictionary_fit(stats, moved, max_support, ridge=ridge, max_iter=max_iter,
                                 tol=tol)
