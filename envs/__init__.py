"""MuJoCo bodies for the ifc benchmark as gymnasium envs; ``import envs`` registers ifc/Slider-v0.

Gymnasium 1.4 loads no plugin entry points, so import this package before
``gymnasium.make("ifc/Slider-v0")``, or use the id ``"envs:ifc/Slider-v0"``.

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

if SLIDER_ID not in registry:  # idempotent: re-imports and reloads register nothing twice
    register(id=SLIDER_ID, entry_point="envs.make:make_slider",  # refuses "human" when made
             vector_entry_point="envs.vector:SliderVectorEnv", max_episode_steps=100)

_EXPORTS = {
    "SliderEnv": "envs.slider",
    "SliderVectorEnv": "envs.vector",
    "DemonstratorPolicy": "envs.policy",
    "Rollout": "envs.rollout",
    "rollout": "envs.rollout",
    "batch_rollout": "envs.batch",
    "batch_policy_rollout": "envs.batch",
    "render_overlay": "envs.overlay",
    "gl_status": "envs.gl",
    "write_video": "envs.video",
    "read_video_info": "envs.video",
    "velocity_response": "envs.model",
    "SimulationInstabilityError": "envs.errors",
    "RenderingUnavailableError": "envs.errors",
    "UnsupportedRenderModeError": "envs.errors",
}

__all__ = ["SLIDER_ID", *_EXPORTS]


def __getattr__(name):
    """Import the public names lazily, so ``import envs`` alone does not import MuJoCo."""
    if name in _EXPORTS:
        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module 'envs' has no attribute {name!r}")


def __dir__():
    """Public names, including the lazily imported ones."""
    return sorted(set(globals()) | set(_EXPORTS))
