"""MuJoCo's OpenGL backend: choosing it before MuJoCo is imported, and probing whether it renders.

MuJoCo reads ``MUJOCO_GL`` once, when it is imported, so ``envs/__init__.py`` calls
``choose_backend`` before anything imports MuJoCo. This module therefore imports MuJoCo only
inside the functions that render (``gl_status``), never at its top.

``import mujoco`` itself fails when ``MUJOCO_GL`` names a backend it does not know or one
whose library is missing (osmesa, egl), though simulating needs no OpenGL. So
``choose_backend`` screens the value first and, for one that cannot load, sets
``MUJOCO_GL=disable`` (MuJoCo without OpenGL: everything but rendering works) and keeps the
reason, which the rendering error then gives. Child processes inherit ``disable``.
"""

from __future__ import annotations

import ctypes
import functools
import os
import subprocess
import sys
import warnings

from .errors import RenderingUnavailableError

__all__ = ["choose_backend", "screen_backend", "rendering_unavailable", "gl_status",
           "require_rendering"]

_OFF = ("disable", "disabled", "off", "false", "0")
_ON = ("enable", "enabled", "on", "true", "1", "glfw", "")
_PLATFORM_BACKENDS = {"linux": ("glx", "egl", "osmesa"), "win32": ("wgl",),
                      "darwin": ("cgl",)}
_LIBRARIES = {"egl": "EGL", "osmesa": "OSMesa"}  # what PyOpenGL loads for them on Linux
_refused: tuple[str, str] | None = None  # (MUJOCO_GL as set, why it cannot load)

_PROBE_CODE = ("import mujoco; m = mujoco.MjModel.from_xml_string('<mujoco/>'); "
               "r = mujoco.Renderer(m, 8, 8); r.close()")


def choose_backend() -> None:
    """Set MUJOCO_GL=egl on a headless Linux unless the user chose a backend; then, unless
    MuJoCo is already loaded, replace a value it cannot load by ``disable`` (see above)."""
    global _refused
    if not os.environ.get("MUJOCO_GL"):
        headless = not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
        if sys.platform.startswith("linux") and headless:
            os.environ["MUJOCO_GL"] = "egl"
    value = os.environ.get("MUJOCO_GL", "")
    if "mujoco" in sys.modules or value == "disable":
        return  # too late, or done already
    problem = screen_backend(value)
    if problem:
        _refused = (value, problem)
        os.environ["MUJOCO_GL"] = "disable"


def screen_backend(value: str) -> str:
    """Why ``import mujoco`` would fail with MUJOCO_GL=value: an unknown value, or (Linux) a
    missing library of egl/osmesa, tried by the file names PyOpenGL tries; '' if it loads."""
    backend = value.lower().strip()
    platform = next((p for p in _PLATFORM_BACKENDS if sys.platform.startswith(p)), "")
    known = _OFF + _ON + _PLATFORM_BACKENDS.get(platform, ())
    if backend not in known:
        return f"not a value MuJoCo accepts (expected one of {', '.join(k for k in known if k)})"
    library = _LIBRARIES.get(backend) if platform == "linux" else None
    if library is None:
        return ""
    names = [f"lib{library}.so"] + [f"lib{library}.so.{i}" for i in range(9, -1, -1)]
    for name in names:
        try:
            ctypes.CDLL(name, mode=ctypes.RTLD_GLOBAL)
            return ""
        except OSError:
            continue
    return f"lib{library}.so cannot be loaded (is it installed?)"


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
    """The one error raised when no OpenGL context can be made, with what was tried and the fix.

    Its ``summary`` says the same on one line: this process's failure and the fix.
    """
    if _refused is not None:
        backend = _refused[0]
        tried = [f"MUJOCO_GL={backend!r} in this process: {_refused[1]}, so MuJoCo was "
                 f"loaded without OpenGL (MUJOCO_GL=disable)"]
    else:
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
               f"reads it once, at import; `import ifc_bench.envs` picks egl only when MUJOCO_GL is "
               f"unset and there is no DISPLAY, and only if it runs before `import mujoco`)")
    else:
        fix = ("install a headless OpenGL: EGL with Mesa (Debian/Ubuntu: apt-get install "
               "libegl1 libgl1-mesa-dri) and set MUJOCO_GL=egl, or OSMesa (apt-get install "
               "libosmesa6) and set MUJOCO_GL=osmesa; or run under a display with "
               "MUJOCO_GL=glfw")
    error = RenderingUnavailableError(
        "could not create an OpenGL context to render. Tried:\n  - " + "\n  - ".join(tried)
        + f"\nFix: {fix}.")
    error.summary = f"could not create an OpenGL context to render ({tried[0]}). Fix: {fix}."
    return error


@functools.lru_cache(maxsize=1)
def _rendering_error() -> RenderingUnavailableError | None:
    """None if this process can make a rendering context, else the error saying why."""
    import mujoco  # here, not at the top: `import ifc_bench.envs` must set MUJOCO_GL before MuJoCo loads

    model = mujoco.MjModel.from_xml_string("<mujoco/>")
    with warnings.catch_warnings(record=True) as caught:  # glfw warns, then MuJoCo raises
        warnings.simplefilter("always")
        try:
            mujoco.Renderer(model, 8, 8).close()
        except Exception as err:  # noqa: BLE001 - any backend failure means "cannot render"
            if caught:  # the warning says why (e.g. no DISPLAY); keep the error's type
                try:
                    err = type(err)(f"{err}; {caught[0].message}")
                except Exception:  # noqa: BLE001 - a type that takes other arguments
                    pass
            return rendering_unavailable(err)
    return None


def gl_status() -> tuple[bool, str]:
    """(True, backend) if this process can render; else (False, the full error message)."""
    error = _rendering_error()
    if error is not None:
        return False, str(error)
    return True, _backend_in_use() or "glfw"


def require_rendering() -> None:
    """Raise the RenderingUnavailableError if this process cannot render (checked once)."""
    error = _rendering_error()
    if error is not None:
        raise error
