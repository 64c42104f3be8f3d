"""MuJoCo videos of the demonstrator and every imitator on the same task and start, overlaid."""

from __future__ import annotations

import io
from pathlib import Path

from PIL import Image

from ifc_bench.envs import render_overlay, write_video

from ..body import cost_symbol
from ..files import atomic_write
from ..paper import METHODS
from ..plotting import METHOD_LABELS
from .frame_panel import FramePanel
from .results_dir import ResultsDir

__all__ = ["VIDEO_COLORS", "video_names", "make_videos", "write_poster"]

VIDEO_COLORS = {"demonstrator": ("black", (0.05, 0.05, 0.05)),
                "flat": ("green", (0.17, 0.63, 0.17)),
                "flat_roughness": ("olive", (0.74, 0.74, 0.13)),
                "from_coefficients": ("orange", (1.0, 0.5, 0.05)),
                "full": ("purple", (0.58, 0.4, 0.74)),
                "oracle": ("red", (0.84, 0.15, 0.16)),
                "behavior_cloning": ("blue", (0.12, 0.47, 0.71))}
"""Agent → (colour name, RGB) of its mass and trail: matplotlib's tab palette, and black for
the demonstrator."""

_WHERE = {"same_start": "the demonstrator's start", "new_start": "a new start"}


def video_names(n_tasks):
    """(stem, task, start kind, title) of every video, in order: same starts, then new ones."""
    return [(f"task{j}_{kind}", j, kind, f"Example task {j + 1} from {where}")
            for kind, where in _WHERE.items() for j in range(n_tasks)]


def existing_videos(out, n_tasks):
    """(title, mp4 name, poster png name) of the videos present in ``out``."""
    out = Path(out)
    return [(title, f"{stem}.mp4", f"{stem}.png") for stem, _, _, title in video_names(n_tasks)
            if (out / f"{stem}.mp4").is_file() and (out / f"{stem}.png").is_file()]


def write_poster(path, frame):
    """A frame as a PNG, written atomically (Pillow writes no timestamp: same frame, same bytes)."""
    buffer = io.BytesIO()
    Image.fromarray(frame).save(buffer, format="PNG", optimize=True)
    atomic_write(path, lambda f: f.write(buffer.getvalue()))


def make_videos(results_dir, out_dir=None, *, max_videos=8, width=480, height=480,
                visual="fast", stems=None):
    """Render up to ``max_videos`` overlay videos, an MP4 and a still PNG poster (its last
    frame) each; with ``stems``, those of them only (``video_names``). ``results_dir``: a
    folder, or its ``ResultsDir``.

    Each frame shows the true cost map on the floor (the figures' colours: blue low, red
    high), each method's mass and trail in its colour, the demonstrator's trail in black
    and its mass as a black ring, both on top, and beside it a panel with the title, the
    time and the legend.

    Returns the list of paths written.
    """
    res = results_dir if isinstance(results_dir, ResultsDir) else ResultsDir(results_dir)
    out = Path(out_dir) if out_dir is not None else res.path
    out.mkdir(parents=True, exist_ok=True)
    n_tasks = len(res.example("beta"))
    dt = res.dataset.dt
    # The demonstrator last, so that its trail is drawn over the imitators'; its mass is
    # invisible (alpha 0): the ring marks it, and would hide no imitator's mass.
    agents = [*METHODS, "demonstrator"]
    colors = [VIDEO_COLORS[a][1] for a in METHODS] + [(*VIDEO_COLORS["demonstrator"][1], 0.0)]
    entries = [("demonstrator", VIDEO_COLORS["demonstrator"][1])] + [(METHOD_LABELS[a], VIDEO_COLORS[a][1])
                                               for a in METHODS]
    made = []
    for stem, task, kind, _ in video_names(n_tasks)[:max_videos]:
        if stems is not None and stem not in stems:
            continue
        if kind == "same_start":
            paths = [res.example(a, "same_start")[task] for a in agents]
        else:
            paths = [res.example(a, "new_start")[task][0] for a in agents]
        n_frames = max(len(p) for p in paths)
        panel = FramePanel([f"Example task {task + 1}", f"from {_WHERE[kind]}"], entries,
                           dt=dt, n_frames=n_frames, height=height,
                           cost=cost_symbol(res.dataset.body))
        scenes = render_overlay(paths, colors, beta=res.example("beta")[task],
                                features=res.task_features, width=width, height=height,
                                visual=visual, body=res.dataset.body)
        last = []

        def frames(scenes=scenes, demonstrator=res.to_task(paths[-1]), panel=panel, last=last):
            for t, scene in enumerate(scenes):
                frame = panel.compose(scene, t, demonstrator[min(t, len(demonstrator) - 1)])
                last[:] = [frame]
                yield frame

        mp4 = out / f"{stem}.mp4"
        write_video(mp4, frames(), fps=round(1.0 / dt))
        write_poster(out / f"{stem}.png", last[0])
        made += [mp4, out / f"{stem}.png"]
    return made
