"""report.md and report.html written beside results.json, linking the figures and videos present."""

from __future__ import annotations

from pathlib import Path

from ..beyond import SECTIONS
from ..files import atomic_write
from ..paper import N_EXAMPLES
from .document import render_html, render_markdown
from .figures import BODY_FIGURES, FIGURES
from .videos import existing_videos

__all__ = ["write_report"]


def write_report(out, results):
    """Write report.md and report.html into ``out``, with every figure and video found there."""
    out = Path(out)
    n_tasks = min(N_EXAMPLES, results["config"]["n_test"])
    titles = [*FIGURES.items(), *BODY_FIGURES.items(),
              *((s.figure, s.title) for s in SECTIONS.values())]
    figures = [(title, name) for name, title in titles if (out / name).is_file()]
    videos = existing_videos(out, n_tasks)
    markdown = render_markdown(results, figures, videos)
    page = render_html(results, figures, videos)
    atomic_write(out / "report.md", lambda f: f.write(markdown.encode()))
    atomic_write(out / "report.html", lambda f: f.write(page.encode()))
