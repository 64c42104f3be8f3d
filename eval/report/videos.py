"""MuJoCo videos of the demonstrator and every imitator on the same task and start, overlaid."""

from __future__ import annotations

from pathlib import Path

from ifc_bench.envs import render_overlay, write_video

from ..paper import METHODS
from ..plotting import METHOD_LABELS
from .results_dir import ResultsDir

__all__ = ["VIDEO_COLORS", "video_names", "make_videos"]

VIDEO_COLORS = {"demonstrator": ("black", (0.05, 0.05, 0.05)),
                "flat": ("green", (0.17, 0.63, 0.17)),
                "flat_roughness": ("olive", (0.74, 0.74, 0.13)),
                "from_coefficients": ("orange", (1.0, 0.5, 0.05)),
                "full": ("purple", (0.58, 0.4, 0.74)),
                "oracle": ("red", (0.84, 0.15, 0.16)),
                "behavior_cloning": ("blue", (0.12, 0.47, 0.71))}
"""Agent → (colour name, RGB) of its mass and trail: matplotlib's tab palette, and black for
the demonstrator."""

_LEGEND = ", ".join(f"{METHOD_LABELS.get(agent, agent)} ({name})"
                    for agent, (name, _) in VIDEO_COLORS.items())


def video_names(n_tasks):
    """(stem, task, start kind, title) of every video, in order: same starts, then new ones."""
    names = []
    for kind, where in (("same_start", "the demonstrator's start"), ("new_start", "a new start")):
        names += [(f"task{j}_{kind}", j, kind, f"Example task {j + 1} from {where}: {_LEGEND}")
                  for j in range(n_tasks)]
    return names


def existing_videos(out, n_tasks):
    """(title, mp4 name, gif name) of the videos present in ``out``."""
    out = Path(out)
    return [(title, f"{stem}.mp4", f"{stem}.gif") for stem, _, _, title in video_names(n_tasks)
            if (out / f"{stem}.mp4").is_file() and (out / f"{stem}.gif").is_file()]


def make_videos(results_dir, out_dir=None, *, max_videos=8, width=480, height=480,
                visual="fast"):
    """Render up to ``max_videos`` overlay videos (MP4, and a half-size GIF preview each).

    Each shows the true cost map on the floor, the demonstrator's mass (black) and each
    method's mass in its colour, with trails, from the same start.

    Returns the list of paths written.
    """
    res = ResultsDir(results_dir)
    out = Path(out_dir) if out_dir is not None else res.path
    out.mkdir(parents=True, exist_ok=True)
    n_tasks = len(res.example("beta"))
    fps = round(1.0 / res.dataset.dt)
    agents = ["demonstrator", *METHODS]
    colors = [VIDEO_COLORS[a][1] for a in agents]
    made = []
    for stem, task, kind, _ in video_names(n_tasks)[:max_videos]:
        if kind == "same_start":
            paths = [res.example(a, "same_start")[task] for a in agents]
        else:
            paths = [res.example(a, "new_start")[task][0] for a in agents]
        beta = res.example("beta")[task]
        mp4 = out / f"{stem}.mp4"
        write_video(mp4, render_overlay(paths, colors, beta=beta,
                                        features=res.task_features, width=width, height=height,
                                        visual=visual, body=res.dataset.body), fps=fps)
        # The GIF preview: half size, every other frame.
        frames = render_overlay([p[::2] for p in paths], colors, beta=beta,
                                features=res.task_features, width=width // 4 * 2,
                                height=height // 4 * 2, visual=visual, body=res.dataset.body)
        write_video(out / f"{stem}.gif", frames, fps=max(1, fps // 2))
        made += [mp4, out / f"{stem}.gif"]
    return made

