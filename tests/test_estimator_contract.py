"""Every learner keeps scikit-learn's estimator contract: clone, params, repr, betas, score."""

import inspect

import numpy as np
import pytest

from ifc_bench.ifc import (BehaviorCloning, DemoStats, DictionaryFromCoefficients,
                           DictionaryLearner, FlatImitator, IncrementalDictionaryLearner,
                           NotFittedError, OnlineDictionaryLearner, RBFFeatures, Trajectory,
                           demo_stats, first_order_rollout)

LAM, DT = 0.05, 0.02
FEATURES = RBFFeatures()
POSITIONAL = {"features", "n_components", "known", "n_new"}
"""The arguments that say what is learned; every other hyperparameter is keyword-only."""


def _data(seed=0, n=40, k=3, starts=3, n_steps=60, dictionary=None):
    """Noise-free mixtures of K random atoms (or of ``dictionary``), each task from ``starts``
    starts, pooled: (D (F, K), A (n, K), DemoStats of n demonstrations, the trajectories of
    each task's first start)."""
    rng = np.random.default_rng(seed)
    if dictionary is None:
        dictionary = rng.standard_normal((25, k))
    coefficients = rng.uniform(-1, 1, (n, dictionary.shape[1]))
    betas = np.repeat(coefficients @ dictionary.T, starts, axis=0)
    positions, mask = first_order_rollout(FEATURES, betas, rng.uniform(0.1, 0.9, (n * starts, 2)),
                                          n_steps, dt=DT, lam=LAM)
    per = demo_stats(None, FEATURES, LAM, positions=positions, mask=mask, dt=DT)
    stats = DemoStats(per.gram.reshape(n, starts, 25, 25).sum(1),
                      per.moment.reshape(n, starts, 25).sum(1),
                      per.yy.reshape(n, starts).sum(1), per.n_samples.reshape(n, starts).sum(1))
    commands = np.diff(positions, axis=1) / DT
    trajectories = [Trajectory(positions[i], commands[i], mask[i], DT)
                    for i in range(0, n * starts, starts)]
    return dictionary, coefficients, stats, trajectories


KNOWN = np.linalg.qr(np.random.default_rng(20).standard_normal((25, 2)))[0]


def _learners():
    """One of every learner, with non-default arguments (arrays included)."""
    return [FlatImitator(FEATURES, lam=LAM, ridge=1e-3),
            DictionaryFromCoefficients(FEATURES, lam=LAM, ridge=1e-6),
            DictionaryLearner(FEATURES, 3, lam=LAM, ridge=1e-9, random_state=0),
            DictionaryLearner(FEATURES, 2, lam=LAM, init=KNOWN.copy()),
            OnlineDictionaryLearner(FEATURES, 3, lam=LAM, solver="moments"),
            IncrementalDictionaryLearner(FEATURES, KNOWN, n_new=1, lam=LAM, random_state=1),
            BehaviorCloning(FEATURES, ridge=1e-4)]


def _fit(model, stats, coefficients, trajectories):
    if isinstance(model, DictionaryFromCoefficients):
        return model.fit(stats, coefficients)
    return model.fit(trajectories if isinstance(model, BehaviorCloning) else stats)


def _learned(model):
    return sorted(n for n in vars(model) if n.endswith("_") and not n.startswith("_"))


def _same(a, b):
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.array_equal(a, b)
    if isinstance(a, RBFFeatures):
        return repr(a) == repr(b)
    return a == b


@pytest.mark.parametrize("model", _learners(), ids=repr)
def test_sklearn_clone_copies_the_parameters_and_none_of_the_fit(model):
    from sklearn.base import clone                       # the test extra's scikit-learn
    _, coefficients, stats, trajectories = _data()
    fitted = _fit(model, stats, coefficients, trajectories)
    learned = _learned(fitted)
    assert learned, "the fit learned nothing to leave behind"
    copy = clone(fitted)
    assert type(copy) is type(model) and copy is not model and not _learned(copy)
    params, copied = model.get_params(deep=False), copy.get_params(deep=False)
    assert params.keys() == copied.keys()
    assert all(_same(params[n], copied[n]) for n in params)
    assert repr(copy) == repr(model)
    # The clone learns what the original learned, from the same data.
    refit = _fit(copy, stats, coefficients, trajectories)
    assert _learned(refit) == learned
    for name in learned:
        if isinstance(getattr(fitted, name), np.ndarray):
            np.testing.assert_array_equal(getattr(refit, name), getattr(fitted, name))


@pytest.mark.parametrize("model", _learners(), ids=repr)
def test_hyperparameters_are_keyword_only(model):
    parameters = list(inspect.signature(type(model).__init__).parameters.values())[1:]
    wrong = [p.name for p in parameters
             if p.kind is not p.KEYWORD_ONLY and p.name not in POSITIONAL]
    assert not wrong
    assert parameters[0].name == "features"
    assert parameters[0].kind is inspect.Parameter.POSITIONAL_OR_KEYWORD


@pytest.mark.parametrize("model", _learners(), ids=repr)
def test_repr_is_readable_python(model):
    text = repr(model)
    assert "np.float64" not in text and "0x" not in text and "\n" not in text
    assert text.startswith(f"{type(model).__name__}(features=RBFFeatures(grid=(5, 5), "
                           f"sigma=0.25, low=(0.0, 0.0), high=(1.0, 1.0)), ")
    assert f"lam={LAM}" in text or isinstance(model, BehaviorCloning)


def test_every_cost_learner_has_the_same_betas_signature():
    with_betas = [m for m in _learners() if hasattr(m, "betas")]
    assert {type(m) for m in _learners()} - {type(m) for m in with_betas} == {BehaviorCloning}
    for model in with_betas:
        parameters = list(inspect.signature(model.betas).parameters.values())
        assert [(p.name, p.default, p.kind) for p in parameters] == [
            ("demonstrations", None, inspect.Parameter.POSITIONAL_OR_KEYWORD)], type(model)


def test_betas_of_the_fitted_and_of_new_demonstrations():
    dictionary, coefficients, stats, _ = _data()
    learner = DictionaryLearner(FEATURES, 3, lam=LAM).fit(stats)
    np.testing.assert_allclose(learner.betas(), learner.coefficients_ @ learner.components_.T)
    # Inferring the training demonstrations again is the fit's last A-step (eq. 6): its β.
    np.testing.assert_allclose(learner.betas(stats), learner.betas(), rtol=0,
                               atol=1e-8 * np.abs(learner.betas()).max())
    # Noise-free, both come near the demonstrator's β = D a; how near depends on how well
    # 3 starts × 60 steps excite the features (measured 4e-6 relative, BLAS-dependent).
    truth = coefficients @ dictionary.T
    for model in (learner, DictionaryFromCoefficients(FEATURES, lam=LAM).fit(stats, coefficients)):
        assert np.linalg.norm(model.betas(stats) - truth) < 1e-4 * np.linalg.norm(truth)
        assert np.linalg.norm(model.betas() - truth) < 1e-4 * np.linalg.norm(truth)
    # The flat imitator infers each demonstration's β on its own (eq. 3), with its ridge.
    flat = FlatImitator(FEATURES, lam=LAM, ridge=1e-4).fit(stats)
    np.testing.assert_array_equal(flat.betas(), flat.coef_)
    np.testing.assert_allclose(flat.betas(stats[5:9]), flat.coef_[5:9], rtol=1e-12, atol=0)
    # New mixtures of the same atoms, each seen from one start.
    _, new_coefficients, new_stats, _ = _data(seed=1, n=5, starts=1, dictionary=dictionary)
    assert np.linalg.norm(learner.betas(new_stats) - new_coefficients @ dictionary.T) < (
        1e-4 * np.linalg.norm(new_coefficients @ dictionary.T))


def test_betas_without_demonstrations_says_what_the_streaming_learner_lacks():
    _, _, stats, _ = _data()
    online = OnlineDictionaryLearner(FEATURES, 3, lam=LAM).fit(stats)
    with pytest.raises(ValueError, match=r"demonstrations: OnlineDictionaryLearner keeps no "
                                         r"coefficients.*expected demonstrations.*got None"):
        online.betas()
    assert online.betas(stats[:4]).shape == (4, 25)
    with pytest.raises(NotFittedError):
        OnlineDictionaryLearner(FEATURES, 3, lam=LAM).betas(stats)


def test_score_is_minus_eq5_loss_and_ranks_dictionaries_on_held_out_demonstrations():
    _, _, stats, _ = _data(n=60)
    train, held_out = stats[:40], stats[40:]
    model = DictionaryLearner(FEATURES, 3, lam=LAM).fit(train)
    assert np.isclose(model.score(train), -model.loss_, rtol=1e-6, atol=1e-12 * train.yy.sum())
    # Noise-free, the learned span explains the held-out tasks; two atoms of it do not.
    assert -model.score(held_out) < 1e-8 * held_out.yy.sum()
    smaller = DictionaryLearner(FEATURES, 2, lam=LAM).fit(train)
    assert smaller.score(held_out) < -1e-3 * held_out.yy.sum()
    assert DictionaryLearner(FEATURES, 3, lam=LAM).fit(train).score(held_out) == model.score(
        held_out)
    assert isinstance(model.score(held_out), float)
    with pytest.raises(NotFittedError):
        DictionaryLearner(FEATURES, 3, lam=LAM).score(held_out)
    for learner in (FlatImitator(FEATURES), BehaviorCloning(FEATURES)):
        assert not hasattr(learner, "score")               # no model shared across tasks
