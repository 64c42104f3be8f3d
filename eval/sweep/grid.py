"""A sweep's grid: its cells (one record → fit → evaluate run each) and the axes they span."""

from __future__ import annotations

import dataclasses
import itertools

from ifc_bench.envs.bodies import BODIES

from ..config import LEAST_SQUARES, Config

__all__ = ["AXES", "DEFAULT_BODY", "Cell", "Grid", "stored_grid", "product_grid", "star_grid"]

AXES = ("seed", "body", "noise", "n_train", "n_steps", "n_components")
"""The axes a sweep varies: each is a field of ``Cell``; ``body`` is categorical."""
DEFAULT_BODY = "slider"


@dataclasses.dataclass(frozen=True)
class Cell:
    """One run of the paper's protocol at one noise level: its axes, then the fixed sizes."""

    seed: int
    noise: float
    """The observation-noise level, state units (the run's only level, index 0)."""
    n_train: int
    n_steps: int
    n_components: int
    body: str = DEFAULT_BODY
    """The body the cell records and imitates on (``envs.bodies.BODIES``)."""
    n_test: int = Config.n_test
    n_new_starts: int = Config.n_new_starts
    n_init: int = Config.n_init
    position_noise: tuple = Config.position_noise
    """The noise models the cost methods choose from (``Config.position_noise``)."""
    sparse: bool = Config.sparse
    """Whether the full learner also tries its sparse model (``Config.sparse``)."""

    def config(self) -> Config:
        """The reproduction's Config this cell runs (one noise level)."""
        return Config(seed=self.seed, noise_levels=(float(self.noise),), n_train=self.n_train,
                      n_steps=self.n_steps, n_components=self.n_components, n_test=self.n_test,
                      n_new_starts=self.n_new_starts, n_init=self.n_init,
                      position_noise=tuple(float(r) for r in self.position_noise),
                      sparse=self.sparse)

    def __post_init__(self):
        if self.body not in BODIES:
            raise ValueError(f"body: expected one of {sorted(BODIES)}, got {self.body!r}")

    @property
    def key(self) -> str:
        """The cell's file name stem, unique in its grid (the fixed sizes are the grid's); a
        slider cell's has no body prefix, as before bodies were an axis."""
        body = "" if self.body == DEFAULT_BODY else f"{self.body}-"
        return (f"{body}seed{self.seed}-noise{float(self.noise)!r}-N{self.n_train}"
                f"-T{self.n_steps}-K{self.n_components}")

    def group(self) -> tuple:
        """The cell's values on every axis but the seed: cells averaged over seeds."""
        return tuple(getattr(self, axis) for axis in AXES if axis != "seed")

    def as_dict(self) -> dict:
        return {**dataclasses.asdict(self), "noise": float(self.noise),
                "position_noise": [float(r) for r in self.position_noise]}

    @staticmethod
    def stored(record: dict) -> dict:
        """A cell's dict as stored: one written before bodies were an axis is the slider's,
        one written before noise models were a setting used least squares, one written
        before ``--sparse`` no sparse model."""
        return {"body": DEFAULT_BODY, "position_noise": list(LEAST_SQUARES), "sparse": False,
                **record}


def stored_grid(record: dict) -> dict:
    """grid.json as ``Grid.as_dict`` now writes it: a grid stored before bodies were an axis
    is the slider's."""
    return {**record, "base": {"body": DEFAULT_BODY, **record["base"]},
            "cells": [Cell.stored(cell) for cell in record["cells"]]}


@dataclasses.dataclass(frozen=True)
class Grid:
    """The cells of a sweep, in order, and each axis's base value (where figures hold it)."""

    cells: tuple
    base: dict
    """Axis → the value each figure's panel holds the other axes at."""
    preset: str | None = None
    curves: dict | None = None
    """Axis → its values, for a grid of curves through ``base`` (``star_grid``); None for
    a product, whose every value of an axis is on its curve."""

    def __post_init__(self):
        keys = [cell.key for cell in self.cells]
        if len(set(keys)) != len(keys):
            raise ValueError(f"cells: expected distinct cells, got {len(keys)} with "
                             f"{len(set(keys))} distinct")
        if not keys:
            raise ValueError("cells: expected at least one cell, got none")
        if "body" not in self.base:  # a base point names its body, the first cell's by default
            object.__setattr__(self, "base", {"body": self.cells[0].body, **self.base})

    def axis_values(self) -> dict:
        """Axis → its sorted distinct values over the cells (bodies by name)."""
        return {axis: sorted({getattr(c, axis) for c in self.cells}) for axis in AXES}

    def as_dict(self) -> dict:
        """What grid.json stores: a folder holds the cells of one grid only."""
        curves = None if self.curves is None else {
            axis: list(values) for axis, values in self.curves.items()}
        return {"preset": self.preset, "base": dict(self.base), "curves": curves,
                "cells": [cell.as_dict() for cell in self.cells]}


def _check_k(n_train, n_components):
    if n_components >= n_train:
        raise ValueError(f"--n-components: expected K < N for every cell (K to fit, one at "
                         f"least held out), got K = {n_components} with N = {n_train}")


def product_grid(seeds, noise, n_train, n_steps, n_components, bodies=(DEFAULT_BODY,),
                 **sizes) -> Grid:
    """Every combination of the axes' values; ``sizes``: Cell's fixed fields (n_test, ...)."""
    cells = []
    for s, body, sigma, n, t, k in itertools.product(seeds, bodies, noise, n_train, n_steps,
                                                      n_components):
        _check_k(n, k)
        cells.append(Cell(seed=s, body=body, noise=float(sigma), n_train=n, n_steps=t,
                          n_components=k, **sizes))
    base = {"body": bodies[0], "noise": float(noise[0]), "n_train": n_train[0],
            "n_steps": n_steps[0], "n_components": n_components[0]}
    return Grid(tuple(cells), base)


def star_grid(seeds, axes, base, preset=None, bodies=(DEFAULT_BODY,), **sizes) -> Grid:
    """Curves through one base point: each axis of ``axes`` varied alone, the others at
    ``base`` (robustness's design), on each of ``bodies``; a cell on several curves runs
    once."""
    cells, seen = [], set()
    for body in bodies:
        for axis, values in axes.items():
            for value in values:
                point = {**base, axis: value}
                k = min(point["n_components"], point["n_train"])
                for seed in seeds:
                    cell = Cell(seed=seed, body=body, noise=float(point["noise"]),
                                n_train=point["n_train"], n_steps=point["n_steps"],
                                n_components=k, **sizes)
                    if cell.key not in seen:
                        seen.add(cell.key)
                        cells.append(cell)
    return Grid(tuple(cells), {"body": bodies[0], **base}, preset, dict(axes))
