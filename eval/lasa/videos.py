"""Videos of a few held-out shapes on the MuJoCo slider: the human and the imitators drawing."""

from __future__ import annotations

from ifc_bench.envs import render_overlay, write_video

from ..report.videos import write_poster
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
    Writes an MP4 and a still PNG poster, its last frame; returns the stems written."""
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
        last = []

        def frames(scenes=render_overlay(paths, colors, beta=beta, features=data.features,
                                         width=width, height=height), last=last):
            for frame in scenes:         # lazily: a whole video would not fit in memory
                last[:] = [frame]
                yield frame

        write_video(out / f"{stem}.mp4", frames(), fps=fps)
        write_poster(out / f"{stem}.png", last[0])
        made.append(stem)
    return made
