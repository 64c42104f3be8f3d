"""A reproduction's results folder as the experiments beyond the paper read it."""

from __future__ import annotations

import functools
from pathlib import Path

from ..dataset import DemoDataset, load_dataset
from ..files import DatasetError, check_not_a_file
from ..models import load_models
from ..paper import load_report_results

__all__ = ["Reproduction"]


class Reproduction:
    """The results folder of an ``ifc-bench reproduce`` run: its results, config and data.

    results.json is checked on opening, every field the report reads
    (``paper.load_report_results``); the dataset and the models
    are read on first use. Each bad file is a ``DatasetError`` that names it.
    """

    def __init__(self, results_dir):
        self.path = Path(results_dir)
        self.results_path = self.path / "results.json"
        check_not_a_file(self.path)
        if not self.results_path.is_file():
            raise DatasetError(f"{self.results_path}: missing; run 'ifc-bench reproduce --out "
                               f"{self.path}' first")
        self.results, self.config = load_report_results(self.results_path)

    @functools.cached_property
    def dataset(self) -> DemoDataset:
        """demos.npz, the training demonstrations."""
        return load_dataset(self.path / "demos.npz")

    def models(self):
        """models.npz, the fitted dictionaries of every noise level."""
        return load_models(self.path / "models.npz", self.config, self.dataset)
