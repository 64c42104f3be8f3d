"""``ArmEnv``: the planar two-link arm as a gymnasium env (registered as ifc/Arm-v0)."""

from __future__ import annotations

import numpy as np

from .bodies import ARM
from .hand import HandTask
from .kinematics import arm_features, arm_kinematics
from .slider import SliderEnv

__all__ = ["ArmEnv"]


class ArmEnv(SliderEnv):
    """A planar arm on two hinges whose tasks are costs on the hand's position (``ifc/Arm-v0``).

    ## Description
    The benchmark's second body (issue 14), the paper's "non-trivial action to state
    mapping": the actions are joint velocities, the tasks are costs f(x) = φ(x)ᵀ β on the
    hand's position x = FK(q) in the task box [0, 1]² where the RBF features live. Two links
    of 0.7 m (bodies ``upper_arm``, ``forearm``) turn about +z on the hinges ``shoulder``
    (range [-1.2, 2.7] rad, from +x) and ``elbow`` (range [0.1, 3.0] rad, from the upper
    arm's line), with the shoulder at (0.5, -0.25); the site ``hand`` is the end of the
    forearm. The elbow bends to one side only, so every hand position in the box has exactly
    one pose; the whole box is reachable. The velocity servos ``vel_shoulder`` and
    ``vel_elbow`` (kv = 20 N·m·s/rad on an armature of 0.1 kg·m², a 5 ms lag) drive the
    joints. The demonstrator of eq. 1 descends the hand's cost in joint space,
    u = −λ J(q)ᵀ β with J(q) = ∂φ/∂x · J_FK(q) (``joint_features``, an
    ``ifc.KinematicFeatures``; ``envs.kinematics`` gives FK, its Jacobian and inverse).

    Everything else is ``SliderEnv``'s (see its documentation): this page lists what differs.

    ## Action Space
    ``Box(-2.0, 2.0, (2,), float64)``: the commanded joint velocities (rad/s) of
    ``vel_shoulder``, ``vel_elbow``, held for one control step (dt = 0.02 s).

    ## Observation Space
    ``Box([-1.2, 0.1, -inf, -inf], [2.7, 3.0, inf, inf], (4,), float64)``: the joint angles
    (rad) of ``shoulder``, ``elbow`` then their velocities (rad/s). The hand's position is
    ``env.unwrapped.hand(obs)``.

    ## Rewards
    reward = −( f(x_{t+1}) + α ‖(x_{t+1} − x_t) / dt‖² ), f(x) = φ(x)ᵀ β, x = FK(q): the cost
    and the velocity penalty are the hand's (``reward_cost``, ``reward_velocity`` in info).

    ## Starting State
    ``options["qpos"]`` (2,), joint angles inside the ranges, or drawn uniformly in them;
    the task options and the default task as ``SliderEnv``'s (``features`` are the hand's).

    ## Episode End
    Truncated by ``TimeLimit`` after ``max_episode_steps`` = 100 steps (2 s).

    ## Info
    As ``SliderEnv``'s: ``limit_active`` (bool (2,), per joint), ``action_clipped``, the
    reward terms, and at reset the task.

    ## Arguments
    ``gymnasium.make("ifc/Arm-v0", **kwargs)`` or ``ArmEnv(**kwargs)``:

    | Parameter     | Type                | Default      | Description |
    |---------------|---------------------|--------------|-------------|
    | `xml_file`    | str or path         | `None`       | MJCF of the arm; None for the shipped `assets/arm.xml`. It must name the bodies `upper_arm`, joints `shoulder`, `elbow`, actuators `vel_shoulder`, `vel_elbow` and the site `hand` |
    | `frame_skip`  | int                 | `10`         | Physics steps per control step |
    | `features`    | ifc.RBFFeatures     | `None`       | Features φ of the hand's cost, on the task box; None for `RBFFeatures()` |
    | `alpha`       | float               | `1.0`        | Weight α of the hand's velocity penalty (s²/m²) |
    | `render_mode` | str                 | `None`       | None or `"rgb_array"` (top-down frames: the cost on the floor, the arm, the hand's trail) |
    | `width`       | int                 | `480`        | Frame width (pixels) |
    | `height`      | int                 | `480`        | Frame height (pixels) |
    | `camera`      | str                 | `"top_down"` | `"top_down"` (the task box exactly), `"overview"` (the whole arm) or `"oblique"` |
    | `visual`      | str                 | `"fast"`     | `"fast"` or `"pretty"` |

    ## Version History
    * v0: Initial version.
    """

    _body = ARM

    def __init__(self, xml_file=None, frame_skip=10, features=None, alpha=1.0,
                 render_mode=None, width=480, height=480, camera="top_down", visual="fast"):
        """Build the arm (see the class docstring for the arguments)."""
        super().__init__(xml_file=xml_file, frame_skip=frame_skip, features=features,
                         alpha=alpha, render_mode=render_mode, width=width, height=height,
                         camera=camera, visual=visual)
        self.kinematics = arm_kinematics(xml_file)
        task_features = self._task.features
        self._task = HandTask(self._task, self.kinematics.forward)
        self._floor = (task_features.low, task_features.high)
        self.joint_features = arm_features(task_features, xml_file)
        """φ(FK(q)) of the joint angles (``ifc.KinematicFeatures``): the demonstrator's."""

    def hand(self, obs) -> np.ndarray:
        """The hand's position x = FK(q) of observations (..., 4) or joint angles (..., 2)."""
        obs = np.asarray(obs, dtype=float)
        return self.kinematics.forward(obs[..., :2] if obs.shape[-1:] == (4,) else obs)

    def cost(self, q) -> np.ndarray:
        """f(FK(q)) of the current task at joint angles q: (..., 2) -> (...)."""
        return self._task.cost(q)

    def render(self):
        """The current frame (height, width, 3) uint8: cost map, arm and the hand's trail."""
        if self._scene is None or self._trail is None:
            return super().render()
        joints = self._trail
        self._trail = self.kinematics.forward(np.asarray(joints)).tolist()
        try:
            return super().render()
        finally:
            self._trail = joints
