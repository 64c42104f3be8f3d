"""What a reader sees of a results folder: the figures, the videos, report.md and report.html."""

from .figures import FIGURES, make_figures
from .pictures import make_pictures
from .results_dir import ResultsDir
from .videos import make_videos
from .write import write_report

__all__ = ["FIGURES", "ResultsDir", "make_figures", "make_pictures", "make_videos",
           "write_report"]
