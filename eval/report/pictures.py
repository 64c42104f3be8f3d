"""The figures and videos of a results folder, drawn here and, given a second core, in a
process beside this one.

Each picture is drawn alone from the folder's files, so the split changes no byte of any
of them. The process beside imports its libraries first (2.5 s on the second machine of the
README, while this one draws), so it takes the dictionaries' figure and the later half of
the videos, and this process the other figures and the earlier half: measured there, the
figures take 1.1–2.2 s each and a video 2.6 s.
"""

from __future__ import annotations

from ..processes import beside
from .figures import figure_names, make_figures
from .results_dir import ResultsDir
from .videos import make_videos, video_names

__all__ = ["make_pictures"]


def _draw(results_dir, figures, videos, max_videos):
    """``figures`` (file names) and ``videos`` (stems) drawn from ``results_dir`` (a folder,
    or its ``ResultsDir``) into it: (figure paths, video and poster paths)."""
    res = results_dir if isinstance(results_dir, ResultsDir) else ResultsDir(results_dir)
    drawn = make_figures(res, names=figures) if figures else []
    made = make_videos(res, max_videos=max_videos, stems=videos) if videos else []
    return drawn, made


def make_pictures(results_dir, *, figures=True, videos=True, max_videos=8, processes=1):
    """Draw ``make_figures``' figures (if ``figures``) and up to ``max_videos`` of
    ``make_videos``' videos (if ``videos``) into ``results_dir``, in ``processes`` (1 or 2;
    1 if there is one picture).

    Returns (figure paths, video and poster paths), each in the order one process writes
    them.
    """
    res = ResultsDir(results_dir)
    names = figure_names(res) if figures else []
    stems = ([stem for stem, *_ in video_names(len(res.example("beta")))[:max_videos]]
             if videos else [])
    if processes < 2 or len(names) + len(stems) < 2:
        return _draw(res, names, stems, max_videos)
    later = len(stems) // 2
    here_names, there_names = names[1:], names[:1]
    here_stems, there_stems = stems[:len(stems) - later], stems[len(stems) - later:]
    with beside(_draw, (res.path, there_names, there_stems, max_videos)) as result:
        here = _draw(res, here_names, here_stems, max_videos)
        there = result()
    order = {name: i for i, name in enumerate(names)}
    drawn = sorted(here[0] + there[0], key=lambda path: order[path.name])
    return drawn, here[1] + there[1]
