"""The evaluation protocol of 4.1 and 4.2: tasks, starts and the demonstrator's trajectories."""

from __future__ import annotations

import dataclasses

import numpy as np

from ifc_bench.ifc import mix

from .. import streams
from ..config import Config
from ..dataset import DemoDataset
from ..primitives import sample_mixtures

__all__ = ["PAPER", "METHODS", "STAND_STILL", "PAIRS", "FIELD_GRID", "N_EXAMPLES", "Protocol",
           "protocol", "example_tasks"]

PAPER = {"experiment_4_1": {"train": {"rel_l2_mean": 0.001127}, "test": {"rel_l2_mean": 0.002675}}}
"""The paper's numbers (section 4.1); it reports none for 4.2."""

METHODS = ("flat", "flat_roughness", "from_coefficients", "full", "oracle", "behavior_cloning")
"""The imitators of 4.2, in table order; ``oracle`` infers on the demonstrator's own
dictionary, with the same inference as the full learner (what "good" means)."""

STAND_STILL = "stand_still"
"""4.2's reference row: the imitator that never moves (rel L2 from its start, field error 1)."""

PAIRS = (("full", "flat"), ("full", "flat_roughness"), ("full", "from_coefficients"),
         ("full", "oracle"), ("full", "behavior_cloning"),
         *((method, STAND_STILL) for method in METHODS))
"""The paired ratios 4.2 reports at each level (numerator, denominator)."""

FIELD_GRID = 41
"""Points per axis of the grid the policy-field error is measured on (``ifc.fields``)."""

N_EXAMPLES = 4
"""Tasks whose trajectories are kept for the figures and videos."""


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
    """The demonstrator from train_eval_starts (an ``envs.Rollout`` of N)."""
    ref_test: object
    """The demonstrator from test_eval_starts."""
    demo: object
    """4.2's one demonstration per task, from demo_starts."""
    ref_new: object
    """The demonstrator from new_starts."""


def protocol(train: DemoDataset, config: Config, body) -> Protocol:
    """Draw the evaluation tasks and starts (stream ``PROTOCOL``) and run the demonstrator."""
    dictionary = train.dictionary
    n_test, n_new = config.n_test, config.n_new_starts
    rng = streams.generator(config.seed, streams.PROTOCOL)
    test_coefficients = sample_mixtures(rng, n_test, dictionary.shape[1])
    # start points uniform in the task box; the body's start states put them there
    train_eval_starts = body.starts(rng.uniform(0, 1, (len(train), 2)))
    test_eval_starts = body.starts(rng.uniform(0, 1, (n_test, 2)))
    demo_starts = body.starts(rng.uniform(0, 1, (n_test, 2)))
    new_starts = body.starts(rng.uniform(0, 1, (n_test, n_new, 2)).reshape(-1, 2))
    test_betas = mix(dictionary, test_coefficients)
    return Protocol(
        test_coefficients, test_betas, train_eval_starts, test_eval_starts, demo_starts,
        new_starts, body.run_betas(mix(dictionary, train.coefficients), train_eval_starts),
        body.run_betas(test_betas, test_eval_starts), body.run_betas(test_betas, demo_starts),
        body.run_betas(np.repeat(test_betas, n_new, axis=0), new_starts))


def example_tasks(positions, n=N_EXAMPLES):
    """The n trajectories that travel farthest (a picture of a mass resting on a wall shows
    nothing), in index order: int array of shape (min(n, N),)."""
    length = np.linalg.norm(np.diff(positions, axis=1), axis=-1).sum(axis=1)
    return np.sort(np.argsort(-length, kind="stable")[:n])
