"""The paper's experiments 4.1 and 4.2, with the demonstrator and every imitator on the MuJoCo body.

- 4.1: D learned from 200 demonstrations and their coefficients; the demonstrator and the
  imitator then run the same coefficients from the same random start.
- 4.2: D and A learned from trajectories alone. A new mixture is demonstrated once; each
  method infers it from that one demonstration and reproduces it from the demonstrator's start
  and from new random starts. Methods: flat imitator, dictionary-from-coefficients (4.1),
  full dictionary learner, and behavior cloning.

Observation noise (Gaussian, in state units) is added to every recorded position a learner
sees; the errors are measured against the noise-free demonstrator trajectories.
"""

from __future__ import annotations

import numpy as np

from ifc_bench.ifc import (demo_stats, descent_field, field_error, match_atoms, mix, policy_metric,
                 principal_angles, state_grid)

from .. import streams
from ..config import Config
from ..dataset import DemoDataset
from ..observation import observe, response_of
from ..stats import paired_ratio
from .methods import COST_METHODS, cost_betas, fit_cloner
from .protocol import (FIELD_GRID, METHODS, PAIRS, STAND_STILL, Protocol, example_tasks,
                       protocol)
from .samples import Samples, error_key

__all__ = ["experiment_4_1", "experiment_4_2", "Evaluation", "evaluate", "evaluate_messages"]


def dictionary_report(true, learned, features):
    """A learned dictionary against the demonstrator's: matched atoms and principal angles,
    Euclidean and in the policy metric M = mean_q J Jᵀ (``ifc.fields``), where a direction
    counts as much as the policy uses it."""
    order, cosine, scale = match_atoms(true, learned)
    metric = policy_metric(features, state_grid(features, FIELD_GRID))
    _, cosine_policy, _ = match_atoms(true, learned, metric)
    return {"matched_order": order.tolist(), "cosine": cosine.tolist(),
            "scale": scale.tolist(),
            "principal_angles_deg": np.degrees(principal_angles(true, learned)).tolist(),
            "cosine_policy_metric": cosine_policy.tolist(),
            "principal_angles_deg_policy_metric": np.degrees(
                principal_angles(true, learned, metric)).tolist()}


def experiment_4_1(train: DemoDataset, models, p: Protocol, body, samples: Samples, level,
                   shown=None):
    """4.1 at one noise level: the dictionary from coefficients replays every known task.

    ``shown``: training tasks whose reproductions are kept as examples (the default level).
    """
    d_coef, d_first = models["from_coefficients"], models["from_coefficients_first_order"]
    rep_train = body.run_betas(mix(d_coef, train.coefficients), p.train_eval_starts)
    rep_test = body.run_betas(mix(d_coef, p.test_coefficients), p.test_eval_starts)
    out = {"train": samples.errors(level, "4.1", "train", reference=p.ref_train.positions,
                                   reproduction=rep_train.positions),
           "test": samples.errors(level, "4.1", "test", reference=p.ref_test.positions,
                                  reproduction=rep_test.positions),
           "dictionary": dictionary_report(train.dictionary, d_coef, train.make_features())}
    out["first_order_model"] = {
        split: samples.errors(level, "4.1", "first_order", split, reference=ref.positions,
                              reproduction=body.run_betas(mix(d_first, coef),
                                                          starts).positions)
        for split, ref, coef, starts in (
            ("train", p.ref_train, train.coefficients, p.train_eval_starts),
            ("test", p.ref_test, p.test_coefficients, p.test_eval_starts))}
    # Known coefficients fix the atoms' order and scale: each atom's error, ‖d̂_k − d_k‖/‖d_k‖.
    for entry, learned in ((out, d_coef), (out["first_order_model"], d_first)):
        entry["atom_relative_error"] = (np.linalg.norm(learned - train.dictionary, axis=0)
                                        / np.linalg.norm(train.dictionary, axis=0)).tolist()
    if shown is not None:
        samples.example("4.1", "imitator", value=rep_train.positions[shown])
    return out


def _inferred_betas(stats, features, models, true_dictionary, config: Config):
    """Each cost-based method's β for the demonstrations, tuned (``methods``): method → (M, F).

    ``stats``: the demonstrations' statistics per noise model, ratio r → DemoStats, each
    method reading those of the one it chose. The oracle infers on ``true_dictionary``, the
    demonstrator's own.
    """
    dictionaries = {"from_coefficients": models["from_coefficients"], "full": models["full"],
                    "oracle": true_dictionary}
    out = {}
    for method in COST_METHODS:
        model = None
        if method in dictionaries:
            model = (dictionaries[method], models["priors"][method])
        params = models["hyperparameters"][method]
        out[method] = cost_betas(method, stats[params["position_noise"]], features, params,
                                 model, config.coef_ridge)
    return out


def experiment_4_2(train: DemoDataset, models, p: Protocol, body, samples: Samples, config,
                   level, noise, shown=None):
    """4.2 at one noise level: every method imitates each task from its one demonstration.

    ``shown``: test tasks whose trajectories and costs are kept as examples.
    """
    features, demo = train.make_features(), p.demo
    n_test, n_new = config.n_test, config.n_new_starts
    demo_seen = observe(demo.positions, noise,
                        streams.generator(config.seed, streams.DEMO_NOISE, level))
    stats = {r: demo_stats(None, features, train.lam, positions=demo_seen, mask=demo.mask,
                           dt=demo.dt, response=response_of(train), position_noise=r)
             for r in sorted({models["hyperparameters"][m]["position_noise"]
                              for m in COST_METHODS})}
    betas = _inferred_betas(stats, features, models, train.dictionary, config)
    cloner = fit_cloner(features, demo_seen, demo.commands, demo.mask, demo.dt,
                        models["hyperparameters"]["behavior_cloning"])
    field_errors = _fields(features, train.lam, betas, cloner, p.test_betas)
    out = {}
    for method in METHODS:
        if method == "behavior_cloning":
            same = body.run_policy(cloner.policy(), p.demo_starts)
            new = body.run_policy(cloner.policy(np.repeat(np.arange(n_test), n_new)),
                                  p.new_starts)
        else:
            same = body.run_betas(betas[method], p.demo_starts)
            new = body.run_betas(np.repeat(betas[method], n_new, axis=0), p.new_starts)
        out[method] = {
            "same_start": samples.errors(level, "4.2", method, "same_start",
                                         reference=demo.positions, reproduction=same.positions),
            "new_start": samples.errors(level, "4.2", method, "new_start",
                                        reference=p.ref_new.positions,
                                        reproduction=new.positions),
            "policy_field": samples.field_errors(level, method, field_errors[method])}
        if shown is not None:
            samples.example(method, "same_start", value=same.positions[shown])
            samples.example(method, "new_start", value=new.positions.reshape(
                n_test, n_new, *new.positions.shape[1:])[shown])
            if method != "behavior_cloning":
                samples.example(method, "beta", value=betas[method][shown])
    out["full"]["fit"] = {
        "loss": models["loss"], "relative_loss": models["relative_loss"],
        "n_iter": models["n_iter"],
        "dictionary": dictionary_report(train.dictionary, models["full"], features)}
    out[STAND_STILL] = _stand_still(p, samples, level, n_test)
    out["hyperparameters"] = models["hyperparameters"]
    out["validation"] = models["validation"]
    out["ratios"] = {f"{a}/{b}": _ratios(samples, level, a, b) for a, b in PAIRS}
    return out


def _fields(features, lam, betas, cloner, true_betas):
    """Each method's policy-field error per task against the true tasks: method → (M,)."""
    grid = state_grid(features, FIELD_GRID)
    reference = descent_field(features, true_betas, grid, lam)
    fields = {m: descent_field(features, b, grid, lam) for m, b in betas.items()}
    fields["behavior_cloning"] = cloner.field(grid)
    return {m: field_error(reference, fields[m]) for m in METHODS}


def _stand_still(p: Protocol, samples: Samples, level, n_test):
    """The reference row: trajectories that stay at their start; field error 1 per task."""
    def still(positions):
        return np.broadcast_to(positions[:, :1], positions.shape)
    return {"same_start": samples.errors(level, "4.2", STAND_STILL, "same_start",
                                         reference=p.demo.positions,
                                         reproduction=still(p.demo.positions)),
            "new_start": samples.errors(level, "4.2", STAND_STILL, "new_start",
                                        reference=p.ref_new.positions,
                                        reproduction=still(p.ref_new.positions)),
            "policy_field": samples.field_errors(level, STAND_STILL, np.ones(n_test))}


def _ratios(samples: Samples, level, numerator, denominator):
    """Paired ratios of two rows' mean errors: new-start rel L2 and policy-field error."""
    def errors(method, start, metric):
        return samples.arrays[error_key(level, "4.2", method, start, metric=metric)]
    return {"new_start_rel_l2": paired_ratio(errors(numerator, "new_start", "rel_l2"),
                                             errors(denominator, "new_start", "rel_l2")),
            "policy_field": paired_ratio(errors(numerator, "policy_field", "field_error"),
                                         errors(denominator, "policy_field", "field_error"))}


def evaluate_messages(config: Config) -> int:
    """How many progress messages ``evaluate`` sends."""
    return 1 + 2 * len(config.noise_levels)


class Evaluation:
    """The imitation protocols of 4.1 and 4.2 on the body, one noise level at a time, so a
    level can be evaluated while the next are still fitted (``pipeline.fit_and_evaluate``).

    ``add`` takes each level's fitted models (a dict of ``fit_models``) in the order of
    ``config.noise_levels``; ``result`` then gives what ``evaluate`` returns, the same bits
    however the levels' evaluations fell between other work. The demonstrator's reference
    trajectories (``protocol``) are run at the first ``add``.
    """

    def __init__(self, train: DemoDataset, body, config: Config, progress=None):
        self.train, self.body, self.config = train, body, config
        self.say = progress or (lambda message: None)
        self.levels, self.samples = [], Samples()
        self.protocol = self.shown = self.shown_train = None
        self._arrays = None

    def add(self, models):
        """Evaluate the next noise level with its fitted ``models``."""
        config, level = self.config, len(self.levels)
        if level == len(config.noise_levels):
            raise ValueError(f"models: every one of the {level} noise levels is evaluated "
                             f"already; expected no more")
        if self.protocol is None:
            self.say("demonstrator: reference trajectories and the 4.2 demonstrations")
            self.protocol = p = protocol(self.train, config, self.body)
            self.shown = example_tasks(p.demo.positions)    # 4.2's, by their demonstration
            self.shown_train = example_tasks(p.ref_train.positions)
        noise, default = config.noise_levels[level], level == 0
        self.say(f"noise {noise:g}: experiment 4.1")
        exp41 = experiment_4_1(self.train, models, self.protocol, self.body, self.samples,
                               level, self.shown_train if default else None)
        self.say(f"noise {noise:g}: experiment 4.2")
        exp42 = experiment_4_2(self.train, models, self.protocol, self.body, self.samples,
                               config, level, noise, self.shown if default else None)
        self.levels.append({"noise": noise, "experiment_4_1": exp41,
                            "experiment_4_2": exp42})

    def result(self):
        """(levels, samples), as ``evaluate`` returns them, once every level is added."""
        n_levels = len(self.config.noise_levels)
        if len(self.levels) != n_levels:
            raise ValueError(f"models: expected {n_levels} noise levels evaluated, "
                             f"got {len(self.levels)}")
        if self._arrays is None:
            p, shown, shown_train = self.protocol, self.shown, self.shown_train
            n_test, n_new = self.config.n_test, self.config.n_new_starts
            for path, value in (
                    (("tasks",), shown), (("coefficients",), p.test_coefficients[shown]),
                    (("beta",), p.test_betas[shown]),
                    (("demonstrator", "same_start"), p.demo.positions[shown]),
                    (("demonstrator", "new_start"), p.ref_new.positions.reshape(
                        n_test, n_new, *p.ref_new.positions.shape[1:])[shown]),
                    (("4.1", "tasks"), shown_train),
                    (("4.1", "coefficients"), self.train.coefficients[shown_train]),
                    (("4.1", "demonstrator"), p.ref_train.positions[shown_train])):
                self.samples.example(*path, value=value)
            self._arrays = self.samples.arrays
        return self.levels, self._arrays


def evaluate(train: DemoDataset, fitted, body, config: Config, progress=None):
    """Run the imitation protocols of 4.1 and 4.2 on the body, at every noise level.

    Parameters
    ----------
    train : DemoDataset
    fitted : list of dict, from ``fit_models``
    body : eval.body.Body
        Runs the demonstrator and the imitators on the MuJoCo body.
    config : Config
    progress : callable(str) or None

    Returns
    -------
    levels : list of dict
        One per noise level: ``{"noise", "experiment_4_1", "experiment_4_2"}``.
    samples : dict of str → ndarray
        Every per-trajectory error (``samples.error_key``) and, at the default level, the
        trajectories of ``N_EXAMPLES`` tasks chosen by ``example_tasks``
        (``samples.example_key``), for the figures and videos.
    """
    if len(fitted) != len(config.noise_levels):
        raise ValueError(f"fitted: expected {len(config.noise_levels)} noise levels, "
                         f"got {len(fitted)}")
    evaluation = Evaluation(train, body, config, progress)
    for models in fitted:
        evaluation.add(models)
    return evaluation.result()
