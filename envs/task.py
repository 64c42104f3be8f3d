"""The cost task the slider envs carry (section 3.1): f(q) = φ(q)ᵀ β, reward −(f + α‖v‖²).

The env is the body; its task is an object it composes: ``CostTask`` for one mass
(``SliderEnv``), ``CostTaskBatch`` for N (``SliderVectorEnv``). Each holds the features φ,
the velocity weight α and the current β (or none, and then the reward is 0), reads the
task part of the reset options, draws the default task (a mixture of the six primitives of
``ifc.primitives``) when the options set none, and computes the reward and its ``info`` terms.
"""

from __future__ import annotations

import math

import numpy as np

from ifc_bench.ifc import RBFFeatures, mix
from ifc_bench.ifc.primitives import default_dictionary, sample_mixtures

from .model import JOINTS

__all__ = ["DRAW_TASK", "TASK_KEYS", "CostTask", "CostTaskBatch", "cost_image",
           "task_from_options"]

DRAW_TASK = object()
"""Returned as the task when the options do not set one: the env draws its default task."""

TASK_KEYS = ("beta", "dictionary", "coefficients")
"""The reset options that set a task."""


class _Task:
    """What both tasks share: the features φ and the velocity weight α, validated."""

    def __init__(self, features=None, alpha=1.0):
        """Check α >= 0 (finite) and features over the slider's states; None: RBFFeatures()."""
        alpha = float(alpha)
        if not math.isfinite(alpha) or alpha < 0:
            raise ValueError(f"alpha: expected a finite value >= 0, got {alpha}")
        features = RBFFeatures() if features is None else features
        if getattr(features, "n_states", None) != len(JOINTS):
            raise ValueError(f"features: expected ifc features over {len(JOINTS)} states "
                             f"(e.g. ifc.RBFFeatures()), got {features!r}")
        self.features = features
        self.alpha = alpha
        self._dictionary = None

    @property
    def dictionary(self) -> np.ndarray:
        """D (F, K = 6), the primitives the default tasks mix (``ifc.default_dictionary``), a copy."""
        if self._dictionary is None:
            if getattr(self.features, "centers", None) is None:
                raise ValueError(f"features: the default task samples the primitives at the "
                                 f"features' centers, and {self.features!r} has none; pass "
                                 f"reset(options={{'beta': ...}})")
            self._dictionary = default_dictionary(self.features)
        return self._dictionary.copy()

    def draw_coefficients(self, rng, n=None) -> np.ndarray:
        """Coefficients a of default tasks, 2 or 3 primitives each (``sample_mixtures``):
        (K,), or (n, K) for n tasks."""
        k = self.dictionary.shape[1]
        coefficients = sample_mixtures(rng, 1 if n is None else n, k)
        return coefficients[0] if n is None else coefficients


class CostTask(_Task):
    """One mass's task: β (F,) or none; reward −(f(q_{t+1}) + α ‖(q_{t+1} − q_t) / dt‖²)."""

    def __init__(self, features=None, alpha=1.0):
        """Validate (see ``_Task``); no task is set yet."""
        super().__init__(features, alpha)
        self._beta = self._coefficients = None

    @property
    def active(self) -> bool:
        """Whether a β is set (without one the reward is 0)."""
        return self._beta is not None

    @property
    def beta(self):
        """The current β, shape (F,), a copy; None without a task."""
        return None if self._beta is None else self._beta.copy()

    def set(self, beta, coefficients=None) -> None:
        """Make β (F,) the task, or None for none; coefficients (K,) if β is a mixture D a."""
        self._beta = None if beta is None else np.array(beta, dtype=np.float64)
        self._coefficients = (None if coefficients is None
                              else np.array(coefficients, dtype=np.float64))

    def draw(self, rng) -> None:
        """Make a default task, β = D a with a drawn from ``rng``, the task."""
        coefficients = self.draw_coefficients(rng)
        self.set(mix(self._dictionary, coefficients), coefficients)

    def cost(self, q) -> np.ndarray:
        """f(q) = φ(q)ᵀβ: (..., 2) -> (...); ValueError without a task."""
        if self._beta is None:
            raise ValueError("cost: no task set; pass options={'beta': ...} to reset()")
        return self.features.phi(q) @ self._beta

    def start_info(self, q) -> dict:
        """The info of a reset at q: with a task, "beta" (F,), "reward_cost" = −f(q) and, for a
        mixture, "coefficients" (K,) (fresh copies); {} without one."""
        if self._beta is None:
            return {}
        info = {"beta": self._beta.copy(), "reward_cost": -float(self.cost(q))}
        if self._coefficients is not None:
            info["coefficients"] = self._coefficients.copy()
        return info

    def reward(self, q, before, after, dt) -> tuple[float, dict]:
        """(reward, info terms) of the step to q (2,) from ``before`` to ``after``, floats (x, y).

        The terms are ``reward_cost`` = −f(q) and ``reward_velocity`` = −α‖v‖², v being the
        velocity realised over the step (m/s). Needs a task (``active``).
        """
        (px, py), (qx, qy) = before, after
        vx, vy = (qx - px) / dt, (qy - py) / dt
        reward_cost = -float(self.features.phi(q) @ self._beta)
        reward_velocity = -self.alpha * (vx * vx + vy * vy)
        terms = {"reward_cost": reward_cost, "reward_velocity": reward_velocity}
        return reward_cost + reward_velocity, terms

    def image(self, low, high, width: int, height: int):
        """The cost on the box [low, high] as an image (height, width) (``cost_image``); None
        without a task."""
        if self._beta is None:
            return None
        return cost_image(self.features, self._beta, low, high, width, height)


class CostTaskBatch(_Task):
    """N masses' tasks: β_i (N, F), for the rows that have one; rewards as ``CostTask``'s."""

    def __init__(self, n: int, features=None, alpha=1.0):
        """Validate (see ``_Task``); no sub-env has a task yet."""
        super().__init__(features, alpha)
        self._betas = np.zeros((n, self.features.n_features))
        self._has_task = np.zeros(n, dtype=bool)

    @property
    def betas(self) -> np.ndarray:
        """Each mass's β, (N, F) (a copy; rows without a task are zero)."""
        return self._betas.copy()

    @property
    def has_task(self) -> np.ndarray:
        """Which masses have a task, bool (N,) (a copy)."""
        return self._has_task.copy()

    def set(self, which, betas) -> None:
        """Give the masses selected by ``which`` (bool (N,)) the rows of betas (N, F), or none."""
        self._betas[which] = 0.0 if betas is None else betas[which]
        self._has_task[which] = betas is not None

    def draw(self, which, rng) -> np.ndarray:
        """Give the masses selected by ``which`` default tasks drawn from ``rng``, in row order;
        returns their coefficients, (N, K) (zero in the other rows)."""
        coefficients = np.zeros((len(which), self.dictionary.shape[1]))
        coefficients[which] = self.draw_coefficients(rng, int(which.sum()))
        self._betas[which] = mix(self._dictionary, coefficients[which])
        self._has_task[which] = True
        return coefficients

    def task_info(self, which, coefficients=None) -> dict:
        """The vector info of new tasks for ``which``: "beta" (N, F) and, if given, the
        mixtures' "coefficients" (N, K), each with its ``_key`` mask."""
        with_task = which & self._has_task
        if not with_task.any():
            return {}
        info = {"beta": np.where(with_task[:, None], self._betas, 0.0), "_beta": with_task}
        if coefficients is not None:
            info.update(coefficients=np.where(with_task[:, None], coefficients, 0.0),
                        _coefficients=with_task.copy())
        return info

    def start_info(self, which, q, coefficients=None) -> dict:
        """The vector info of a reset of ``which`` at q (N, 2): ``task_info`` and −f(q) where
        there is a task."""
        info = self.task_info(which, coefficients)
        if info:
            with_task = info["_beta"]
            cost = np.einsum("nf,nf->n", self.features.phi(q), self._betas)
            info.update(reward_cost=np.where(with_task, -cost, 0.0), _reward_cost=with_task.copy())
        return info

    def rewards(self, stepped, before, after, dt) -> tuple[np.ndarray, dict]:
        """(rewards (N,), info terms with their ``_key`` masks) of the masses that stepped.

        Rows that did not step, or have no task, get reward 0 and no terms.
        """
        tasked = stepped & self._has_task
        if not tasked.any():
            return np.zeros(len(tasked)), {}
        velocity = (after - before) / dt
        costs = np.where(tasked, np.einsum("nf,nf->n", self.features.phi(after),
                                           self._betas), 0.0)
        velocity_costs = np.where(tasked, self.alpha * np.einsum("ns,ns->n", velocity,
                                                                 velocity), 0.0)
        rewards = np.where(tasked, -(costs + velocity_costs), 0.0)
        terms = {"reward_cost": -costs, "_reward_cost": tasked.copy(),
                 "reward_velocity": -velocity_costs, "_reward_velocity": tasked.copy()}
        return rewards, terms


def cost_image(features, beta, low, high, width: int, height: int) -> np.ndarray:
    """f(q) = φ(q)ᵀβ at the pixel centres of an image of the box: (height, width), top row 1st."""
    low = np.asarray(low, dtype=float)
    high = np.asarray(high, dtype=float)
    xs = low[0] + (np.arange(width) + 0.5) / width * (high[0] - low[0])
    ys = high[1] - (np.arange(height) + 0.5) / height * (high[1] - low[1])
    qx, qy = np.meshgrid(xs, ys, indexing="xy")
    return features.phi(np.stack([qx, qy], axis=-1)) @ np.asarray(beta, dtype=float)


def task_from_options(options, features, n=None):
    """The task reset options give: (β, coefficients) or DRAW_TASK when they set none.

    β is (F,) or (N, F), or None for no task; coefficients is None, or (K,) or (N, K) when
    the options give a dictionary D (F, K) and coefficients a, and β = D a (section 3.3).
    n is None for one mass, else N; see ``envs.options.parse_reset_options``.
    """
    given = [k for k in TASK_KEYS if k in options]
    if not given:
        return DRAW_TASK
    if "beta" in given:
        if len(given) > 1:
            raise ValueError(f"options: give either 'beta' or 'dictionary' with "
                             f"'coefficients', not {given}")
        beta = options["beta"]
        if beta is None:
            return None, None
        return _finite_array(beta, "options['beta']", features.n_features, n, "F"), None
    if len(given) != 2:
        missing = sorted(set(TASK_KEYS[1:]) - set(given))
        raise ValueError(f"options: 'dictionary' and 'coefficients' go together; "
                         f"missing {missing}")
    dictionary = np.asarray(options["dictionary"], dtype=np.float64)
    if dictionary.ndim != 2 or dictionary.shape[0] != features.n_features:
        raise ValueError(f"options['dictionary']: expected shape ({features.n_features}, K), "
                         f"got {dictionary.shape}")
    coefficients = _finite_array(options["coefficients"], "options['coefficients']",
                                 dictionary.shape[1], n, "K")
    if not np.all(np.isfinite(dictionary)):
        raise ValueError("options['dictionary']: expected finite values")
    return mix(dictionary, coefficients), coefficients


def _finite_array(value, name, width, n, letter):
    """value as finite (width,) — or for N masses (N, width), broadcast — else ValueError."""
    try:
        array = np.array(value, dtype=np.float64)
    except (TypeError, ValueError) as err:
        raise ValueError(f"{name}: expected numbers, got {value!r}") from err
    shapes = [(width,)] if n is None else [(width,), (n, width)]
    if array.shape not in shapes:
        expected = " or ".join(str(s) for s in shapes)
        raise ValueError(f"{name}: expected shape {expected} ({letter} = {width}), "
                         f"got {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name}: expected finite values, got non-finite entries")
    return array if n is None else np.broadcast_to(array, (n, width)).copy()
