"""A sweep's cells summarized over seeds: sweep.json's groups, each mean with its 95% interval."""

from __future__ import annotations

from ..files import finite_json
from ..paper import METHODS, STAND_STILL
from ..paper.targets import targets
from ..stats import t_interval
from .grid import AXES, Grid

__all__ = ["METRICS", "SWEEP_SCHEMA", "aggregate", "along"]

SWEEP_SCHEMA = "ifc-bench sweep 1"
METRICS = ("field_error", "new_start_rel_l2")
"""The per-cell means that are averaged over seeds: 4.2's policy-field error and new-start
rel L2, each the mean over the cell's test tasks."""


def _band(values):
    """Mean over seeds and 95% t-interval (``stats.t_interval``); None if a value is missing
    (non-finite in its cell)."""
    if any(v is None for v in values):
        return {"mean": None, "ci95": [None, None], "per_seed": values}
    mean, low, high = t_interval(values)
    return {"mean": mean, "ci95": [low, high], "per_seed": values}


def aggregate(grid: Grid, records: dict, failed=()) -> dict:
    """sweep.json: per group of cells equal but for the seed, each metric's mean over the
    seeds whose cell completed, its interval and the per-seed values (in ``seeds`` order),
    and at issue 10's noise levels its targets, seed by seed (``paper.targets``).

    ``records``: key → cell record (``cell.CELL_SCHEMA``); ``failed``: the failed keys.
    """
    groups = {}
    for cell in grid.cells:
        if cell.key in records:
            groups.setdefault(cell.group(), []).append(cell)
    out_groups = []
    for group, cells in groups.items():
        cells = sorted(cells, key=lambda c: c.seed)
        results = [records[c.key]["result"] for c in cells]
        entry = {axis: value for axis, value in zip((a for a in AXES if a != "seed"), group)}
        entry["seeds"] = [c.seed for c in cells]
        for metric in METRICS:
            entry[metric] = {m: _band([r[metric][m] for r in results])
                             for m in (*METHODS, STAND_STILL)}
        entry["targets"] = targets(entry["noise"], [r["ratios"] for r in results])
        out_groups.append(entry)
    ratios = grid.cells[0].as_dict()["position_noise"] if grid.cells else [0.0]
    return finite_json({"schema": SWEEP_SCHEMA, "preset": grid.preset, "base": grid.base,
                        "curves": grid.as_dict()["curves"], "position_noise": ratios,
                        "axes": grid.axis_values(), "n_cells": len(grid.cells),
                        "n_completed": len(records), "failed": sorted(failed),
                        "methods": [*METHODS, STAND_STILL], "groups": out_groups})


def along(sweep: dict, axis: str, body=None) -> list:
    """The groups on ``axis``'s curve: every other axis at the sweep's base (the body at
    ``body`` if given), sorted by it."""
    base = {**sweep["base"], **({} if body is None else {"body": body})}
    others = [a for a in AXES if a not in ("seed", axis)]

    def on_curve(group):
        return all(group[a] == base[a] or (a == "n_components" and group[a] ==
                   min(base[a], group["n_train"])) for a in others)
    values = (sweep.get("curves") or {}).get(axis)
    return sorted((g for g in sweep["groups"] if on_curve(g)
                   and (values is None or g[axis] in values)), key=lambda g: g[axis])
