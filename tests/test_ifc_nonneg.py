"""The batched non-negative QP (``ifc.regularizers.nonneg_qp``) against scipy's NNLS."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import nnls

from ifc_bench.ifc import regularizers
from ifc_bench.ifc.regularizers import MAX_CONDITION, nonneg_qp


def _jittered(m):
    """M with the jitter ``nonneg_qp`` says it adds: 1e-12 times the mean diagonal."""
    return m + 1e-12 * np.trace(m, axis1=1, axis2=2)[:, None, None] / m.shape[1] * np.eye(
        m.shape[1])


def _scipy(m, b):
    """min_{a ≥ 0} aᵀMa − 2bᵀa for each problem, by NNLS on M's Cholesky factor."""
    out = np.empty_like(b)
    for i in range(len(b)):
        chol = np.linalg.cholesky(m[i])
        out[i] = nnls(chol.T, np.linalg.solve(chol, b[i]))[0]
    return out


def _objective(m, b, a):
    return np.einsum("ni,nij,nj->n", a, m, a) - 2 * np.einsum("ni,ni->n", b, a)


def _problems(seed, n, k, rows, spread=0.0):
    """N random PSD problems whose minima have zeros; ``spread`` scales the columns apart."""
    rng = np.random.default_rng(seed)
    x = rng.normal(size=(n, rows, k)) * rng.lognormal(0.0, spread, size=(n, 1, k))
    m = x.transpose(0, 2, 1) @ x
    b = np.einsum("nij,nj->ni", m, rng.normal(size=(n, k))) + rng.normal(size=(n, k))
    return m, b


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), k=st.integers(1, 8), rows=st.integers(8, 30),
       spread=st.sampled_from([0.0, 1.0, 2.5]))
def test_the_minimum_is_scipys_and_meets_the_optimality_conditions(seed, k, rows, spread):
    m, b = _problems(seed, 60, k, rows, spread)
    a = nonneg_qp(m, b)
    m = _jittered(m)
    reference = _scipy(m, b)
    scale = np.abs(_objective(m, b, reference)) + np.abs(b).sum(axis=1) ** 2 / np.trace(
        m, axis1=1, axis2=2)
    assert (a >= 0).all()
    assert (_objective(m, b, a) - _objective(m, b, reference) <= 1e-9 * scale).all()
    gradient = np.einsum("nij,nj->ni", m, a) - b          # ≥ 0 off the support, 0 on it
    tol = 1e-8 * (np.abs(b) + np.einsum("nij,nj->ni", np.abs(m), a) + 1e-300)
    assert (gradient[a == 0] >= -tol[a == 0]).all()
    assert (np.abs(gradient[a > 0]) <= tol[a > 0]).all()


def test_any_support_guess_gives_the_same_minimum():
    m, b = _problems(3, 200, 6, 20, 1.0)
    plain = nonneg_qp(m, b)
    rng = np.random.default_rng(0)
    for support in (np.zeros(b.shape, bool), rng.random(b.shape) < 0.5, plain > 0):
        np.testing.assert_allclose(nonneg_qp(m, b, support), plain, rtol=1e-9, atol=1e-12)


def test_ill_conditioned_problems_and_singular_ones_match_scipy():
    # columns 1e6 apart: condition numbers far over MAX_CONDITION, and rank-deficient M
    for rows in (3, 30):
        m, b = _problems(5, 50, 6, rows, 0.0)
        m = m * np.logspace(0, 6, 6)[None, :, None] * np.logspace(0, 6, 6)[None, None, :]
        b = b * np.logspace(0, 6, 6)
        eigenvalues = np.linalg.eigvalsh(m)
        assert (eigenvalues[:, -1] > MAX_CONDITION * np.maximum(eigenvalues[:, 0], 1e-300)).all()
        np.testing.assert_allclose(nonneg_qp(m, b), _scipy(_jittered(m), b), rtol=1e-12)


@pytest.mark.parametrize("n", [0, 1])
def test_no_problem_and_one_problem(n):
    m, b = _problems(0, n, 4, 10)
    a = nonneg_qp(m, b)
    assert a.shape == (n, 4)
    if n:
        np.testing.assert_allclose(a, _scipy(_jittered(m), b), rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("setting", ["SWAPS", "MAX_CONDITION"])
def test_problems_left_to_nnls_are_solved_in_their_rows(monkeypatch, setting):
    m, b = _problems(7, 80, 6, 12, 1.0)
    expected = _scipy(_jittered(m), b)
    handed = []
    nnls_each = regularizers._nnls_each
    monkeypatch.setattr(regularizers, "_nnls_each",
                        lambda m, b, jittered: handed.append(len(b)) or nnls_each(m, b, jittered))
    if setting == "SWAPS":
        monkeypatch.setattr(regularizers, "SWAPS", 0)                  # every problem
    else:                                                               # half of them
        eigenvalues = np.linalg.eigvalsh(_jittered(m))
        monkeypatch.setattr(regularizers, "MAX_CONDITION",
                            np.median(eigenvalues[:, -1] / eigenvalues[:, 0]))
    np.testing.assert_allclose(nonneg_qp(m, b), expected, rtol=1e-9, atol=1e-12)
    assert handed == [80 if setting == "SWAPS" else 40]


def test_a_support_guess_of_another_shape_is_refused():
    m, b = _problems(0, 5, 3, 10)
    with pytest.raises(ValueError, match=r"support: expected shape \(5, 3\), like b, got \(5, 4\)"):
        nonneg_qp(m, b, np.ones((5, 4), bool))
