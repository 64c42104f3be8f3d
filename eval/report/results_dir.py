"""A results folder as the figures and videos read it: every file checked once, on opening."""

from __future__ import annotations

import json
from pathlib import Path

from ifc import CostFunction

from ..dataset import load_dataset
from ..files import DatasetError, read_npz
from ..paper import error_key, example_key

__all__ = ["ResultsDir"]

_RESOLUTION = 80


class ResultsDir:
    """The files of a results directory, each checked on opening."""

    REQUIRED = {"demos.npz": "ifc-bench record", "models.npz": "ifc-bench fit",
                "samples.npz": "ifc-bench evaluate", "results.json": "ifc-bench evaluate"}

    def __init__(self, path):
        self.path = Path(path)
        missing = [f"{name} (made by '{cmd}')" for name, cmd in self.REQUIRED.items()
                   if not (self.path / name).is_file()]
        if missing:
            raise DatasetError(f"{self.path}: missing {', '.join(missing)}; run "
                               f"'ifc-bench reproduce --out {self.path}' to make them all")
        self.dataset = load_dataset(self.path / "demos.npz")
        self.features = self.dataset.make_features()
        self.samples = read_npz(self.path / "samples.npz", "samples", "ifc-bench evaluate")
        self.models = read_npz(self.path / "models.npz", "models", "ifc-bench fit")
        try:
            self.results = json.loads((self.path / "results.json").read_text())
        except (OSError, ValueError) as exc:
            raise DatasetError(f"{self.path / 'results.json'}: unreadable ({exc}); run "
                               f"'ifc-bench evaluate' again") from None
        for key in (example_key("beta"), example_key("demonstrator", "same_start"),
                    error_key(0, "4.2", "flat", "new_start", metric="rel_l2")):
            if key not in self.samples:
                raise DatasetError(f"{self.path / 'samples.npz'}: missing {key!r}; run "
                                   f"'ifc-bench evaluate' again")

    def example(self, *path):
        """The example array ``samples.example_key(*path)``."""
        return self.samples[example_key(*path)]

    def cost_map(self, beta):
        """Cost on a grid over [0, 1]², (res, res) indexed [iy, ix]."""
        return CostFunction(self.features, beta).grid_values(_RESOLUTION)
