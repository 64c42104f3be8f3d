"""The demonstrator's atoms as the edges of the smallest cone around the coefficients.

Without constraints the full learner recovers span(D) but not D: D R and R⁻¹a_i fit as well
for any invertible K×K R. The demonstrator mixes its atoms with positive weights, so in the
learned basis every task's coefficients a_i = R c_i, c_i ≥ 0, lie in the cone spanned by the
columns of R. With W = R⁻¹ that cone is {a : W a ≥ 0}, and of the cones {a : W a ≥ 0} that
hold every a_i, the demonstrator's is the smallest when the mixtures are spread over the
cone's faces ("sufficiently scattered"; Lin, Ma, Li, Chi & Ambikapathi 2015): it maximizes
|det W| with each row w_k scaled so that w_k · m = 1, m the mean coefficient (the conic form
of the minimum-volume enclosing simplex, MVES, of Chan, Chi, Huang & Ma 2009). det W is linear
in each row, so the search holds the other rows and solves two linear programs for each row
in turn, as MVES does.

The demonstrations that barely excite some direction of the span have coefficients the data
do not determine there, and they hold the cone open: noise-free, on the default run's
validation split, the demonstrator's cone did not hold the coefficients of the least excited
demonstrations (min_k w_k·a_i down to −1.6), and the cone found from all of them matched 3
of the 6 atoms. ``cone_atoms`` therefore keeps the ``well_excited`` fraction
whose Gram matrix DᵀG_iD, in an orthonormal basis of the span, has the largest smallest
eigenvalue; from half of them all 6 atoms matched (cosine 1.00).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog

from .regression import DemoStats
from .validation import check_dictionary, check_positive_int

__all__ = ["NoConeError", "min_volume_cone", "cone_atoms"]


class NoConeError(ValueError):
    """No pointed cone holds the points: they surround the origin."""


def _row_lp(points, mean, objective):
    """argmax_w objectiveᵀw subject to points · w ≥ 0 and meanᵀw = 1 (HiGHS); None if the
    LP has no solution."""
    n, k = points.shape
    result = linprog(-objective, A_ub=-points, b_ub=np.zeros(n), A_eq=mean[None], b_eq=[1.0],
                     bounds=[(-1e6, 1e6)] * k, method="highs")
    return result.x if result.status == 0 else None


def _cofactors(w, row):
    """The cofactors of row ``row`` of W (K, K): det W = W[row] · cofactors."""
    k = len(w)
    rest = np.delete(w, row, axis=0)
    return np.array([(-1) ** (row + col) * np.linalg.det(np.delete(rest, col, axis=1))
                     for col in range(k)])


def min_volume_cone(points, *, n_starts=3, max_sweeps=50, random_state=0):
    """The smallest cone {a : W a ≥ 0} holding every point, by |det W| (module docstring).

    ``points`` (N, K), N ≥ K, are coefficients in some basis of the span. Each start draws a
    feasible, non-singular W (each row a vertex of its linear program for a random direction
    off the rows before it), then sweeps over the rows, each replaced by the better of its two
    linear programs (max and min of det W), until a sweep raises |det W| by less than 1e-9
    of itself. Returns W (K, K) of
    the start with the largest |det W|: each row w_k has w_k·m = 1, m the points' mean, and
    R = W⁻¹ holds the cone's edges as columns.
    """
    points = np.asarray(points, dtype=float)
    if points.ndim != 2 or points.shape[0] < points.shape[1] or not np.isfinite(points).all():
        raise ValueError(f"points: expected a finite array (N, K) with N ≥ K, got shape "
                         f"{points.shape}")
    n_starts = check_positive_int(n_starts, "n_starts")
    max_sweeps = check_positive_int(max_sweeps, "max_sweeps")
    k = points.shape[1]
    mean = points.mean(axis=0)
    rng = np.random.default_rng(random_state)
    best, best_det = None, -1.0
    for _ in range(n_starts):
        w = np.empty((k, k))
        for row in range(k):
            # a random direction off the rows so far, so that W starts non-singular
            v = rng.standard_normal(k)
            if row:
                basis = np.linalg.qr(w[:row].T)[0]
                v -= basis @ (basis.T @ v)
            found = [x for x in (_row_lp(points, mean, sign * v) for sign in (1.0, -1.0))
                     if x is not None]
            if not found:
                raise NoConeError("points: no cone {a : W a ≥ 0} with W m = 1 holds them "
                                  "(is their mean inside their cone?)")
            w[row] = max(found, key=lambda x: abs(x @ v))
        det = abs(np.linalg.det(w))
        for _ in range(max_sweeps):
            before = det
            for row in range(k):
                cof = _cofactors(w, row)
                for sign in (1.0, -1.0):
                    x = _row_lp(points, mean, sign * cof)
                    if x is not None and abs(x @ cof) > abs(w[row] @ cof):
                        w[row] = x
            det = abs(np.linalg.det(w))
            if det <= before * (1 + 1e-9):
                break
        if det > best_det:
            best, best_det = w, det
    return best


def cone_atoms(stats: DemoStats, dictionary, coefficients, *, well_excited=0.5, n_starts=3,
               random_state=0):
    """The atoms D R (F, K), unit norm, of the smallest cone around the coefficients.

    ``dictionary`` D (F, K) and ``coefficients`` A (N, K) are a fit of ``stats``'s N
    demonstrations (any basis of its span); the cone (``min_volume_cone``) is fitted to the
    rows of A of the ``well_excited`` fraction of demonstrations (at least K) whose DᵀG_iD,
    D orthonormalized, has the largest smallest eigenvalue (module docstring). ValueError
    if those rows surround the origin, so that no cone holds them: seen at σ = 0.002 (seed 2's
    validation split) from 70% of the demonstrations of a fit without EM.
    """
    dictionary = check_dictionary(dictionary, stats.n_features)
    coefficients = np.asarray(coefficients, dtype=float)
    k = dictionary.shape[1]
    if coefficients.shape != (len(stats), k):
        raise ValueError(f"coefficients: expected shape ({len(stats)}, {k}), got "
                         f"{coefficients.shape}")
    if not 0 < well_excited <= 1:
        raise ValueError(f"well_excited: expected a fraction in (0, 1], got {well_excited!r}")
    basis = np.linalg.qr(dictionary)[0]
    smallest = np.linalg.eigvalsh(np.einsum("fk,nfg,gl->nkl", basis, stats.gram, basis))[:, 0]
    keep = max(k, int(round(well_excited * len(smallest))))
    rows = coefficients[np.argsort(-smallest, kind="stable")[:keep]]
    try:
        w = min_volume_cone(rows, n_starts=n_starts, random_state=random_state)
    except NoConeError:
        raise NoConeError(f"coefficients: no cone {{a : W a ≥ 0}} holds those of the {keep} "
                          f"best excited demonstrations (they surround the origin); expected a "
                          f"fit's coefficients near a cone") from None
    atoms = dictionary @ np.linalg.inv(w)
    return atoms / np.linalg.norm(atoms, axis=0)
