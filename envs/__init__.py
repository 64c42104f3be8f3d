"""MuJoCo bodies for the ifc benchmark as gymnasium envs; importing it registers ifc/Slider-v0, ifc/Arm-v0.

Gymnasium 1.4 loads no plugin entry points, so import this package before
``gymnasium.make("ifc/Slider-v0")``, or use the id ``"ifc_bench.envs:ifc/Slider-v0"``.

Importing this package first also chooses MuJoCo's OpenGL backend, which MuJoCo reads once,
when it is imported: a ``MUJOCO_GL`` set by the user is respected; otherwise, on Linux
without a ``DISPLAY``, ``MUJOCO_GL=egl`` (headless, Mesa or GPU). Submodules, and so MuJoCo,
are imported only when used.
"""

from __future__ import annotations

import importlib

from .gl import choose_backend

choose_backend()  # before anything imports MuJoCo, which reads MUJOCO_GL once

from gymnasium.envs.registration import register, registry  # noqa: E402 - after MUJOCO_GL

SLIDER_ID = "ifc/Slider-v0"
"""Gymnasium id of the 2-DoF slider (single env and vector env)."""

ARM_ID = "ifc/Arm-v0"
"""Gymnasium id of the planar two-link arm, its tasks on the hand (single env and vector env)."""

if SLIDER_ID not in registry:  # idempotent: re-imports and reloads register nothing twice
    register(id=SLIDER_ID, entry_point="ifc_bench.envs.make:make_slider",  # refuses "human" when made
             vector_entry_point="ifc_bench.envs.vector:SliderVectorEnv", max_episode_steps=100)
if ARM_ID not in registry:
    register(id=ARM_ID, entry_point="ifc_bench.envs.make:make_arm",
             vector_entry_point="ifc_bench.envs.arm_vector:ArmVectorEnv", max_episode_steps=100)

_EXPORTS = {
    "SliderEnv": "ifc_bench.envs.slider",
    "SliderVectorEnv": "ifc_bench.envs.vector",
    "ArmEnv": "ifc_bench.envs.arm",
    "ArmVectorEnv": "ifc_bench.envs.arm_vector",
    "arm_features": "ifc_bench.envs.kinematics",
    "DemonstratorPolicy": "ifc_bench.envs.policy",
    "Rollout": "ifc_bench.envs.rollout",
    "rollout": "ifc_bench.envs.rollout",
    "batch_rollout": "ifc_bench.envs.batch",
    "batch_policy_rollout": "ifc_bench.envs.batch",
    "render_overlay": "ifc_bench.envs.overlay",
    "gl_status": "ifc_bench.envs.gl",
    "write_video": "ifc_bench.envs.video",
    "read_video_info": "ifc_bench.envs.video",
    "velocity_response": "ifc_bench.envs.model",
    "SimulationInstabilityError": "ifc_bench.envs.errors",
    "RenderingUnavailableError": "ifc_bench.envs.errors",
    "UnsupportedRenderModeError": "ifc_bench.envs.errors",
}

__all__ = ["SLIDER_ID", "ARM_ID", *_EXPORTS]


def __getattr__(name):
    """Import the public names lazily, so ``import ifc_bench.envs`` alone does not import MuJoCo."""
    if name in _EXPORTS:
        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    """Public names, including the lazily imported ones."""
    return sorted(set(globals()) | set(_EXPORTS))
