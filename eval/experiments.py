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

import dataclasses

import numpy as np

from ifc import (DemoStats, DictionaryFromCoefficients, DictionaryLearner, demo_stats,
                 displacement_l2, flat_betas, infer_coefficients, match_atoms, mix,
                 principal_angles, relative_l2, Trajectory)
from ifc.cloning import BehaviorCloning

from .dataset import DemoDataset
from .primitives import sample_mixtures
from .stats import summarize

__all__ = ["Config", "PAPER", "METHODS", "observe", "fit_models", "evaluate"]

PAPER = {"experiment_4_1": {"train": {"rel_l2_mean": 0.001127}, "test": {"rel_l2_mean": 0.002675}}}
"""The paper's numbers (section 4.1); it reports none for 4.2."""

METHODS = ("flat", "from_coefficients", "full", "behavior_cloning")


@dataclasses.dataclass(frozen=True)
class Config:
    """Everything that defines a reproduction; stored in results.json."""

    n_train: int = 200
    """Training demonstrations (the paper's 200)."""
    n_test: int = 100
    """Unobserved mixtures for 4.1's test set and for 4.2."""
    n_steps: int = 100
    """Control steps T per trajectory."""
    n_new_starts: int = 5
    """Random starts per 4.2 task, besides the demonstrator's."""
    n_components: int = 6
    """K, the learners' number of primitives (the demonstrator's is 6)."""
    lam: float = 1.0
    """The policy gain λ of equation 1."""
    noise_levels: tuple = (0.0, 0.0005, 0.002)
    """Observation noise standard deviations, in state units; the first is the default."""
    flat_ridge: float = 1e-6
    """Ridge on ΦᵀΦ for the flat imitator and behavior cloning, relative to its mean diagonal."""
    coef_ridge: float = 1e-8
    """Ridge on the coefficients (A-steps and inference), relative to ΦᵀΦ's mean diagonal:
    it keeps a demonstration that spent most of its time against a wall determinate."""
    n_init: int = 4
    """Initializations of the full learner (the "flat" subspace, then random)."""
    seed: int = 0


def observe(positions, noise, rng):
    """Positions as a learner sees them: plus N(0, noise²) per coordinate, (N, T + 1, S)."""
    if noise == 0:
        return positions
    return positions + rng.normal(0.0, noise, positions.shape)


def _relative_ridge(stats: DemoStats, rel):
    """An absolute ridge of ``rel`` times the mean diagonal of the Gram matrices."""
    return rel * float(np.trace(stats.gram, axis1=1, axis2=2).mean()) / stats.n_features


N_EXAMPLES = 4
"""Tasks whose trajectories are kept for the figures and videos."""


def example_tasks(positions, n=N_EXAMPLES):
    """The n trajectories that travel farthest (a picture of a mass resting on a wall shows
    nothing), in index order: int array of shape (min(n, N),)."""
    length = np.linalg.norm(np.diff(positions, axis=1), axis=-1).sum(axis=1)
    return np.sort(np.argsort(-length, kind="stable")[:n])


class _Samples:
    """Per-trajectory errors, kept beside their summaries for the figures."""

    def __init__(self):
        self.arrays = {}

    def errors(self, key, reference, reproduction):
        """Summaries of both metrics; the raw errors are stored under ``key``."""
        rel = relative_l2(reference, reproduction)
        disp = displacement_l2(reference, reproduction)
        self.arrays[f"{key}/rel_l2"] = rel
        self.arrays[f"{key}/disp_l2"] = disp
        return {**summarize(rel, "rel_l2"), **summarize(disp, "disp_l2")}


def _dictionary_report(true, learned):
    order, cosine, scale = match_atoms(true, learned)
    return {"matched_order": order.tolist(), "cosine": cosine.tolist(),
            "scale": scale.tolist(),
            "principal_angles_deg": np.degrees(principal_angles(true, learned)).tolist()}


def response_of(dataset: DemoDataset):
    """The body's velocity-response taps recorded with the dataset (eq. 2 with actuator lag)."""
    return tuple(dataset.meta.get("velocity_response", (1.0,)))


def _train_stats(train: DemoDataset, noise, level_index, seed, response):
    """Sufficient statistics of the training set as observed at one noise level."""
    rng = np.random.default_rng([seed, 2, level_index])
    return demo_stats(None, train.make_features(), train.lam, mask=train.mask, dt=train.dt,
                      positions=observe(train.positions, noise, rng), response=response)


def fit_models(train: DemoDataset, config: Config, progress=None):
    """Fit the 4.1 and the full learner at every noise level.

    Returns a list, one dict per noise level, with ``from_coefficients`` and ``full``
    dictionaries (F, K), the full learner's ``loss``, ``relative_loss`` and ``n_iter``, and
    ``from_coefficients_first_order``: the 4.1 dictionary fitted with the paper's
    first-order model (no actuator response), for comparison.
    """
    say = progress or (lambda message: None)
    features = train.make_features()
    fitted = []
    for level_index, noise in enumerate(config.noise_levels):
        stats = _train_stats(train, noise, level_index, config.seed, response_of(train))
        say(f"noise {noise:g}: dictionary from coefficients (4.1)")
        from_coef = DictionaryFromCoefficients(features, lam=train.lam).fit(
            stats, train.coefficients)
        first_order = DictionaryFromCoefficients(features, lam=train.lam).fit(
            _train_stats(train, noise, level_index, config.seed, (1.0,)), train.coefficients)
        say(f"noise {noise:g}: full dictionary learner (4.2)")
        full = DictionaryLearner(features, config.n_components, lam=train.lam,
                                 ridge=_relative_ridge(stats, config.coef_ridge),
                                 n_init=config.n_init, random_state=config.seed).fit(stats)
        fitted.append({"from_coefficients": from_coef.components_, "full": full.components_,
                       "from_coefficients_first_order": first_order.components_,
                       "loss": full.loss_, "relative_loss": full.loss_ / float(stats.yy.sum()),
                       "n_iter": full.n_iter_})
    return fitted


@dataclasses.dataclass(frozen=True)
class Protocol:
    """The evaluation tasks, starts and demonstrator trajectories, the same for every method."""

    test_coefficients: np.ndarray
    """Unobserved mixtures, (M, K)."""
    test_betas: np.ndarray
    """Their β = D a, (M, F)."""
    train_eval_starts: np.ndarray
    """4.1: a random start per training task, (N, 2)."""
    test_eval_starts: np.ndarray
    """4.1: a random start per unobserved task, (M, 2)."""
    demo_starts: np.ndarray
    """4.2: the demonstrator's start per task, (M, 2)."""
    new_starts: np.ndarray
    """4.2: new starts, n_new_starts per task, task-major, (M·n_new, 2)."""
    ref_train: object
    """The demonstrator from train_eval_starts (a BatchRollout)."""
    ref_test: object
    """The demonstrator from test_eval_starts."""
    demo: object
    """4.2's one demonstration per task, from demo_starts."""
    ref_new: object
    """The demonstrator from new_starts."""


def protocol(train: DemoDataset, config: Config, body) -> Protocol:
    """Draw the evaluation tasks and starts (seeded by config.seed) and run the demonstrator."""
    dictionary = train.dictionary
    n_test, n_new = config.n_test, config.n_new_starts
    rng = np.random.default_rng([config.seed, 1])
    test_coefficients = sample_mixtures(rng, n_test, dictionary.shape[1])
    train_eval_starts = rng.uniform(0, 1, (len(train), 2))
    test_eval_starts = rng.uniform(0, 1, (n_test, 2))
    demo_starts = rng.uniform(0, 1, (n_test, 2))
    new_starts = rng.uniform(0, 1, (n_test, n_new, 2)).reshape(-1, 2)
    test_betas = mix(dictionary, test_coefficients)
    return Protocol(
        test_coefficients, test_betas, train_eval_starts, test_eval_starts, demo_starts,
        new_starts, body.run_betas(mix(dictionary, train.coefficients), train_eval_starts),
        body.run_betas(test_betas, test_eval_starts), body.run_betas(test_betas, demo_starts),
        body.run_betas(np.repeat(test_betas, n_new, axis=0), new_starts))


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
        Every per-trajectory error (``level{i}/{experiment}/{method}/{start}/{metric}``) and,
        at the default level, the trajectories of ``N_EXAMPLES`` tasks chosen by
        ``example_tasks`` (``examples/...``), for the figures and videos.
    """
    say = progress or (lambda message: None)
    if len(fitted) != len(config.noise_levels):
        raise ValueError(f"fitted: expected {len(config.noise_levels)} noise levels, "
                         f"got {len(fitted)}")
    features = train.make_features()
    dictionary = train.dictionary
    n_test, n_new = config.n_test, config.n_new_starts
    say("demonstrator: reference trajectories and the 4.2 demonstrations")
    p = protocol(train, config, body)
    test_coefficients, test_betas = p.test_coefficients, p.test_betas
    train_eval_starts, test_eval_starts = p.train_eval_starts, p.test_eval_starts
    demo_starts, new_starts, demo, ref_new = p.demo_starts, p.new_starts, p.demo, p.ref_new
    ref_train, ref_test = p.ref_train, p.ref_test

    shown = example_tasks(demo.positions)           # 4.2's examples, by their demonstration
    shown_train = example_tasks(ref_train.positions)
    levels, samples = [], _Samples()
    for level_index, (noise, models) in enumerate(zip(config.noise_levels, fitted)):
        say(f"noise {noise:g}: experiment 4.1")
        d_coef, d_full = models["from_coefficients"], models["full"]
        rep_train = body.run_betas(mix(d_coef, train.coefficients), train_eval_starts)
        rep_test = body.run_betas(mix(d_coef, test_coefficients), test_eval_starts)
        key = f"level{level_index}/4.1"
        exp41 = {"train": samples.errors(f"{key}/train", ref_train.positions,
                                         rep_train.positions),
                 "test": samples.errors(f"{key}/test", ref_test.positions, rep_test.positions),
                 "dictionary": _dictionary_report(dictionary, d_coef)}
        d_first = models["from_coefficients_first_order"]
        exp41["first_order_model"] = {
            split: samples.errors(f"{key}/first_order/{split}", ref.positions,
                                  body.run_betas(mix(d_first, coef), starts).positions)
            for split, ref, coef, starts in (
                ("train", ref_train, train.coefficients, train_eval_starts),
                ("test", ref_test, test_coefficients, test_eval_starts))}
        if level_index == 0:
            samples.arrays["examples/4.1/imitator"] = rep_train.positions[shown_train]

        say(f"noise {noise:g}: experiment 4.2")
        demo_seen = observe(demo.positions, noise, np.random.default_rng([config.seed, 3,
                                                                          level_index]))
        stats = demo_stats(None, features, train.lam, positions=demo_seen, mask=demo.mask,
                           dt=demo.dt, response=response_of(train))
        coef_ridge = _relative_ridge(stats, config.coef_ridge)
        betas = {
            "flat": flat_betas(stats, _relative_ridge(stats, config.flat_ridge)),
            "from_coefficients": mix(d_coef, infer_coefficients(stats, d_coef, coef_ridge)),
            "full": mix(d_full, infer_coefficients(stats, d_full, coef_ridge)),
        }
        cloner = BehaviorCloning(features, ridge=config.flat_ridge).fit(
            [Trajectory(demo_seen[i], demo.commands[i], demo.mask[i], demo.dt)
             for i in range(n_test)])
        exp42 = {}
        for method in METHODS:
            if method == "behavior_cloning":
                same = body.run_policy(cloner.policy(), demo_starts)
                new = body.run_policy(cloner.policy(np.repeat(np.arange(n_test), n_new)),
                                      new_starts)
            else:
                same = body.run_betas(betas[method], demo_starts)
                new = body.run_betas(np.repeat(betas[method], n_new, axis=0), new_starts)
            key = f"level{level_index}/4.2/{method}"
            exp42[method] = {
                "same_start": samples.errors(f"{key}/same_start", demo.positions, same.positions),
                "new_start": samples.errors(f"{key}/new_start", ref_new.positions, new.positions)}
            if level_index == 0:
                samples.arrays[f"examples/{method}/same_start"] = same.positions[shown]
                samples.arrays[f"examples/{method}/new_start"] = new.positions.reshape(
                    n_test, n_new, *new.positions.shape[1:])[shown]
                if method != "behavior_cloning":
                    samples.arrays[f"examples/{method}/beta"] = betas[method][shown]
        exp42["full"]["fit"] = {
            "loss": models["loss"], "relative_loss": models["relative_loss"],
            "n_iter": models["n_iter"],
            "dictionary": _dictionary_report(dictionary, d_full)}
        levels.append({"noise": noise, "experiment_4_1": exp41, "experiment_4_2": exp42})
    samples.arrays.update({
        "examples/tasks": shown, "examples/coefficients": test_coefficients[shown],
        "examples/beta": test_betas[shown], "examples/demonstrator/same_start": demo.positions[shown],
        "examples/demonstrator/new_start": ref_new.positions.reshape(
            n_test, n_new, *ref_new.positions.shape[1:])[shown],
        "examples/4.1/tasks": shown_train, "examples/4.1/coefficients": train.coefficients[shown_train],
        "examples/4.1/demonstrator": ref_train.positions[shown_train],
    })
    return levels, samples.arrays
