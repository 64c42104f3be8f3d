"""The exceptions the envs raise where continuing would record garbage."""

from __future__ import annotations

__all__ = ["SimulationInstabilityError", "RenderingUnavailableError",
           "UnsupportedRenderModeError"]


class SimulationInstabilityError(RuntimeError):
    """MuJoCo flagged a divergent simulation (bad qpos/qvel/qacc) or the state went non-finite.

    MuJoCo resets the data when this happens and carries on; the envs refuse to, so that an
    unstable transition is never recorded as a demonstration.
    """


class RenderingUnavailableError(RuntimeError):
    """No OpenGL backend could create a rendering context; the message says what was tried."""


class UnsupportedRenderModeError(ValueError):
    """A ``render_mode`` the env does not offer, refused when the env is made, not at reset.

    The message names the argument, the value seen and the modes supported. The envs open no
    window: ``"human"`` is refused rather than left to gymnasium's HumanRendering wrapper,
    which fails only at the first reset (no pygame, no display).
    """
