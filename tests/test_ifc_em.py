"""ifc.em: EM on eq. 5's Gaussian model moves a noisy alternating fit towards the true span."""

import numpy as np
import pytest

from ifc_bench.eval.primitives import default_dictionary, sample_mixtures
from ifc_bench.ifc import DictionaryLearner, RBFFeatures, demo_stats, first_order_rollout, mix, principal_angles
from ifc_bench.ifc.em import em_dictionary
from ifc_bench.ifc.steps import a_step


def _data(n, noise, seed=0, t=80):
    rng = np.random.default_rng(seed)
    features = RBFFeatures()
    dictionary = default_dictionary(features)
    positions, mask = first_order_rollout(features, mix(dictionary, sample_mixtures(rng, n)),
                                          rng.uniform(0, 1, (n, 2)), t, dt=0.02)
    seen = positions + rng.normal(0, noise, positions.shape) if noise else positions
    return features, dictionary, demo_stats(None, features, positions=seen, mask=mask, dt=0.02)


def _fit(features, stats, roughness):
    model = DictionaryLearner(features, 6, ridge=stats.relative_ridge(1e-8),
                              roughness=roughness, random_state=0).fit(stats)
    return model, stats.with_roughness(features, model.roughness_penalty_)


def test_em_recovers_the_span_the_noisy_coefficients_pulled_astray():
    features, true, stats = _data(150, 0.001)
    model, penalized = _fit(features, stats, 1e-3)
    refined, prior, n_iter = em_dictionary(stats, model.components_, model.coefficients_,
                                           penalized=penalized)
    before = np.degrees(principal_angles(true, model.components_)).max()
    after = np.degrees(principal_angles(true, refined)).max()
    assert after < 0.7 * before, (before, after)
    np.testing.assert_allclose(np.linalg.norm(refined, axis=0), 1.0)
    # σ² is the residual variance per sample: of the order of the differenced noise.
    assert 0.1 * 2 * 0.001**2 / 0.02**2 < prior.noise_variance < 10 * 2 * 0.001**2 / 0.02**2
    assert 1 <= n_iter <= 200


def test_em_noise_free_is_alternating_least_squares_and_never_raises_the_loss():
    features, true, stats = _data(60, 0.0)
    model, _ = _fit(features, stats, 0.0)
    refined, prior, _ = em_dictionary(stats, model.components_, model.coefficients_)
    assert a_step(stats, refined)[1] <= a_step(stats, model.components_)[1] * (1 + 1e-9)
    assert np.degrees(principal_angles(model.components_, refined)).max() < 5
    assert prior.noise_variance < 1e-4 * float(stats.yy.sum()) / stats.n_samples.sum()


def test_em_checks_its_arguments():
    features, _, stats = _data(10, 0.0, t=30)
    start = np.linalg.qr(np.random.default_rng(0).standard_normal((25, 3)))[0]
    with pytest.raises(ValueError, match="coefficients: expected shape"):
        em_dictionary(stats, start, np.ones((9, 3)))
    with pytest.raises(ValueError, match="n_iter"):
        em_dictionary(stats, start, np.ones((10, 3)), n_iter=0)
