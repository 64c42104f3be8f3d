"""One experiment beyond the paper run on a reproduction's folder: section, figure, results.json."""

from __future__ import annotations

import dataclasses

from ..files import finite_json, write_json_atomic
from . import SECTIONS
from .source import Reproduction

__all__ = ["run_section"]


def run_section(name, results_dir, quick=False, progress=None):
    """Run experiment ``name`` on the reproduction in ``results_dir``; returns its section.

    The reproduction's configuration (seed, sizes) is read from its results.json; ``quick``
    shrinks the experiment itself (fewer K, seeds, points, initializations) for tests.
    """
    if name not in SECTIONS:
        raise ValueError(f"name: expected one of {list(SECTIONS)}, got {name!r}")
    rep = Reproduction(results_dir)
    say = progress or (lambda message: None)
    entry = SECTIONS[name]
    section = entry.run(rep, quick=quick, progress=say)
    section = finite_json({**section, "config": dataclasses.asdict(rep.config),
                           "quick": bool(quick)})
    entry.plot(section, rep.path / entry.figure)
    rep.results.setdefault("beyond", {})[name] = section
    write_json_atomic(rep.results_path, rep.results)
    return section
