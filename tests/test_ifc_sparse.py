"""Sparse non-negative mixtures and the smallest cone around them (``ifc.sparse``, ``ifc.cone``),
on ideal first-order data of the demonstrator's own dictionary and mixtures."""

import itertools

import numpy as np
import pytest
from scipy.optimize import nnls

from ifc_bench.ifc import DemoStats, RBFFeatures, demo_stats, first_order_rollout, match_atoms
from ifc_bench.ifc.cone import NoConeError, cone_atoms, min_volume_cone
from ifc_bench.ifc.primitives import default_dictionary, sample_mixtures
from ifc_bench.ifc.sparse import identify_sparse, sparse_dictionary_fit, sparse_nonneg_code
from ifc_bench.ifc.steps import a_step

LAM, DT = 1.0, 0.02
FEATURES = RBFFeatures()


def _mixtures(rng, n, starts=2):
    """The demonstrator's atoms (F, 6), n of its mixtures (2 or 3 atoms, weights ≥ 0.5) and
    their noise-free statistics, each task shown from ``starts`` random starts."""
    dictionary = default_dictionary(FEATURES)
    coefficients = sample_mixtures(rng, n, dictionary.shape[1])
    betas = np.repeat(coefficients @ dictionary.T, starts, axis=0)
    positions, mask = first_order_rollout(FEATURES, betas, rng.uniform(0, 1, (len(betas), 2)),
                                          60, dt=DT, lam=LAM)
    per = demo_stats(None, FEATURES, LAM, positions=positions, mask=mask, dt=DT)
    f = FEATURES.n_features
    stats = DemoStats(per.gram.reshape(n, starts, f, f).sum(1),
                      per.moment.reshape(n, starts, f).sum(1), per.yy.reshape(n, starts).sum(1),
                      per.n_samples.reshape(n, starts).sum(1))
    return dictionary, coefficients, stats


def _brute_force(m, b, max_support):
    """The best non-negative fit on every support of at most ``max_support`` atoms, by
    scipy's NNLS on each: (K,), objective aᵀMa − 2bᵀa."""
    k = len(b)
    best, best_value = np.zeros(k), 0.0
    for size in range(1, max_support + 1):
        for support in itertools.combinations(range(k), size):
            idx = list(support)
            sub = np.linalg.cholesky(m[np.ix_(idx, idx)])          # M_S = L Lᵀ
            a_s = nnls(sub.T, np.linalg.solve(sub, b[idx]))[0]
            a = np.zeros(k)
            a[idx] = a_s
            value = a @ m @ a - 2 * b @ a
            if value < best_value - 1e-12:
                best, best_value = a, value
    return best, best_value


def test_the_sparse_code_is_the_best_non_negative_fit_on_small_supports():
    rng = np.random.default_rng(0)
    n, f, k = 40, 25, 6
    dictionary = rng.standard_normal((f, k))
    roots = rng.standard_normal((n, f, 8))
    gram = roots @ np.swapaxes(roots, 1, 2)                  # rank 8: DᵀG_iD is full rank
    moment = rng.standard_normal((n, f)) * 3
    stats = DemoStats(gram, moment, np.full(n, 1e3), np.full(n, 100))
    m = np.einsum("fk,nfg,gl->nkl", dictionary, gram, dictionary)
    b = moment @ dictionary
    for max_support in (1, 2, 3, k):
        coefficients, loss = sparse_nonneg_code(stats, dictionary, max_support)
        assert (coefficients >= 0).all()
        assert ((coefficients > 0).sum(axis=1) <= max_support).all()
        for i in range(n):
            expected, value = _brute_force(m[i], b[i], max_support)
            got = coefficients[i] @ m[i] @ coefficients[i] - 2 * b[i] @ coefficients[i]
            assert got <= value + 1e-8 * max(1.0, abs(value)), (max_support, i)
            np.testing.assert_allclose(coefficients[i], expected, rtol=1e-6, atol=1e-8)
        assert np.isclose(loss, stats.yy.sum() + np.sum(np.einsum("nk,nkl,nl->n", coefficients,
                                                                   m, coefficients)
                                                         - 2 * np.einsum("nk,nk->n", b,
                                                                         coefficients)))


def test_the_smallest_cone_around_sparse_mixtures_has_the_atoms_as_edges():
    rng = np.random.default_rng(1)
    k = 6
    edges = rng.standard_normal((k, k))                      # R: the atoms in some basis
    mixtures = sample_mixtures(rng, 300, k)
    w = min_volume_cone(mixtures @ edges.T)
    assert np.allclose(w @ (mixtures @ edges.T).mean(axis=0), 1.0)
    assert (mixtures @ edges.T @ w.T >= -1e-9).all()
    found = np.linalg.inv(w)
    assert match_atoms(edges, found)[1].min() > 0.9999


def test_min_volume_cone_refuses_too_few_points():
    with pytest.raises(ValueError, match="points: expected a finite array"):
        min_volume_cone(np.ones((3, 4)))
    with pytest.raises(ValueError, match="points"):
        min_volume_cone(np.full((8, 2), np.nan))


@pytest.mark.slow  # measured over 5 s (README, Tests)
def test_blind_identification_recovers_the_atoms_from_a_rotated_fit():
    """Noise-free, from the demonstrator's span in a random basis (what the unconstrained
    learner returns), the cone and the sparse fit give back the demonstrator's atoms."""
    rng = np.random.default_rng(2)
    dictionary, _, stats = _mixtures(rng, 150)
    rotated = dictionary @ rng.standard_normal((6, 6))
    before = match_atoms(dictionary, rotated)[1].min()
    atoms = cone_atoms(stats, rotated, a_step(stats, rotated, 1e-10)[0])
    assert match_atoms(dictionary, atoms)[1].min() > 0.999 > before
    found, coefficients, history = identify_sparse(stats, FEATURES, rotated, 3, ridge=1e-10)
    assert match_atoms(dictionary, found)[1].min() > 0.9999
    assert history[-1] <= 1e-9 * stats.yy.sum()
    assert ((coefficients > 0).sum(axis=1) <= 3).all()


def test_the_sparse_fit_returns_to_the_atoms_from_near_them():
    rng = np.random.default_rng(3)
    dictionary, _, stats = _mixtures(rng, 120)
    near = dictionary + 0.05 * np.linalg.norm(dictionary, axis=0) * rng.standard_normal(
        dictionary.shape) / np.sqrt(len(dictionary))
    start = match_atoms(dictionary, near)[1].min()
    found, _, history = sparse_dictionary_fit(stats, near, 3)
    assert all(b <= a for a, b in zip(history, history[1:]))
    assert match_atoms(dictionary, found)[1].min() > max(start, 0.9999)
    assert history[-1] <= 1e-9 * stats.yy.sum()
    # the alternating D-steps descend too, slowly (docstring)
    history = sparse_dictionary_fit(stats, near, 3, d_step="exact", max_iter=30)[2]
    assert all(b <= a for a, b in zip(history, history[1:])) and history[-1] < 0.5 * history[0]


def test_sparse_inputs_are_checked():
    rng = np.random.default_rng(4)
    dictionary, _, stats = _mixtures(rng, 20, starts=1)
    with pytest.raises(ValueError, match="max_support: expected at most K = 6"):
        sparse_nonneg_code(stats, dictionary, 7)
    with pytest.raises(ValueError, match="max_support"):
        sparse_nonneg_code(stats, dictionary, 0)
    with pytest.raises(ValueError, match="d_step: expected 'projected' or 'exact'"):
        sparse_dictionary_fit(stats, dictionary, 3, d_step="gradient")
    with pytest.raises(ValueError, match="well_excited"):
        cone_atoms(stats, dictionary, np.ones((20, 6)), well_excited=0.0)
    with pytest.raises(ValueError, match=r"coefficients: expected shape \(20, 6\)"):
        cone_atoms(stats, dictionary, np.ones((19, 6)))
    around = np.vstack([np.eye(6), -np.eye(6), np.ones((8, 6))])   # rows on every side of 0
    with pytest.raises(NoConeError, match="coefficients: no cone .* holds those of the 20 best"):
        cone_atoms(stats, dictionary, around, well_excited=1.0)
