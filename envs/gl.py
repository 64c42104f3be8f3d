"""MuJoCo's OpenGL backend: choosing it before MuJoCo is imported, and probing whether it renders.

MuJoCo reads ``MUJOCO_GL`` once, when it is imported, so ``envs/__init__.py`` calls
``choose_backend`` before anything imports MuJoCo. This module therefore imports MuJoCo only
inside the functions that render (``gl_status``), never at its top.
"""

from __future__ import annotations

import functools
import os
import subprocess
import sys

from .errors import RenderingUnavailableError

__all__ = ["choose_backend", "rendering_unavailable", "gl_status"]

_PROBE_CODE = ("import mujoco; m = mujoco.MjModel.from_xml_string('<mujoco/>'); "
               "r = mujoco.Renderer(m, 8, 8); r.close()")


def choose_backend() -> None:
    """Set MUJOCO_GL=egl on a headless Linux unless the user chose a backend."""
    if os.environ.get("MUJOCO_GL"):
        return
    headless = not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    if sys.platform.startswith("linux") and headless:
        os.environ["MUJOCO_GL"] = "egl"


def _backend_in_use() -> str:
    """The MUJOCO_GL value MuJoCo read at import ('' means its default, glfw)."""
    try:
        from mujoco.rendering.classic import gl_context  # here: loads MuJoCo; may not exist
        return getattr(gl_context, "_MUJOCO_GL", os.environ.get("MUJOCO_GL", ""))
    except ImportError:
        return os.environ.get("MUJOCO_GL", "")


@functools.lru_cache(maxsize=None)
def _probe_backend(backend: str) -> str:
    """Try a backend in a fresh interpreter; '' if it renders, else the last error line."""
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM")}
    env["MUJOCO_GL"] = backend
    try:
        done = subprocess.run([sys.executable, "-c", _PROBE_CODE], env=env, timeout=60,
                              capture_output=True, text=True)
    except (OSError, subprocess.TimeoutExpired) as err:
        return f"{type(err).__name__}: {err}"
    if done.returncode == 0:
        return ""
    lines = [line for line in done.stderr.strip().splitlines() if line.strip()]
    return lines[-1] if lines else f"exit code {done.returncode}"


def rendering_unavailable(err: BaseException) -> RenderingUnavailableError:
    """The one error raised when no OpenGL context can be made, with what was tried and the fix."""
    backend = _backend_in_use() or "glfw"
    tried = [f"MUJOCO_GL={backend!r} in this process: {type(err).__name__}: {err}"]
    working = []
    for other in ("egl", "osmesa", "glfw"):
        if other != backend:
            problem = _probe_backend(other)
            tried.append(f"MUJOCO_GL={other!r} in a subprocess: "
                         + ("works" if not problem else problem))
            if not problem:
                working.append(other)
    if working:
        fix = (f"set MUJOCO_GL={working[0]} in the environment before Python starts (MuJoCo "
               f"reads it once, at import; `import envs` picks egl only when MUJOCO_GL is "
               f"unset and there is no DISPLAY, and only if it runs before `import mujoco`)")
    else:
        fix = ("install a headless OpenGL: EGL with Mesa (Debian/Ubuntu: apt-get install "
               "libegl1 libgl1-mesa-dri) and set MUJOCO_GL=egl, or OSMesa (apt-get install "
               "libosmesa6) and set MUJOCO_GL=osmesa; or run under a display with "
               "MUJOCO_GL=glfw")
    return RenderingUnavailableError(
        "could not create an OpenGL context to render. Tried:\n  - " + "\n  - ".join(tried)
        + f"\nFix: {fix}.")


@functools.lru_cache(maxsize=1)
def gl_status() -> tuple[bool, str]:
    """(True, backend) if this process can render; else (False, the full error message)."""
    import mujoco  # here, not at the top: `import envs` must set MUJOCO_GL before MuJoCo loads

    model = mujoco.MjModel.from_xml_string("<mujoco/>")
    try:
        mujoco.Renderer(model, 8, 8).close()
    except Exception as err:  # noqa: BLE001 - any backend failure means "cannot render"
        return False, str(rendering_unavailable(err))
    return True, _backend_in_use() or "glfw"
