"""Videos of a few held-out shapes on the MuJoCo slider: the human and the imitators drawing."""

from __future__ import annotations

from ifc_bench.envs import render_overlay, write_video

from .figures import COLORS

__all__ = ["VIDEO_SHAPES", "video_stem", "make_videos"]

VIDEO_SHAPES = ("Angle", "Sine", "heee", "Worm")
"""The shapes rendered by default (those present)."""
AGENTS = ("human", "full", "flat", "behavior_cloning")


def video_stem(name):
    return f"lasa_{name}"


def make_videos(out, *, data, arrays, shapes=VIDEO_SHAPES, width=480, height=480):
    """For each shape: demonstration 1 was seen; the mass of demonstration 2 (black) and each
    imitator's from its start (a start it never saw), on the full learner's inferred cost.
    Writes an MP4 and a half-size GIF; returns the stems written."""
    fps = round(1.0 / data.trajectories[0][0].dt)
    colors = ["black"] + [COLORS[a] for a in AGENTS[1:]]
    made = []
    for name in shapes:
        if name not in data.names:
            continue
        human = data.trajectories[data.names.index(name)][1].positions
        paths = [human] + [arrays[name][f"{agent}/seen0"][0] for agent in AGENTS[1:]]
        beta = arrays[name]["full/beta0"]
        stem = video_stem(name)
        write_video(out / f"{stem}.mp4", render_overlay(paths, colors, beta=beta,
                                                        features=data.features, width=width,
                                                        height=height), fps=fps)
        write_video(out / f"{stem}.gif", render_overlay(
            [p[::2] for p in paths], colors, beta=beta, features=data.features,
            width=width // 4 * 2, height=height // 4 * 2), fps=max(1, fps // 2))
        made.append(stem)
    return made
