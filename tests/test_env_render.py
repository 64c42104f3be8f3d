"""Headless rendering: non-blank frames that follow the state, the heat map, overlays.

Every test that needs OpenGL takes the ``gl`` fixture, which skips with the full reason (the
backends tried and the fix) where no backend can render.
"""

import inspect
import os
import subprocess
import sys

import numpy as np
import pytest

import ifc_bench.envs.gl as opengl
import ifc_bench.envs.render as render
from ifc_bench.envs.errors import RenderingUnavailableError
from ifc_bench.envs.overlay import render_overlay
from ifc_bench.envs.render import pixel_of
from ifc_bench.envs.slider import SliderEnv

SIZE = 160


def mass_pixels(frame, rgb, tol=40):
    """(row, col) of the pixels within tol of a colour."""
    distance = np.abs(frame.astype(int) - np.asarray(rgb) * 255).max(axis=2)
    return np.argwhere(distance < tol)


def centroid_xy(pixels):
    """(column, row) centroid of pixel coordinates."""
    return pixels[:, ::-1].mean(axis=0)


MASS_RGB = (0.85, 0.2, 0.15)  # material "mass" in slider.xml


def test_frame_is_nonblank_and_the_mass_moves_with_the_state(gl):
    env = SliderEnv(render_mode="rgb_array", width=SIZE, height=SIZE)
    found = []
    for q in ([0.25, 0.75], [0.7, 0.3]):
        env.reset(options={"qpos": q})
        frame = env.render()
        assert frame.shape == (SIZE, SIZE, 3) and frame.dtype == np.uint8
        assert frame.std() > 5  # not a blank image
        pixels = mass_pixels(frame, MASS_RGB)
        assert len(pixels) > 10, "mass not visible"
        found.append(centroid_xy(pixels))
        np.testing.assert_allclose(found[-1], pixel_of(q, SIZE, SIZE), atol=3)
    assert np.linalg.norm(found[1] - found[0]) > 0.3 * SIZE
    env.close()
    env.close()  # closing twice is allowed


def test_trail_is_drawn_behind_the_moving_mass(gl):
    env = SliderEnv(render_mode="rgb_array", width=SIZE, height=SIZE)
    env.reset(options={"qpos": [0.2, 0.5]})
    before = env.render()
    for _ in range(30):
        env.step(np.array([1.0, 0.0]))
    after = env.render()
    col, row = pixel_of([0.4, 0.5], SIZE, SIZE).astype(int)  # passed over, now empty
    assert np.abs(after[row - 2:row + 3, col].astype(int)
                  - before[row - 2:row + 3, col].astype(int)).max() > 60


def test_heat_map_is_blue_where_the_cost_is_low_and_red_where_high(gl):
    """The figures' convention (RdBu_r): blue low, red high."""
    env = SliderEnv(render_mode="rgb_array", width=SIZE, height=SIZE)
    beta = np.zeros(25)
    beta[0] = -5.0   # a well at (0, 0): low cost bottom-left
    beta[-1] = 5.0   # a hill at (1, 1): high cost top-right
    env.reset(options={"qpos": [0.5, 0.5], "beta": beta})
    frame = env.render().astype(float)
    low = frame[-8:, :8].reshape(-1, 3).mean(axis=0)     # bottom-left, (R, G, B)
    high = frame[:8, -8:].reshape(-1, 3).mean(axis=0)    # top-right
    assert low[2] > low[0] + 30 and high[0] > high[2] + 30
    env.reset(options={"beta": None})
    plain = env.render().astype(float)
    assert abs(plain[-8:, :8].mean() - plain[:8, -8:].mean()) < 20


def test_render_without_render_mode_warns_and_returns_none():
    env = SliderEnv()
    env.reset(seed=0)
    with pytest.warns(UserWarning, match="render_mode=None"):
        assert env.render() is None


def test_overlay_yields_one_frame_per_step_lazily_with_each_mass_in_its_colour(gl):
    t = np.linspace(0, 1, 21)[:, None]
    paths = [np.hstack([0.1 + 0.8 * t, 0.2 + 0 * t]),   # left to right, bottom
             np.hstack([0.8 + 0 * t[:11], 0.9 - 0.6 * t[:11]])]  # shorter: holds at the end
    colors = [(0.9, 0.1, 0.1), (0.1, 0.2, 0.9)]
    frames = render_overlay(paths, colors, beta=np.linspace(-1, 1, 25), width=SIZE,
                            height=SIZE)
    assert inspect.isgenerator(frames)
    frames = list(frames)
    assert len(frames) == 21 and frames[0].shape == (SIZE, SIZE, 3)
    for k, frame_index in ((0, 20), (1, 10), (1, 20)):
        step = min(frame_index, len(paths[k]) - 1)
        pixels = mass_pixels(frames[frame_index], colors[k], tol=60)
        assert len(pixels) > 10
        col, row = pixel_of(paths[k][step], SIZE, SIZE)
        near = pixels[np.hypot(pixels[:, 1] - col, pixels[:, 0] - row) < 6]
        assert len(near) > 10, (k, frame_index)
    assert frames[0].tobytes() != frames[-1].tobytes()


def test_overlay_rejects_bad_inputs():
    with pytest.raises(ValueError, match=r"trajectories\[0\]: expected shape \(T \+ 1, 2\)"):
        render_overlay([np.zeros((5, 3))])
    with pytest.raises(ValueError, match="colors: expected one per trajectory"):
        render_overlay([np.zeros((5, 2))] * 2, colors=[(1, 0, 0)])
    with pytest.raises(ValueError, match="colors: expected RGB"):
        render_overlay([np.zeros((5, 2))], colors=[(2, 0, 0)])
    with pytest.raises(ValueError, match="at most one"):
        render_overlay([np.zeros((5, 2))], beta=np.zeros(25), cost_grid=np.zeros((8, 8)))
    with pytest.raises(ValueError, match="expected finite"):
        render_overlay([np.full((5, 2), np.nan)])


def test_fast_preset_turns_off_multisampling_and_shadows(gl):
    fast = SliderEnv(render_mode="rgb_array", width=SIZE, height=SIZE, visual="fast")
    pretty = SliderEnv(render_mode="rgb_array", width=SIZE, height=SIZE, visual="pretty")
    for env in (fast, pretty):
        env.reset(options={"qpos": [0.5, 0.5]})
        assert env.render().std() > 5
    assert fast.model.vis.quality.offsamples == 0
    assert pretty.model.vis.quality.offsamples == 4
    flags = render.PRESETS["fast"]["flags"]
    assert not any(flags.values())


def test_no_backend_gives_one_error_naming_what_was_tried(monkeypatch):
    monkeypatch.setattr(opengl, "_backend_in_use", lambda: "egl")
    monkeypatch.setattr(opengl, "_probe_backend", lambda backend: f"{backend}: not here")
    error = opengl.rendering_unavailable(RuntimeError("eglInitialize failed"))
    assert isinstance(error, RenderingUnavailableError)
    message = str(error)
    for text in ("MUJOCO_GL='egl' in this process: RuntimeError: eglInitialize failed",
                 "MUJOCO_GL='osmesa' in a subprocess: osmesa: not here",
                 "MUJOCO_GL='glfw' in a subprocess", "Fix: install", "libegl1"):
        assert text in message
    monkeypatch.setattr(opengl, "_probe_backend", lambda backend: "" if backend == "osmesa"
                        else "no")
    assert "Fix: set MUJOCO_GL=osmesa" in str(opengl.rendering_unavailable(RuntimeError("x")))


@pytest.mark.parametrize("environment, expected", [
    ({}, "egl"),                                  # headless, nothing chosen: EGL
    ({"MUJOCO_GL": "glfw"}, "glfw"),              # the user's choice is kept
    ({"DISPLAY": ":0"}, None),                    # a display: MuJoCo's own default (glfw)
    ({"MUJOCO_GL": "bogus"}, "disable"),          # one MuJoCo would refuse: loaded without GL
])
def test_import_envs_picks_the_gl_backend_and_does_not_import_mujoco(environment, expected):
    base = {k: v for k, v in os.environ.items()
            if k not in ("MUJOCO_GL", "DISPLAY", "WAYLAND_DISPLAY", "PYOPENGL_PLATFORM")}
    code = ("import os, sys, envs; print(os.environ.get('MUJOCO_GL')); "
            "print('mujoco' in sys.modules)")
    done = subprocess.run([sys.executable, "-c", code], env={**base, **environment},
                          capture_output=True, text=True, check=True)
    assert done.stdout.split() == [str(expected), "False"]


def test_screening_names_what_cannot_load(monkeypatch):
    assert opengl.screen_backend("disable") == ""
    assert opengl.screen_backend("glfw") == ""  # loads without a display; fails at rendering
    assert "not a value MuJoCo accepts (expected one of disable" in opengl.screen_backend("x")
    tried = []

    def missing(name, mode=0):
        tried.append(name)
        raise OSError(f"{name}: cannot open shared object file")

    monkeypatch.setattr(opengl.sys, "platform", "linux")
    monkeypatch.setattr(opengl.ctypes, "CDLL", missing)
    assert opengl.screen_backend("OSMesa ") == "libOSMesa.so cannot be loaded (is it installed?)"
    assert tried[:2] == ["libOSMesa.so", "libOSMesa.so.9"] and tried[-1] == "libOSMesa.so.0"


def test_a_refused_backend_is_named_in_the_rendering_error(monkeypatch):
    monkeypatch.setattr(opengl, "_refused", ("osmesa", "libOSMesa.so cannot be loaded"))
    monkeypatch.setattr(opengl, "_probe_backend", lambda backend: "" if backend == "egl"
                        else "no")
    error = opengl.rendering_unavailable(AttributeError("no GLContext"))
    assert ("MUJOCO_GL='osmesa' in this process: libOSMesa.so cannot be loaded, so MuJoCo was "
            "loaded without OpenGL") in str(error)
    assert "\n" not in error.summary and "Fix: set MUJOCO_GL=egl" in error.summary
    assert "MUJOCO_GL='osmesa' in this process" in error.summary


@pytest.mark.parametrize("mujoco_gl", ["osmesa", "bogus"])
def test_without_a_loadable_backend_the_env_simulates_and_rendering_says_why(mujoco_gl):
    if not opengl.screen_backend(mujoco_gl):
        pytest.skip(f"MUJOCO_GL={mujoco_gl} loads here")
    env = {k: v for k, v in os.environ.items() if k != "PYOPENGL_PLATFORM"}
    code = ("import ifc_bench.envs as envs, numpy as np\n"
            "from ifc_bench.envs.slider import SliderEnv\n"
            "e = SliderEnv(render_mode='rgb_array')\n"
            "e.reset(seed=0)\n"
            "print(e.step(np.zeros(2))[0].shape)\n"
            "try:\n"
            "    e.render()\n"
            "except envs.RenderingUnavailableError as err:\n"
            "    print(err.summary)\n")
    done = subprocess.run([sys.executable, "-c", code], env={**env, "MUJOCO_GL": mujoco_gl},
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    shape, summary = done.stdout.splitlines()
    assert shape == "(4,)"
    assert summary.startswith(f"could not create an OpenGL context to render (MUJOCO_GL="
                              f"'{mujoco_gl}' in this process: ")
