"""The learners of 4.1 and 4.2 fitted on the training demonstrations, at every noise level.

At each level every method's hyperparameters are chosen first, on a validation split of the
training demonstrations (``tuning``), and the learners are then fitted on all of them with
the chosen values. The dictionary methods carry the empirical-Bayes prior of their training
coefficients (``ifc.prior``): the full learner its own fitted A (or, when its EM refinement
is chosen, ``ifc.em``'s prior), the 4.1 learner and the oracle (the demonstrator's own
dictionary) the demonstrator's coefficients.

With ``Config.sparse`` (``--sparse``) the full learner also tries a sparse model
(``tuning.SPARSE_SUPPORT``): under each noise model, from the atoms of its best setting, the
blind search ``ifc.sparse.identify_sparse`` for atoms whose tasks mix at most 3 of them with
weights ≥ 0, each task then inferred as such a mixture under the prior of the fit's
coefficients; under noise the atoms it found are also refitted with each roughness weight
of ``tuning.roughness_weights``. If a sparse row validates best it is fitted again on all
the demonstrations (from two starts: the full learner's atoms and the split's sparse ones;
then with the chosen roughness weight), and the 4.1 learner and the oracle then infer
sparsely too, each with its own best sparse setting; otherwise all three infer with the
Gaussian prior. So the references always share the full learner's inference.
"""

from __future__ import annotations

import contextlib

from ifc_bench.ifc import CoefficientPrior, DictionaryFromCoefficients, DictionaryLearner, mix
from ifc_bench.ifc.em import em_dictionary
from ifc_bench.ifc.steps import a_step

from ..blas import one_blas_thread
from ..config import Config
from ..dataset import DemoDataset
from ..observation import observed_train, response_of, train_stats
from ..processes import map_in_processes
from .sparse_fit import GAUSSIAN_SETTING, gaussian_fallback, same_inference, smoothed, sparse_fit
from .tuning import (Validation, best_params, refinements, roughness_weights, sparse_settings,
                     validation_split)

__all__ = ["FINAL_STARTS", "fit_messages", "fit_models", "fit_tasks"]

FINAL_STARTS = 4
"""The full learner's fit on all the training demonstrations, and each of its validation fits
without the roughness prior, run ``FINAL_STARTS`` × ``Config.n_init`` starts; a validation
fit with the prior runs ``n_init``. Under noise the objective without the prior has many
minima, which it ranks as the validation error does, so validation scores such a fit as the
final fit will be run. With the prior the starts end in the same minimum, or nearly: their
validation scores at 4 and 16 starts agreed within 5e-3 in 11 of 12 groups of settings
measured (docs/results.md, *Validation fits without the roughness prior run the final
fit's starts*). That was measured at the weights of ``GRIDS``. At the weaker ones tried
under noise (``tuning.WEAK_ROUGHNESS``) the starts matter as without the prior (seed 0:
scores up to 0.05 apart at 4 and 16 starts), but their validation fits run ``n_init``
starts: run at 16, they changed the choice on 3 of the 20 noisy sweep cells and no mean
(docs/results.md, *Weak roughness priors under noise*). A fit's first ``n_init`` starts
are those of a fit of ``n_init``, so its best start, before the escapes, is never higher
than that fit's."""


def fit_messages(config: Config) -> int:
    """How many progress messages ``fit_models`` sends."""
    return len(_messages(0.0, 0)) * len(config.noise_levels)


def _full(features, stats, config: Config, lam, roughness, starts=1):
    """The full learner's alternating fit (eq. 5 from trajectories alone) from ``starts`` ×
    ``config.n_init`` starts, its prior, and the penalized statistics it minimized:
    (D, prior, model, penalized)."""
    model = DictionaryLearner(features, config.n_components, lam=lam,
                              ridge=stats.relative_ridge(config.coef_ridge), roughness=roughness,
                              n_init=starts * config.n_init,
                              random_state=config.seed).fit(stats)
    return (model.components_, CoefficientPrior.fit(stats, model.components_,
                                                    model.coefficients_),
            model, stats.with_roughness(features, model.roughness_penalty_))


def _polished(features, stats, fitted, lam, fit_ridge, config: Config):
    """The full learner's fit ``fitted`` (``_full``) ended at the relative A-step ridge
    ``fit_ridge`` when that is not the configuration's ``coef_ridge`` (``tuning.FIT_RIDGES``):
    the lower objective of two fits at ``fit_ridge``, the fitted atoms continued there (with
    the learner's escapes) and a fit run there from the flat start. The same tuple; a
    continued fit's ``n_iter_`` counts both of its fits."""
    if fit_ridge == config.coef_ridge:
        return fitted
    model = fitted[2]
    ridge = stats.relative_ridge(fit_ridge)
    continued = DictionaryLearner(features, model.n_components, lam=lam, ridge=ridge,
                                  roughness=model.roughness, init=model.components_).fit(stats)
    continued.n_iter_ += model.n_iter_
    # Continued from 1e-8, the fit can stay in a minimum its escapes do not leave (--quick
    # seed 6 noise-free: the split 29° off), where a run from the flat start reaches 0.23°;
    # on other data the run from the flat start is the one that stops (docs/results.md,
    # *The fit at 1e-12 is the better of two*).
    direct = DictionaryLearner(features, model.n_components, lam=lam, ridge=ridge,
                               roughness=model.roughness).fit(stats)
    kept = min((continued, direct), key=lambda m: m.loss_history_[-1])   # the first on ties
    return (kept.components_, CoefficientPrior.fit(stats, kept.components_, kept.coefficients_),
            kept, fitted[3])


def _refined(stats, fitted, em_iter, em_roughness=1):
    """The alternating fit, or its EM refinement (``ifc.em``) if ``em_iter``, with the fit's
    roughness prior or without it (``tuning.refinements``): (D, prior)."""
    dictionary, prior, model, penalized = fitted
    if not em_iter:
        return dictionary, prior
    refined, prior, _ = em_dictionary(stats, dictionary, model.coefficients_,
                                      penalized=penalized if em_roughness else None,
                                      n_iter=em_iter)
    return refined, prior


def _known(features, stats, coefficients, lam, dictionary=None):
    """The 4.1 learner (D from known A; or the demonstrator's D) with the prior of A."""
    if dictionary is None:
        dictionary = DictionaryFromCoefficients(features, lam=lam).fit(
            stats, coefficients).components_
    return dictionary, CoefficientPrior.fit(stats, dictionary, coefficients)


def _messages(noise, n_held):
    """The three progress messages of one noise level's fits, in the order they happen."""
    return (f"noise {noise:g}: every method's hyperparameters, on {n_held} held-out "
            f"demonstrations", f"noise {noise:g}: dictionary from coefficients (4.1)",
            f"noise {noise:g}: full dictionary learner (4.2)")


def _tune_model(train: DemoDataset, config: Config, level_index, split, model, say=None):
    """Noise level ``level_index``'s validation table (method → rows, ``Validation.table``)
    for noise model ``model``, the index of its ratio r in ``Config.position_noise``: every
    cost method's grid scored on the held-out demonstrations under that model. The first
    model's table has behavior cloning's rows too (it has no noise model), and says the
    level's first message. With ``config.sparse`` the dictionary methods' rows end with
    their sparse settings', the full learner's from its sparse fit, started from the atoms
    of its best setting (``sparse_fit``), when a cone holds their coefficients, under noise
    with each roughness weight of ``roughness_weights`` (``smoothed``).

    Returns (the table, the sparse fit's atoms (F, K), before any roughness, or None): the
    final sparse fit starts from them too (``_fit_level``)."""
    noise = config.noise_levels[level_index]
    r = config.position_noise[model]
    if model == 0 and say is not None:
        say(_messages(noise, len(split[1]))[0])
    features = train.make_features()
    positions = observed_train(train, noise, level_index, config.seed)
    stats = train_stats(train, noise, level_index, config.seed, response_of(train), positions, r)
    fit, held = split
    val = Validation(features, train.lam, {r: stats[held]}, positions[held],
                     train.commands[held], train.mask[held], train.dt,
                     mix(train.dictionary, train.coefficients[held]), config.coef_ridge)
    part = stats[fit]
    for method in ("flat", "flat_roughness"):
        val.try_method(method, position_noise=r)
    if model == 0:
        val.try_method("behavior_cloning")
    known = {"from_coefficients": _known(features, part, train.coefficients[fit], train.lam),
             "oracle": _known(features, part, train.coefficients[fit], train.lam,
                              train.dictionary)}
    for method, model_of in known.items():
        val.try_method(method, model_of, position_noise=r)
        if config.sparse:
            val.try_method(method, model_of, position_noise=r, settings=sparse_settings())
    fits = {}
    for roughness in roughness_weights(noise):
        fitted = _full(features, part, config, train.lam, roughness,
                       1 if roughness else FINAL_STARTS)
        settings = refinements(roughness)
        ends = {ridge: _polished(features, part, fitted, train.lam, ridge, config)
                for ridge in dict.fromkeys(em["fit_ridge"] for em in settings)}
        for em in settings:
            setting = {"roughness": roughness, **em}
            fits[tuple(setting.values())] = _refined(part, ends[em["fit_ridge"]],
                                                     em["em_iter"], em["em_roughness"])
            val.try_method("full", fits[tuple(setting.values())], fixed=setting,
                           position_noise=r)
    sparse = None
    if config.sparse:       # the sparse fit, from the setting that validated best
        best = best_params(val.table["full"])
        setting = {name: best[name] for name in GAUSSIAN_SETTING}
        sparse = sparse_fit(features, part, fits[tuple(setting.values())][0], config)
        for roughness in roughness_weights(noise, sparse=True) if sparse is not None else ():
            val.try_method("full", smoothed(features, part, sparse, roughness, config),
                           position_noise=r,
                           settings=sparse_settings({**setting, "sparse_roughness": roughness}))
    return val.table, None if sparse is None else sparse[0]


def _merged(tables):
    """One level's validation table from its noise models' (``_tune_model``, in the order of
    ``Config.position_noise``): each method's rows model after model, the methods in the
    first table's order, which has every method (behavior cloning's rows are there)."""
    return {method: [row for table in tables for row in table.get(method, ())]
            for method in tables[0]}


def _fit_level(train: DemoDataset, config: Config, level_index, table, say=None,
               sparse_starts=None):
    """``fit_models``'s dict for noise level ``level_index``, whose validation ``table``
    (``_merged``) has chosen every method's setting; ``say`` takes its messages.
    ``sparse_starts``: noise model r → the atoms of the sparse fit validated under it, or
    None; a chosen sparse fit starts from them too (``sparse_fit``)."""
    say = say or (lambda message: None)
    noise = config.noise_levels[level_index]
    messages = _messages(noise, 0)
    features = train.make_features()
    response = response_of(train)
    positions = observed_train(train, noise, level_index, config.seed)
    chosen = {method: dict(best_params(rows)) for method, rows in table.items()}
    by_model = {}

    def stats_at(r):
        """The training statistics under noise model r, each method's own choice."""
        if r not in by_model:
            by_model[r] = train_stats(train, noise, level_index, config.seed, response,
                                      positions, r)
        return by_model[r]

    say(messages[1])
    first_order = DictionaryFromCoefficients(features, lam=train.lam).fit(
        train_stats(train, noise, level_index, config.seed, (1.0,), positions),
        train.coefficients)
    say(messages[2])
    stats = stats_at(chosen["full"]["position_noise"])
    fitted_full = _polished(features, stats,
                            _full(features, stats, config, train.lam, chosen["full"]["roughness"],
                                  FINAL_STARTS),
                            train.lam, chosen["full"]["fit_ridge"], config)
    full = fitted_full[2]
    d_full, full_prior = _refined(stats, fitted_full, chosen["full"]["em_iter"],
                                  chosen["full"]["em_roughness"])
    if chosen["full"].get("max_support"):
        sparse = sparse_fit(features, stats, d_full, config,
                            (sparse_starts or {}).get(chosen["full"]["position_noise"]))
        if sparse is not None:
            d_full, full_prior = smoothed(features, stats, sparse,
                                          chosen["full"]["sparse_roughness"], config)
        else:
            chosen["full"] = gaussian_fallback(table["full"], chosen["full"])
    # the 4.1 learner and the oracle infer as the full learner does, sparse or not
    for method in ("from_coefficients", "oracle"):
        chosen[method] = same_inference(table[method], chosen["full"])
    d_coef, coef_prior = _known(features, stats_at(chosen["from_coefficients"]["position_noise"]),
                                train.coefficients, train.lam)
    loss = a_step(stats, d_full, stats.relative_ridge(config.coef_ridge))[1]
    priors = {"from_coefficients": coef_prior, "full": full_prior,
              "oracle": _known(features, stats_at(chosen["oracle"]["position_noise"]),
                               train.coefficients, train.lam, train.dictionary)[1]}
    return {"from_coefficients": d_coef, "full": d_full,
            "from_coefficients_first_order": first_order.components_,
            "priors": priors, "hyperparameters": chosen, "validation": table,
            "loss": loss, "relative_loss": loss / float(stats.yy.sum()), "n_iter": full.n_iter_}


def fit_models(train: DemoDataset, config: Config, progress=None, workers=1,
               on_level=None):
    """Choose every method's hyperparameters, then fit the learners, at every noise level.

    Returns a list, one dict per noise level, with
    - ``from_coefficients``, ``full``, ``from_coefficients_first_order``: dictionaries (F, K),
      the last the 4.1 dictionary fitted with the paper's first-order model (no actuator
      response), for comparison;
    - ``priors``: method → ``CoefficientPrior`` for ``methods.DICTIONARY_METHODS``;
    - ``hyperparameters``: method → the chosen setting; ``validation``: method → every
      setting tried with its validation score;
    - the full learner's ``loss`` L(D, A*(D)) of eq. 5 at its final D, ``relative_loss``
      (÷ ‖Y‖²) and ``n_iter``, the alternating fit's iterations.

    Validation is most of the work, and each level's is split by noise model
    (``fit_tasks``): with ``workers`` > 1 those tasks run in that many spawned processes
    (``processes.map_in_processes``), whose messages arrive as they are said, the levels'
    interleaved. Each level's learners are fitted here as soon as its tasks are done, while
    the processes go on with the next levels'. ``on_level`` (a callable of one level's
    dict, or None) then takes the levels in their order, here too, once fewer validation
    tasks are left than there are processes: a core would idle from then on, so its work
    (``pipeline.fit_and_evaluate`` evaluates the level) fills that time instead of slowing
    the validation. Everything runs with BLAS on one thread, as in the processes, so the
    results are the same bits either way, whatever the caller's BLAS threads.
    """
    say = progress or (lambda message: None)
    # the full learner fits K atoms, the 4.1 learner and the oracle the demonstrator's K_demo
    split = validation_split(train.positions[:, 0], config.validation_fraction, config.seed,
                             min_fit=max(config.n_components, train.dictionary.shape[1]))
    tasks = [(train, config, level, split, model) for level, model in _tasks(config)]
    levels, tables, starts, waiting = [], [], [], []
    with one_blas_thread():
        if workers <= 1 or len(tasks) < 2:
            validated = (_tune_model(*task, say=say) for task in tasks)
        else:
            validated = map_in_processes(_tune_model, tasks, workers,
                                         on_message=lambda index, message: say(message))
        # closed on any exception here, Ctrl-C included: that stops the processes at once
        with contextlib.closing(validated):
            for done, (table, start) in enumerate(validated, 1):   # in the order of the tasks
                tables.append(table)
                starts.append(start)
                if len(tables) == len(config.position_noise):
                    levels.append(_fit_level(train, config, len(levels), _merged(tables), say,
                                             dict(zip(config.position_noise, starts))))
                    waiting.append(levels[-1])
                    tables, starts = [], []
                if on_level is not None and len(tasks) - done < max(workers, 1):
                    for level in waiting:
                        on_level(level)
                    waiting = []
    return levels


def _tasks(config: Config):
    """The validation tasks of ``fit_models``, (noise level, noise model) index pairs."""
    return [(level, model) for level in range(len(config.noise_levels))
            for model in range(len(config.position_noise))]


def fit_tasks(config: Config) -> int:
    """How many validation tasks ``fit_models`` spreads over its processes: one per noise
    level and noise model."""
    return len(_tasks(config))
