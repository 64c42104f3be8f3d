"""The fair protocol of 4.2: one validation rule for every method, and the empirical-Bayes prior."""

import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest

from conftest import mixture_stats

from ifc_bench.eval.blas import one_blas_thread
from ifc_bench.eval.config import Config
from ifc_bench.eval.paper import METHODS, fit_models
from ifc_bench.eval.paper.methods import COST_METHODS
from ifc_bench.eval.paper.fitting import FINAL_STARTS, _full, _polished, _refined
from ifc_bench.eval.paper.tuning import (EM_ITER, FIT_RIDGES, GRIDS, WEAK_ROUGHNESS, Validation,
                                         best_params, candidates, refinements,
                                         roughness_weights, validation_split)
from ifc_bench.ifc import (CoefficientPrior, DictionaryLearner, infer_coefficients,
                           infer_with_prior, mix, policy_metric, principal_angles, state_grid)
from ifc_bench.ifc.em import em_dictionary


def test_the_split_is_disjoint_complete_seeded_and_blind_to_the_order():
    starts = np.random.default_rng(0).uniform(0, 1, (40, 2))
    fit, val = validation_split(starts, 0.25, seed=3)
    assert len(val) == 10 and len(fit) == 30
    assert sorted(np.concatenate([fit, val])) == list(range(40))
    again = validation_split(starts, 0.25, seed=3)
    assert all(np.array_equal(a, b) for a, b in zip((fit, val), again))
    assert not np.array_equal(val, validation_split(starts, 0.25, seed=4)[1])
    # The same demonstrations are held out when the dataset comes in another order.
    order = np.random.default_rng(1).permutation(40)
    _, val_permuted = validation_split(starts[order], 0.25, seed=3)
    assert sorted(order[val_permuted]) == sorted(val)
    assert len(validation_split(starts[:3], 0.01, seed=0)[1]) == 1     # never an empty split
    # K demonstrations stay to fit; with no one left to hold out, a clear error.
    assert len(validation_split(starts[:8], 0.5, seed=0, min_fit=6)[0]) == 6
    with pytest.raises(ValueError, match="expected more than 6"):
        validation_split(starts[:6], 0.25, seed=0, min_fit=6)


def test_every_method_has_a_grid_and_full_searches_the_product():
    assert set(GRIDS) == set(METHODS)
    full = candidates("full")
    assert len(full) == np.prod([len(v) for v in GRIDS["full"].values()])
    assert {tuple(sorted(c)) for c in full} == {("em_iter", "em_roughness", "fit_ridge",
                                                  "prior_scale", "roughness")}


def test_fixed_values_hold_in_grid_order_on_the_grid_or_off_it():
    fixed = {"roughness": 1e-3, "fit_ridge": FIT_RIDGES[0], "em_iter": EM_ITER, "em_roughness": 0}
    on_grid = [c for c in candidates("full") if all(c[n] == v for n, v in fixed.items())]
    assert candidates("full", fixed) == on_grid
    assert len(on_grid) == len(GRIDS["full"]["prior_scale"])
    off = candidates("full", {**fixed, "roughness": WEAK_ROUGHNESS[0]})
    assert off == [{**c, "roughness": WEAK_ROUGHNESS[0]} for c in on_grid]
    assert [list(c) for c in off] == [list(GRIDS["full"])] * len(off)
    with pytest.raises(ValueError,
                       match=r"fixed: expected names of full's grid .*, got \['ridge'\]"):
        candidates("full", {"ridge": 1e-8})


def test_the_weak_roughness_weights_are_tried_under_noise_only():
    from ifc_bench.eval.pipeline import record
    config = dataclasses.replace(Config(), n_train=24, n_test=4, n_steps=40, n_new_starts=1,
                                 n_init=1, noise_levels=(0.0, 0.001), position_noise=(0.0,))
    clean, noisy = fit_models(record(config), config)
    grid = GRIDS["full"]["roughness"]
    assert {row["params"]["roughness"] for row in clean["validation"]["full"]} == set(grid)
    assert {row["params"]["roughness"] for row in noisy["validation"]["full"]} == {
        *grid, *WEAK_ROUGHNESS}
    assert max(WEAK_ROUGHNESS) < min(w for w in grid if w)


def test_the_settings_tried_after_a_fit_repeat_none_and_release_only_a_prior_there_is():
    first, smaller = FIT_RIDGES
    for roughness in roughness_weights(0.001):
        settings = refinements(roughness)
        keys = [tuple(sorted(s.items())) for s in settings]
        assert len(set(keys)) == len(keys)
        assert all(set(s) | {"roughness", "prior_scale"} == set(GRIDS["full"]) for s in settings)
        for ridge in FIT_RIDGES:           # a fit with the roughness prior ends at the first
            ended = {"fit_ridge": ridge, "em_iter": 0, "em_roughness": 1} in settings
            assert ended == (ridge == first or roughness == 0)
            assert {"fit_ridge": ridge, "em_iter": 0, "em_roughness": 0} not in settings
        released = {"fit_ridge": first, "em_iter": EM_ITER, "em_roughness": 0} in settings
        assert released == (roughness > 0)
        # EM starts from the first ridge's fit only
        assert not any(s["em_iter"] and s["fit_ridge"] == smaller for s in settings)


def test_a_setting_whose_field_is_not_finite_is_never_chosen():
    rows = [{"params": {"x": 0}, "score": float("nan")}, {"params": {"x": 1}, "score": 0.5},
            {"params": {"x": 2}, "score": 0.5}, {"params": {"x": 3}, "score": float("inf")}]
    assert best_params(rows) == {"x": 1}
    assert Validation.best(SimpleNamespace(table={"m": rows}), "m") == {"x": 1}


def test_a_fit_continued_at_a_smaller_ridge_recovers_the_span_noise_free():
    features, dictionary, _, stats = mixture_stats(40, 0.0)
    config = Config(n_init=1)
    fitted = _full(features, stats, config, 1.0, 0.0)
    assert _polished(features, stats, fitted, 1.0, config.coef_ridge, config) is fitted
    continued = _polished(features, stats, fitted, 1.0, FIT_RIDGES[1], config)
    assert continued[2].n_iter_ > fitted[2].n_iter_
    metric = policy_metric(features, state_grid(features, 21))
    before = principal_angles(dictionary, fitted[0], metric).max()
    after = principal_angles(dictionary, continued[0], metric).max()
    assert after < 0.1 * before


@pytest.mark.slow  # measured over 5 s (README, Tests)
def test_a_fit_ended_at_a_smaller_ridge_keeps_the_lower_of_its_two_fits():
    # Measured on 40 data sets mixture_stats(30, 0.0, seed), BLAS on one thread: ended at
    # 1e-12, the fit continued from 1e-8 stopped more than 5° off on 2 (seeds 24 and 34: 52°
    # and 74°), one run at 1e-12 from the flat start on 3 (7, 10 and 25: 78–89°), and the
    # lower objective of the two on none (at most 2.3°). Which fits stop depends on the
    # machine's rounding: on another, none of the continued fits and one from the flat start
    # (seed 21, 85°), and the kept fit at most 2.2° off (seed 19). So the test runs all 40 and
    # asks that one fit at least stopped off.
    from ifc_bench.eval.blas import one_blas_thread
    config = Config(n_init=1)
    stuck = {"continued": 0, "direct": 0}
    for seed in range(40):
        features, dictionary, _, stats = mixture_stats(30, 0.0, seed)
        ridge = stats.relative_ridge(FIT_RIDGES[1])
        with one_blas_thread():
            fitted = _full(features, stats, config, 1.0, 0.0)
            ended = _polished(features, stats, fitted, 1.0, FIT_RIDGES[1], config)[2]
            fits = {"continued": DictionaryLearner(features, 6, ridge=ridge,
                                                   init=fitted[0]).fit(stats),
                    "direct": DictionaryLearner(features, 6, ridge=ridge).fit(stats)}
        assert ended.loss_history_[-1] == min(m.loss_history_[-1] for m in fits.values())
        for name, model in fits.items():
            stuck[name] += np.degrees(principal_angles(dictionary, model.components_)).max() > 10
        assert np.degrees(principal_angles(dictionary, ended.components_)).max() < 5, seed
        assert ended.loss_ < 1e-12 * stats.yy.sum(), seed
    assert sum(stuck.values()) >= 1, f"no fit stopped off here, so none was kept from: {stuck}"


def test_released_em_starts_from_the_rough_fit_and_drops_its_prior():
    features, _, _, stats = mixture_stats(80, 0.002)
    fitted = _full(features, stats, Config(n_init=1), 1.0, 1e-2)
    model = fitted[2]
    kept, _ = _refined(stats, fitted, 20)
    released, prior = _refined(stats, fitted, 20, em_roughness=0)
    alone, alone_prior, _ = em_dictionary(stats, model.components_, model.coefficients_,
                                          n_iter=20)
    np.testing.assert_array_equal(released, alone)
    assert prior.noise_variance == alone_prior.noise_variance
    assert np.abs(released - kept).max() > 1e-3


def test_the_prior_is_eq_6_without_noise_and_helps_under_it():
    _, dictionary, coefficients, clean = mixture_stats(120, 0.0)
    prior = CoefficientPrior.fit(clean, dictionary, coefficients)
    assert prior.noise_variance < 1e-12
    np.testing.assert_allclose(infer_with_prior(clean, dictionary, prior, 1.0),
                               infer_coefficients(clean, dictionary), atol=1e-6)
    _, _, _, noisy = mixture_stats(120, 0.002)
    prior = CoefficientPrior.fit(noisy, dictionary, coefficients)
    assert prior.noise_variance > 1e-6
    plain = np.abs(infer_with_prior(noisy, dictionary, prior, 0.0) - coefficients).mean()
    bayes = np.abs(infer_with_prior(noisy, dictionary, prior, 1.0) - coefficients).mean()
    assert bayes < 0.8 * plain
    with pytest.raises(ValueError, match="scale: expected"):
        infer_with_prior(noisy, dictionary, prior, -1.0)
    # the ridge is on β = D a: without the prior, a change of basis R of the atoms leaves
    # every inferred β as it was
    mixing = np.random.default_rng(3).normal(size=(6, 6)) + 3 * np.eye(6)
    moved = CoefficientPrior.fit(noisy, dictionary @ mixing,
                                 coefficients @ np.linalg.inv(mixing).T)
    for scale, ridge in ((0.0, 1e-2), (0.0, 1e-4)):
        np.testing.assert_allclose(
            mix(dictionary @ mixing, infer_with_prior(noisy, dictionary @ mixing, moved, scale,
                                                      ridge=ridge)),
            mix(dictionary, infer_with_prior(noisy, dictionary, prior, scale, ridge=ridge)),
            rtol=1e-6, atol=1e-9)
    with pytest.raises(ValueError, match="prior: expected 5 coefficients"):
        infer_with_prior(noisy, dictionary[:, :5], prior)


@pytest.mark.slow  # measured over 5 s (README, Tests)
def test_fit_models_chooses_each_setting_on_validation_alone(monkeypatch):
    """The choice is the argmin of the validation table, and the test tasks play no part:
    the same training set gives the same choice whatever the evaluation draws."""
    from ifc_bench.eval.pipeline import record
    config = dataclasses.replace(Config(), n_train=24, n_test=4, n_steps=40, n_new_starts=1,
                                 n_init=1, noise_levels=(0.001,))
    dataset = record(config)
    level, = fit_models(dataset, config)
    tried = {m: len(candidates(m)) for m in METHODS} | {"full": len(GRIDS["full"]["prior_scale"])
             * sum(len(refinements(r)) for r in roughness_weights(0.001))}
    # each cost method tries its grid under every noise model; behavior cloning has none
    models = {m: len(config.position_noise) for m in COST_METHODS} | {"behavior_cloning": 1}
    assert len(config.position_noise) == 3
    for method in METHODS:
        rows = level["validation"][method]
        assert len(rows) == tried[method] * models[method], method
        best = min(rows, key=lambda row: row["score"])
        assert level["hyperparameters"][method] == best["params"]
    again, = fit_models(dataset, dataclasses.replace(config, n_test=9, n_new_starts=3))
    assert again["hyperparameters"] == level["hyperparameters"]
    np.testing.assert_array_equal(again["full"], level["full"])


def test_more_starts_never_keep_a_higher_objective():
    """``FINAL_STARTS``: a fit of more starts runs those of a fit of fewer first, the same
    draws of the same seed, so its best run is never worse; under noise, where the
    objective has many minima, it is sometimes better."""
    lower = 0
    with one_blas_thread():                        # as every command fits: 0.2 s a start
        for seed in range(3):
            features, _, _, stats = mixture_stats(30, 0.0005, seed)
            few, many = (DictionaryLearner(features, 6, ridge=stats.relative_ridge(1e-8),
                                           n_init=n, escapes=(), random_state=seed).fit(stats)
                         for n in (1, FINAL_STARTS))
            assert many.loss_history_[-1] <= few.loss_history_[-1], seed
            lower += many.loss_history_[-1] < few.loss_history_[-1]
    assert lower >= 1


def test_the_fits_without_the_roughness_prior_run_more_starts(monkeypatch):
    """The full learner's fit on all the training demonstrations, and each validation fit
    without the roughness prior, run ``FINAL_STARTS`` × ``n_init`` starts; a validation fit
    with the prior runs ``n_init`` (the fits ended at another ridge, ``_polished``, one)."""
    from ifc_bench.eval.paper import fitting
    from ifc_bench.eval.pipeline import record
    config = dataclasses.replace(Config(), n_train=24, n_test=4, n_steps=40, n_new_starts=1,
                                 n_init=2, noise_levels=(0.001,), position_noise=(0.0,))
    dataset = record(config)
    seen = []

    class Recorded(DictionaryLearner):
        def fit(self, demonstrations):
            seen.append((len(demonstrations), self.roughness > 0, self.n_init))
            return super().fit(demonstrations)
    monkeypatch.setattr(fitting, "DictionaryLearner", Recorded)
    fit_models(dataset, config)
    held = round(config.validation_fraction * config.n_train)
    validation = [(rough, n) for size, rough, n in seen if size == config.n_train - held]
    assert {n for rough, n in validation if rough} == {config.n_init}
    assert {n for rough, n in validation if not rough} == {1, FINAL_STARTS * config.n_init}
    assert [n for size, _, n in seen if size == config.n_train and n > 1] == [
        FINAL_STARTS * config.n_init]


@pytest.mark.slow  # measured over 5 s (README, Tests)
@pytest.mark.parametrize("noise", [0.0, 0.0005])
def test_the_headline_means_do_not_depend_on_the_order_of_the_training_set(noise, monkeypatch):
    """Issue 10: permuting the training demonstrations moves no headline mean by over 5%.
    Under noise each demonstration keeps its own noise draw, permuted with it: the noise is
    drawn in dataset order, and a new order would otherwise pair it with other trajectories."""
    from ifc_bench.eval.body import Body
    from ifc_bench.eval.paper import evaluate, fitting
    from ifc_bench.eval.pipeline import record
    config = dataclasses.replace(Config(), n_train=40, n_test=12, n_steps=60, n_new_starts=2,
                                 n_init=1, noise_levels=(noise,))
    dataset = record(config)
    order = np.random.default_rng(7).permutation(len(dataset))
    permuted = dataclasses.replace(dataset, **{
        name: getattr(dataset, name)[order]
        for name in ("positions", "commands", "limit", "clipped", "coefficients")})
    observed = fitting.observed_train

    def observed_with_own_noise(train, *args):
        return observed(dataset, *args)[order] if train is permuted else observed(train, *args)

    monkeypatch.setattr(fitting, "observed_train", observed_with_own_noise)
    if noise:
        np.testing.assert_array_equal(observed_with_own_noise(permuted, noise, 0, 0),
                                      observed(dataset, noise, 0, 0)[order])
    body = Body.for_dataset(dataset, config.n_steps)
    means = []
    for data in (dataset, permuted):
        levels, _ = evaluate(data, fit_models(data, config), body, config)
        exp42 = levels[0]["experiment_4_2"]
        means.append({m: exp42[m]["policy_field"]["field_error_mean"] for m in METHODS}
                     | {f"{m} new start": exp42[m]["new_start"]["rel_l2_mean"]
                        for m in METHODS})
    for name, value in means[0].items():
        assert means[1][name] == pytest.approx(value, rel=0.05), name
