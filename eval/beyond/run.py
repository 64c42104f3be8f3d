"""One experiment beyond the paper run on a reproduction's folder: section, figure, results.json."""

from __future__ import annotations

import dataclasses

from ..files import DatasetError, finite_json
from ..output import update_json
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
    if rep.dataset.body != "slider":  # they re-record and re-run on the slider's Body
        raise DatasetError(f"{rep.path}: recorded on the {rep.dataset.body}; the experiments "
                           f"beyond the paper run on the slider only (ifc-bench reproduce "
                           f"--body slider)")
    say = progress or (lambda message: None)
    entry = SECTIONS[name]
    section = entry.run(rep, quick=quick, progress=say)
    section = finite_json({**section, "config": dataclasses.asdict(rep.config),
                           "quick": bool(quick)})
    entry.plot(section, rep.path / entry.figure)
    # Merged into results.json as it is now, under the folder's lock: other sections may
    # have finished while this one ran.
    update_json(rep.results_path, lambda results: results.setdefault("beyond", {}).update(
        {name: section}))
    return section
