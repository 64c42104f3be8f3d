"""``ArmVectorEnv``: N arms as one gymnasium VectorEnv over one multi-arm MjModel (ifc/Arm-v0)."""

from __future__ import annotations

from .arm import ArmEnv
from .bodies import ARM
from .hand import HandTask
from .kinematics import arm_features, arm_kinematics
from .vector import SliderVectorEnv

__all__ = ["ArmVectorEnv"]


class ArmVectorEnv(SliderVectorEnv):
    """N independent arms stepped together: ``SliderVectorEnv`` on the arm, tasks on the hands.

    Observations (N, 4) are each sub-env's joint angles and velocities (``ArmEnv``'s); the
    rewards and their info terms are the hands' (see ``ArmEnv``'s Rewards). Arguments,
    autoreset and the reset options as ``SliderVectorEnv``'s.
    """

    _body = ARM

    def __init__(self, num_envs=1, max_episode_steps=100, xml_file=None, frame_skip=10,
                 features=None, alpha=1.0, render_mode=None):
        """Build the N-arm model and the batched spaces (see ``SliderVectorEnv``)."""
        super().__init__(num_envs=num_envs, max_episode_steps=max_episode_steps,
                         xml_file=xml_file, frame_skip=frame_skip, features=features,
                         alpha=alpha, render_mode=render_mode)
        self.kinematics = arm_kinematics(xml_file)
        self.joint_features = arm_features(self._tasks.features, xml_file)
        self._tasks = HandTask(self._tasks, self.kinematics.forward)

    hand = ArmEnv.hand
