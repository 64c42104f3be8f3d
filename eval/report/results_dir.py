"""A results folder as the figures and videos read it: every file checked once, on opening."""

from __future__ import annotations

from pathlib import Path

from ifc_bench.ifc import CostFunction, RBFFeatures

from ..dataset import load_dataset
from ..files import DatasetError, check_not_a_file
from ..models import DICTIONARIES, load_models, model_key
from ..paper import example_key, load_report_results, load_samples

__all__ = ["ResultsDir"]

_RESOLUTION = 80


class ResultsDir:
    """The files of a results directory, each checked on opening by its kind's validator."""

    REQUIRED = {"demos.npz": "ifc-bench record", "models.npz": "ifc-bench fit",
                "samples.npz": "ifc-bench evaluate", "results.json": "ifc-bench evaluate"}

    def __init__(self, path):
        self.path = Path(path)
        check_not_a_file(self.path)
        missing = [f"{name} (made by '{cmd}')" for name, cmd in self.REQUIRED.items()
                   if not (self.path / name).is_file()]
        if missing:
            raise DatasetError(f"{self.path}: missing {', '.join(missing)}; run "
                               f"'ifc-bench reproduce --out {self.path}' to make them all")
        self.results, self.config = load_report_results(self.path / "results.json")
        self.dataset = load_dataset(self.path / "demos.npz")
        self.features = self.dataset.make_features()
        self.task_features = RBFFeatures(**self.dataset.features)  # the cost maps' box
        fitted = load_models(self.path / "models.npz", self.config, self.dataset)
        self.models = {model_key(i, name): level[name]
                       for i, level in enumerate(fitted) for name in DICTIONARIES}
        self.samples = load_samples(self.path / "samples.npz", self.config, self.dataset)

    def example(self, *path):
        """The example array ``samples.example_key(*path)``."""
        return self.samples[example_key(*path)]

    def trajectory(self, *path):
        """An example trajectory in the task box: the positions (..., T + 1, 2) of
        ``example(*path)``, the arm's mapped to its hand (``to_task``)."""
        return self.to_task(self.example(*path))

    def to_task(self, q):
        """Joint states (..., 2) as task-box points: the slider's as they are, the arm's hand."""
        forward = getattr(self.features, "forward", None)
        return q if forward is None else forward(q)

    def cost_map(self, beta):
        """Cost on a grid over the task box [0, 1]², (res, res) indexed [iy, ix]."""
        return CostFunction(self.task_features, beta).grid_values(_RESOLUTION)
