"""The experiments beyond the paper (its section 5): one module each, registered in one table.

Each module gives ``FIGURE`` and ``TITLE``, ``run(reproduction, quick, progress)`` → its
section of results.json, ``plot(section, path)`` and ``summary(section)`` → the report's
sentence. ``run_section`` reads a reproduction's folder, runs one, stores its section under
``results["beyond"][name]`` and draws its figure.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

from . import (identifiability, incremental, model_selection, online, regressions, robustness,
               seeds)

__all__ = ["Section", "SECTIONS", "summary_lines"]


@dataclasses.dataclass(frozen=True)
class Section:
    """One experiment beyond the paper, as the command, the figures and the report see it."""

    figure: str
    """The figure's file name in the results folder."""
    title: str
    """The report's heading and the figure's caption."""
    run: Callable
    """``run(reproduction, quick=False, progress=None)`` → the section (a JSON-able dict)."""
    plot: Callable
    """``plot(section, path)`` draws the figure."""
    summary: Callable
    """``summary(section)`` → the report's sentence, or None."""


SECTIONS = {
    "robustness": Section(robustness.FIGURE, robustness.TITLE, robustness.run,
                          robustness.plot_robustness, robustness.summary),
    "identifiability": Section(identifiability.FIGURE, identifiability.TITLE, identifiability.run,
                               identifiability.plot_identifiability, identifiability.summary),
    "model_selection": Section(model_selection.FIGURE, model_selection.TITLE, model_selection.run,
                               model_selection.plot_model_selection, model_selection.summary),
    "online": Section(online.FIGURE, online.TITLE, online.run, online.plot_online,
                      online.summary),
    "incremental": Section(incremental.FIGURE, incremental.TITLE, incremental.run,
                           incremental.plot_incremental, incremental.summary),
    "regressions": Section(regressions.FIGURE, regressions.TITLE, regressions.run,
                           regressions.plot_regressions, regressions.summary),
    "seeds": Section(seeds.FIGURE, seeds.TITLE, seeds.run, seeds.plot_seeds, seeds.summary),
}
"""Section name → its Section, in report order."""


def summary_lines(results):
    """(name, sentence) for each section present in ``results``, in report order."""
    beyond = results.get("beyond", {})
    lines = [(name, SECTIONS[name].summary(beyond[name])) for name in SECTIONS if name in beyond]
    return [(name, line) for name, line in lines if line is not None]
