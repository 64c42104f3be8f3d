"""``make_slider``, ``make_arm``: what ``gymnasium.make("ifc/Slider-v0")`` (and "ifc/Arm-v0") call, so that a
bad render_mode fails when the env is made."""

from __future__ import annotations

from gymnasium.wrappers import RenderCollection

from .arm import ArmEnv
from .slider import SliderEnv

__all__ = ["make_slider", "make_arm"]


def make_slider(render_mode=None, **kwargs):
    """The entry point of ifc/Slider-v0: ``SliderEnv(render_mode=render_mode, **kwargs)``.

    Registered as SliderEnv itself, the env would meet ``render_mode="human"`` only as
    ``"rgb_array"``: ``gymnasium.make`` reads the class's ``metadata``, finds no ``"human"``
    and wraps the env in HumanRendering, which fails at the first reset (pygame, a display).
    This function has no ``metadata``, so the mode reaches SliderEnv, which refuses it with
    ``envs.UnsupportedRenderModeError``. ``"rgb_array_list"`` still works: it is gymnasium's
    RenderCollection over ``"rgb_array"``, made here.
    """
    if render_mode == "rgb_array_list":
        return RenderCollection(SliderEnv(render_mode="rgb_array", **kwargs))
    return SliderEnv(render_mode=render_mode, **kwargs)


def make_arm(render_mode=None, **kwargs):
    """The entry point of ifc/Arm-v0: ``ArmEnv(render_mode=render_mode, **kwargs)``, as
    ``make_slider``."""
    if render_mode == "rgb_array_list":
        return RenderCollection(ArmEnv(render_mode="rgb_array", **kwargs))
    return ArmEnv(render_mode=render_mode, **kwargs)
