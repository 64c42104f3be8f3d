"""``SliderEnv``: the 2-DoF MuJoCo slider body as a gymnasium env (registered as ifc/Slider-v0)."""

from __future__ import annotations

import math

import gymnasium
import mujoco
import numpy as np
from gymnasium import spaces
from gymnasium.utils import EzPickle

from .errors import UnsupportedRenderModeError
from .limits import OneMassLimit
from .bodies import SLIDER
from .model import build_model
from .observation import observation_space
from .options import parse_reset_options
from .render import SceneRenderer
from .stability import DIVERGENCE_SLICE, raise_if_unstable
from .task import DRAW_TASK, CostTask

__all__ = ["SliderEnv"]

_mj_step = mujoco.mj_step  # one global lookup less per step
_NO_FLAGS = np.zeros(2, dtype=bool)  # copied for each step's info (copy is cheaper than zeros)
_TRAIL_RGBA = np.array([0.68, 0.16, 0.12, 0.9], dtype=np.float32)


class SliderEnv(gymnasium.Env, EzPickle):
    """A point mass on two slide joints, driven by commanded velocities (``ifc/Slider-v0``).

    ## Description
    The body of the benchmark of Mangin & Oudeyer (2012): an agent whose state q lies in
    the state space Q = [0, 1]² (section 4) and whose actions are motions in that space. A
    MuJoCo point mass (body ``mass``, 0.1 kg) slides on the joints ``slide_x`` and
    ``slide_y``, each limited to [0, 1], and is driven by the velocity servos ``vel_x`` and
    ``vel_y`` (kv = 20 N·s/m, so the velocity follows the command with a 5 ms lag). The
    demonstrator of eq. 1 is the policy dq/dt = −λ J(q)ᵀ β (``envs.DemonstratorPolicy``).

    The env is the body only: a task (a cost function f(q) = φ(q)ᵀ β on ``features``) is
    optional and only shapes the reward. Physics lives in ``assets/slider.xml``
    (implicitfast integrator, timestep 0.002 s); the walls engage 1 cm before the end of the
    range, so the position never leaves [0, 1]².

    ## Action Space
    ``Box(-2.0, 2.0, (2,), float64)``, from the actuators' ``ctrlrange``: the commanded
    velocity, held for one control step (``dt`` = timestep × frame_skip = 0.02 s).

    | Num | Action                       | Control Min | Control Max | Name (in XML) | Joint     | Type (Unit)    |
    |-----|------------------------------|-------------|-------------|---------------|-----------|----------------|
    | 0   | commanded velocity along x   | -2          | 2           | vel_x         | slide_x   | velocity (m/s) |
    | 1   | commanded velocity along y   | -2          | 2           | vel_y         | slide_y   | velocity (m/s) |

    A finite action outside the range is clamped to it by MuJoCo (``ctrllimited``), as in
    Gymnasium's MuJoCo envs, and ``info["action_clipped"]`` says which component was.
    An action of the wrong shape or with a non-finite value raises ``ValueError``.

    ## Observation Space
    ``Box([0, 0, -inf, -inf], [1, 1, inf, inf], (4,), float64)``: the state of the mass,
    position q (bounds from the joints' ``range``) then velocity q̇ (``envs.observation``), a
    new array each step (it shares no memory with the simulation). The velocity is part of
    the state: the servo needs ~5 ms to follow a new command, so a mass moving at the start
    of a step moves on (by ~24% of a step at full speed) whatever the command. The
    demonstrator's policy reads q only.

    | Num | Observation           | Min  | Max | Name (in XML) | Joint | Type (Unit)    |
    |-----|-----------------------|------|-----|---------------|-------|----------------|
    | 0   | x position of mass    | 0    | 1   | slide_x       | slide | position (m)   |
    | 1   | y position of mass    | 0    | 1   | slide_y       | slide | position (m)   |
    | 2   | x velocity of mass    | -Inf | Inf | slide_x       | slide | velocity (m/s) |
    | 3   | y velocity of mass    | -Inf | Inf | slide_y       | slide | velocity (m/s) |

    ## Rewards
    With a task (drawn at reset, or set through ``reset(options=...)``), section 3.1's
    objective:

        reward = −( f(q_{t+1}) + α ‖(q_{t+1} − q_t) / dt‖² ),   f(q) = φ(q)ᵀ β,

    with the terms in ``info``: ``reward_cost`` = −f(q_{t+1}) and ``reward_velocity`` =
    −α‖v‖², v being the velocity realised over the control step (m/s). Without a task
    (``options["beta"] = None``) the reward is 0 and these keys are absent.

    ## Starting State
    ``options["qpos"]`` (shape (2,), inside [0, 1]², bounds included; else ``ValueError``),
    or a position drawn uniformly in [0, 1]² from ``self.np_random``; zero velocity.
    The task, at every reset: ``options["beta"]`` (F,), or ``options["dictionary"]`` (F, K)
    with ``options["coefficients"]`` (K,), giving β = D a (section 3.3); ``options["beta"] =
    None`` for none. Without these keys, a default task: β = D a with D = ``self.dictionary``
    (F, 6), the six primitives of ``ifc.primitives`` (the demonstrator's dictionary), and a
    drawn from ``self.np_random`` after the start (``ifc.primitives.sample_mixtures``: 2 or 3
    primitives, weights uniform in [0.5, 1.5]). The same seed gives the same start and task.
    The reset's info gives the task: ``beta`` (F,), ``coefficients`` (K,) for a mixture
    (drawn, or from the options) and ``reward_cost`` = −f(q_0).

    ## Episode End
    The episode never terminates. It is truncated by ``TimeLimit`` after
    ``max_episode_steps`` = 100 steps (2 s) when made with ``gymnasium.make``.

    ## Info
    At every step: ``limit_active``, bool (2,), whether the limit of ``slide_x`` / ``slide_y``
    was active (a constraint MuJoCo instantiated) during any physics substep of the step,
    read from the position history of the ``pos_x`` / ``pos_y`` sensors; ``action_clipped``,
    bool (2,). With a task, also the reward terms above. For the reset's info, see Starting
    State. A transition with a limit active or
    a clipped command is one that eq. 1 cannot explain: the learners mask it. A
    numerical instability raises ``envs.SimulationInstabilityError`` rather than returning
    the state MuJoCo reset to.

    ## Arguments
    ``gymnasium.make("ifc/Slider-v0", **kwargs)`` after ``import ifc_bench.envs`` (or the
    id ``"ifc_bench.envs:ifc/Slider-v0"``), or ``SliderEnv(**kwargs)``:

    | Parameter     | Type                | Default      | Description |
    |---------------|---------------------|--------------|-------------|
    | `xml_file`    | str or path         | `None`       | MJCF of the body; None for the shipped `assets/slider.xml`. It must name the body `mass`, joints `slide_x`, `slide_y` and actuators `vel_x`, `vel_y`, with nq = nu = 2 |
    | `frame_skip`  | int                 | `10`         | Physics steps per control step; dt = timestep × frame_skip (s) |
    | `features`    | ifc.RBFFeatures     | `None`       | Features φ of the task's cost; None for `RBFFeatures()` (5 × 5 grid, F = 25) |
    | `alpha`       | float               | `1.0`        | Weight α of the velocity penalty in the reward (s²/m²) |
    | `render_mode` | str                 | `None`       | None or `"rgb_array"` (top-down frames with heat map and trail); others, `"human"` included, raise `ifc_bench.envs.UnsupportedRenderModeError` |
    | `width`       | int                 | `480`        | Frame width (pixels) |
    | `height`      | int                 | `480`        | Frame height (pixels) |
    | `camera`      | str                 | `"top_down"` | Camera to render from: `"top_down"` (orthographic, shows [0, 1]² exactly when square) or `"oblique"` |
    | `visual`      | str                 | `"fast"`     | `"fast"` (no shadows, reflections or MSAA, for bulk video) or `"pretty"` |

    ## Version History
    * v0: Initial version: velocity actuators, limit mask in info. Revised in place, as the
      id is recorded in the benchmark's datasets: the observation gained the velocity
      (it was the position (2,)); a reset without task options draws a default task (it
      had none, reward 0); pickling works.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50}
    _body = SLIDER  # which MJCF names to look up (envs.bodies); ArmEnv sets the arm's

    def __init__(self, xml_file=None, frame_skip=10, features=None, alpha=1.0,
                 render_mode=None, width=480, height=480, camera="top_down", visual="fast"):
        """Build the model and spaces (see the class docstring for the arguments)."""
        # pickle and deepcopy rebuild the env from these arguments (MjData cannot be pickled)
        EzPickle.__init__(self, xml_file=xml_file, frame_skip=frame_skip, features=features,
                          alpha=alpha, render_mode=render_mode, width=width, height=height,
                          camera=camera, visual=visual)
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise UnsupportedRenderModeError(
                f"render_mode: got {render_mode!r}; {type(self).__name__} supports None or "
                f"'rgb_array' "
                f"(and 'rgb_array_list' through gymnasium.make); it opens no window")
        self._task = CostTask(features, alpha)  # validates features and alpha
        body = self._body
        self.model, self._index = build_model(xml_file, frame_skip, body)
        if self.model.nq != 2 or self.model.nu != 2:
            raise ValueError(f"xml_file: expected one {body.name} (nq = nu = 2), got nq = "
                             f"{self.model.nq}, nu = {self.model.nu}")
        if not self._index.packed:
            raise ValueError(f"xml_file: expected qpos = {body.joints} and ctrl = "
                             f"{body.actuators} in that order")
        self.data = mujoco.MjData(self.model)
        self.frame_skip = int(frame_skip)
        self.dt = float(self.model.opt.timestep) * self.frame_skip
        fps = 1.0 / self.dt
        self.metadata = {**self.metadata,
                         "render_fps": round(fps) if abs(fps - round(fps)) < 1e-9 else fps}

        joint_range = self.model.jnt_range[[self.model.joint(j).id for j in body.joints]]
        ctrl_range = self.model.actuator_ctrlrange[[self.model.actuator(a).id
                                                    for a in body.actuators]]
        self._low, self._high = joint_range[:, 0].copy(), joint_range[:, 1].copy()
        self._floor = (self._low, self._high)  # the box the floor shows (the arm: its task box)
        self.observation_space = observation_space(self._low, self._high)
        self.action_space = spaces.Box(ctrl_range[:, 0].copy(), ctrl_range[:, 1].copy(),
                                       dtype=np.float64)
        self._ctrl_bounds = tuple(ctrl_range.ravel().tolist())  # lo_x, hi_x, lo_y, hi_y
        # live view of the three divergence counters; compared as bytes, the cheapest test
        self._divergence = memoryview(self.data.warning.number[DIVERGENCE_SLICE])
        self._no_divergence = self._divergence.tobytes()
        # views, for the step loop
        self._ctrl, self._qpos, self._qvel = self.data.ctrl, self.data.qpos, self.data.qvel
        self._limit_active = OneMassLimit(self._index)
        self._q = [0.0, 0.0]  # last position, as floats (for the velocity term)

        self.render_mode = render_mode
        self._scene = None
        self._trail = None
        if render_mode is not None:  # SceneRenderer validates width, height, camera, visual
            self._scene = SceneRenderer(self.model, width=width, height=height,
                                        visual=visual, camera=camera)

    @property
    def features(self):
        """The features φ of the task's cost (``ifc.RBFFeatures``)."""
        return self._task.features

    @property
    def alpha(self) -> float:
        """α, the weight of the velocity penalty in the reward (s²/m²)."""
        return self._task.alpha

    @property
    def beta(self):
        """The current task's β, shape (F,), a copy; None without a task."""
        return self._task.beta

    @property
    def dictionary(self) -> np.ndarray:
        """D (F, 6), the primitives of ``ifc.primitives`` whose mixtures are the default tasks."""
        return self._task.dictionary

    @property
    def ctrl_range(self) -> np.ndarray:
        """Actuator ranges [[lo, hi] for vel_x, vel_y], shape (2, 2), m/s (a copy)."""
        return np.stack([self.action_space.low, self.action_space.high], axis=1)

    def cost(self, q) -> np.ndarray:
        """f(q) = φ(q)ᵀβ of the current task: (..., 2) -> (...); ValueError without a task."""
        return self._task.cost(q)

    def reset(self, *, seed=None, options=None):
        """Start an episode at options['qpos'] (or at random) with the options' task (or a
        drawn one): (obs (4,), info)."""
        super().reset(seed=seed)
        qpos, task = parse_reset_options(options, features=self.features, low=self._low,
                                         high=self._high)
        if qpos is None:
            qpos = self.np_random.uniform(self._low, self._high)
        if task is DRAW_TASK:  # after the start, so a seed gives the same start either way
            self._task.draw(self.np_random)
        else:
            self._task.set(*task)
        self._show_task()
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[:] = qpos
        mujoco.mj_forward(self.model, self.data)
        self._q = self.data.qpos.tolist()
        if self._scene is not None:
            self._trail = [self._q]
        obs = np.concatenate((self.data.qpos, self.data.qvel))  # a new array: [q, q̇]
        return obs, self._task.start_info(self.data.qpos)

    def _show_task(self):
        """Redraw the floor's heat map for the current task, if rendering."""
        if self._scene is not None:  # the image is None without a task: a plain floor
            rows, cols = self._scene.texture_shape
            self._scene.set_cost(self._task.image(*self._floor, cols, rows))

    def step(self, action):
        """Hold the commanded velocity for frame_skip physics steps: (obs (4,), r, False, False,
        info)."""
        action = np.asarray(action, dtype=np.float64)
        if action.shape != (2,):
            raise ValueError(f"action: expected shape (2,) (commanded velocities of "
                             f"{self._body.actuators}, {self._body.speed_unit}), got shape "
                             f"{action.shape}")
        x, y = action.tolist()
        lo_x, hi_x, lo_y, hi_y = self._ctrl_bounds
        if lo_x <= x <= hi_x and lo_y <= y <= hi_y:
            clipped = _NO_FLAGS.copy()
        else:
            if not (math.isfinite(x) and math.isfinite(y)):
                raise ValueError(f"action: expected finite velocities, got {[x, y]}")
            clipped = np.array([not lo_x <= x <= hi_x, not lo_y <= y <= hi_y])
        ctrl, data = self._ctrl, self.data
        ctrl[0] = x
        ctrl[1] = y
        _mj_step(self.model, data, nstep=self.frame_skip)
        q = self._qpos.copy()
        qx, qy = position = q.tolist()
        if (self._divergence.tobytes() != self._no_divergence
                or not (math.isfinite(qx) and math.isfinite(qy))):
            raise_if_unstable(self.model, data)
        if data.maxuse_efc:  # some constraint, so maybe a joint limit, was active
            limit = self._limit_active(data)
            data.maxuse_efc = 0  # a high-water mark: re-arm it (mj_resetData zeroes it too)
        else:
            limit = _NO_FLAGS.copy()
        info = {"limit_active": limit, "action_clipped": clipped}
        reward = 0.0
        if self._task.active:
            reward, terms = self._task.reward(q, self._q, position, self.dt)
            info.update(terms)
            self._q = position
        if self._trail is not None:
            self._trail.append(position)
        return np.concatenate((q, self._qvel)), reward, False, False, info

    def render(self):
        """The current frame (height, width, 3) uint8 with heat map, mass and trail, or None."""
        if self._scene is None:
            gymnasium.logger.warn("render() called with render_mode=None; pass "
                                  "render_mode='rgb_array' to the env to get frames")
            return None
        trail = [] if self._trail is None else [(np.asarray(self._trail), _TRAIL_RGBA)]
        return self._scene.render(self.data, trail)

    def close(self):
        """Free the renderer's GL context, if one was created."""
        if self._scene is not None:
            self._scene.close()

