"""The configuration of a reproduction: every size, noise level and ridge; kept in results.json."""

from __future__ import annotations

import dataclasses

__all__ = ["Config", "LEAST_SQUARES", "QUICK", "config_dict"]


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
    """The policy gain λ of eq. 1."""
    noise_levels: tuple = (0.0, 0.0005, 0.002)
    """Observation noise standard deviations, in state units; the first is the default."""
    coef_ridge: float = 1e-8
    """Ridge relative to ΦᵀΦ's mean diagonal, on the coefficients ‖a‖² in the A-steps and on
    the task ‖D a‖² in the inference (``ifc.infer_with_prior``): it keeps a demonstration
    that spent most of its time against a wall determinate."""
    validation_fraction: float = 0.25
    """Training demonstrations held out to choose every method's hyperparameters (the others
    are validated on them, ``paper.tuning``); the learners are then refitted on all."""
    n_init: int = 4
    """Initializations of each of the full learner's validation fits with the roughness
    prior (the "flat" subspace, then random); its validation fits without the prior and its
    fit on all the training demonstrations run ``paper.FINAL_STARTS`` times as many."""
    seed: int = 0
    position_noise: tuple = (0.0, 10.0, 100.0)
    """The noise models every cost method chooses from on validation, as the ratio r of
    ``ifc.demo_stats``'s generalized least squares for differenced position noise; 0 is
    ordinary least squares, and (0.0,) alone the protocol before issue 10 made these the
    default (``--position-noise``)."""
    sparse: bool = False
    """Whether the full learner also tries its sparse model on validation (``--sparse``;
    ``paper.sparse_fit``). Off by default: over 10 seeds it lowers every level's mean error
    but fattens its tails, and more of issue 10's targets miss (README, *Results*)."""


LEAST_SQUARES = (0.0,)
"""``position_noise`` with least squares alone: the protocol of every results.json, models.npz
and sweep folder written before the option existed, which therefore store no such key."""


QUICK = {"n_train": 40, "n_test": 12, "n_steps": 60, "n_new_starts": 2, "n_init": 1}
"""The reduced run of ``--quick``: under a minute, for the tests."""


def config_dict(config: Config) -> dict:
    """The configuration as results.json and models.npz store it (tuples as lists). ``sparse``
    is stored only when on, so a default run writes what it wrote before the option."""
    d = dataclasses.asdict(config)
    d["noise_levels"] = list(d["noise_levels"])
    d["position_noise"] = list(d["position_noise"])
    if not d["sparse"]:
        del d["sparse"]
    return d
