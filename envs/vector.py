"""``SliderVectorEnv``: N sliders as one gymnasium VectorEnv over a single multi-mass MjModel.

Registered as the ``vector_entry_point`` of ``ifc/Slider-v0``::

    envs = gymnasium.make_vec("ifc/Slider-v0", num_envs=8, vectorization_mode="vector_entry_point")

Each sub-env behaves as a ``SliderEnv`` wrapped in ``TimeLimit``; one ``mj_step`` advances all
of them. Autoreset follows gymnasium's default, next-step mode: the step after a sub-env
truncates resets it (its action is ignored, reward 0, ``terminated = truncated = False``),
to a random start with a newly drawn default task, as a ``SliderEnv`` reset without options.
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces
from gymnasium.utils import EzPickle
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .checks import check_count
from .errors import UnsupportedRenderModeError
from .bodies import SLIDER
from .multi import MultiSlider
from .observation import observation_space, observe
from .options import parse_reset_options
from .task import DRAW_TASK, CostTaskBatch

__all__ = ["SliderVectorEnv"]


class SliderVectorEnv(VectorEnv, EzPickle):
    """N independent sliders stepped together (see ``SliderEnv`` for one sub-env's documentation).

    Parameters
    ----------
    num_envs : int
        N, the number of sub-envs (masses).
    max_episode_steps : int
        Steps after which a sub-env is truncated (``make_vec`` passes the registered 100).
    xml_file, frame_skip, features, alpha :
        As for ``SliderEnv``.
    render_mode : None
        Rendering is not offered here; use ``envs.render_overlay`` on recorded positions.

    Notes
    -----
    ``reset(options=...)`` takes ``qpos`` (N, 2), ``beta`` (N, F) or (F,), or ``dictionary``
    (F, K) with ``coefficients`` (N, K) or (K,), and gymnasium's ``reset_mask`` (bool (N,)) to
    reset only some sub-envs. Observations are (N, 4), row i being sub-env i's [x, y, ẋ, ẏ]
    (``SliderEnv``'s Observation Space). Sub-envs reset without a task option get a default
    task each, a mixture of the primitives of ``ifc.primitives`` (``SliderEnv``'s Starting
    State).
    ``reset(seed=s)`` seeds the one generator that draws all random starts, then all
    default tasks. ``info`` holds, per key, an (N, ...) array and a bool (N,) mask ``_key``
    saying which sub-envs have the entry: ``limit_active`` (N, 2), ``action_clipped``
    (N, 2), and, for sub-envs with a task, ``reward_cost`` and ``reward_velocity`` (N,).
    The info of a reset, and of a step that autoresets some sub-envs, also gives their new
    tasks: ``beta`` (N, F) and, for mixtures, ``coefficients`` (N, K).
    """

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}
    _body = SLIDER  # which body (envs.bodies); ArmVectorEnv sets the arm

    def __init__(self, num_envs=1, max_episode_steps=100, xml_file=None, frame_skip=10,
                 features=None, alpha=1.0, render_mode=None):
        """Build the N-mass model and the batched spaces (see the class docstring)."""
        # pickle and deepcopy rebuild the env from these arguments (MjData cannot be pickled)
        EzPickle.__init__(self, num_envs=num_envs, max_episode_steps=max_episode_steps,
                          xml_file=xml_file, frame_skip=frame_skip, features=features,
                          alpha=alpha, render_mode=render_mode)
        if render_mode is not None:
            raise UnsupportedRenderModeError(
                f"render_mode: got {render_mode!r}; SliderVectorEnv supports only None (render "
                f"recorded positions with envs.render_overlay, or use "
                f"SliderEnv(render_mode='rgb_array'))")
        num_envs = check_count(num_envs, "num_envs")
        max_episode_steps = check_count(max_episode_steps, "max_episode_steps")
        self._tasks = CostTaskBatch(num_envs, features, alpha)  # validates features, alpha
        self.num_envs = num_envs
        self.max_episode_steps = max_episode_steps
        self.render_mode = None
        self.sim = MultiSlider(self.num_envs, xml_file=xml_file, frame_skip=frame_skip,
                               body=self._body)
        self.dt = self.sim.dt
        self.single_observation_space = observation_space(self.sim.low, self.sim.high)
        self.single_action_space = spaces.Box(self.sim.ctrl_low, self.sim.ctrl_high,
                                              dtype=np.float64)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        n = self.num_envs
        self._steps = np.zeros(n, dtype=np.int64)
        self._autoreset = np.zeros(n, dtype=bool)
        self._started = False

    @property
    def features(self):
        """The features φ of the tasks' costs (``ifc.RBFFeatures``)."""
        return self._tasks.features

    @property
    def alpha(self) -> float:
        """α, the weight of the velocity penalty in the reward (s²/m²)."""
        return self._tasks.alpha

    @property
    def dictionary(self) -> np.ndarray:
        """D (F, 6), the primitives of ``ifc.primitives`` whose mixtures are the default tasks."""
        return self._tasks.dictionary

    @property
    def betas(self) -> np.ndarray:
        """Each sub-env's task β, (N, F) (a copy; rows without a task are zero)."""
        return self._tasks.betas

    @property
    def has_task(self) -> np.ndarray:
        """Which sub-envs have a task, bool (N,) (a copy)."""
        return self._tasks.has_task

    def reset(self, *, seed=None, options=None):
        """Reset all sub-envs (or those in options['reset_mask']); returns (obs (N, 4), info)."""
        super().reset(seed=seed)
        mask = None
        if options is not None and "reset_mask" in options:
            mask = np.asarray(options["reset_mask"])
            if mask.shape != (self.num_envs,) or mask.dtype != bool or not mask.any():
                raise ValueError(f"options['reset_mask']: expected a bool array of shape "
                                 f"({self.num_envs},) with at least one True, got "
                                 f"{mask.dtype} {mask.shape}")
        qpos, task = parse_reset_options(options, features=self.features, low=self.sim.low,
                                         high=self.sim.high, n=self.num_envs,
                                         extra_keys=("reset_mask",))
        which = np.ones(self.num_envs, dtype=bool) if mask is None else mask
        if qpos is None:
            qpos = np.empty((self.num_envs, 2))
            qpos[which] = self.np_random.uniform(self.sim.low, self.sim.high,
                                                 size=(int(which.sum()), 2))
        if task is DRAW_TASK:  # after the starts, as in SliderEnv
            coefficients = self._tasks.draw(which, self.np_random)
        else:
            beta, coefficients = task  # coefficients (N, K) or None
            self._tasks.set(which, beta)
        if mask is None or not self._started:
            if not self._started and mask is not None:
                qpos[~which] = (self.sim.low + self.sim.high) / 2  # never-started sub-envs
            self.sim.reset(qpos)
            self._started = True
        else:
            self.sim.place(which, qpos[which])
        self._steps[which] = 0
        self._autoreset[which] = False
        obs = observe(self.sim.qpos, self.sim.qvel)  # (N, 4), a new array
        return obs, self._tasks.start_info(which, self.sim.qpos, coefficients)

    def step(self, actions):
        """Step every sub-env; those that ended at the last step are reset instead (next-step)."""
        if not self._started:
            raise RuntimeError("step: call reset() before step()")
        actions = np.asarray(actions, dtype=np.float64)
        if actions.shape != (self.num_envs, 2):
            raise ValueError(f"actions: expected shape ({self.num_envs}, 2) (commanded "
                             f"velocities, m/s), got {actions.shape}")
        if not np.isfinite(actions).all():
            bad = np.flatnonzero(~np.isfinite(actions).all(axis=1))
            raise ValueError(f"actions: expected finite velocities; sub-env(s) "
                             f"{bad.tolist()} got {actions[bad].tolist()}")
        clipped = (actions < self.sim.ctrl_low) | (actions > self.sim.ctrl_high)
        before = self.sim.qpos.copy()
        resetting = self._autoreset.copy()
        limit = self.sim.step(actions)
        stepped = ~resetting
        new_tasks = {}
        if resetting.any():  # next-step autoreset: these sub-envs restart instead of moving
            starts = self.np_random.uniform(self.sim.low, self.sim.high,
                                            size=(int(resetting.sum()), 2))
            self.sim.place(resetting, starts)
            new_tasks = self._tasks.task_info(resetting,
                                              self._tasks.draw(resetting, self.np_random))
            self._steps[resetting] = 0
            limit[resetting] = False
            clipped[resetting] = False
        after = self.sim.qpos.copy()
        self._steps[stepped] += 1
        rewards, terms = self._tasks.rewards(stepped, before, after, self.dt)
        terminated = np.zeros(self.num_envs, dtype=bool)
        truncated = stepped & (self._steps >= self.max_episode_steps)
        self._autoreset = terminated | truncated
        everyone = np.ones(self.num_envs, dtype=bool)
        info = {"limit_active": limit, "_limit_active": everyone,
                "action_clipped": clipped, "_action_clipped": everyone.copy(), **terms,
                **new_tasks}
        obs = observe(after, self.sim.qvel)
        return obs, rewards, terminated, truncated, info

    def close_extras(self, **kwargs):
        """Nothing to free: the model and data go with the object."""
