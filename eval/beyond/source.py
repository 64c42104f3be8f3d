"""A reproduction's results folder as the experiments beyond the paper read it."""

from __future__ import annotations

import functools
import json
from pathlib import Path

from ..config import Config
from ..dataset import DemoDataset, load_dataset
from ..files import DatasetError
from ..models import load_models

__all__ = ["Reproduction"]


class Reproduction:
    """The results folder of an ``ifc-bench reproduce`` run: its results, config and data.

    The dataset and the models are read on first use, each with a ``DatasetError`` that
    names the file.
    """

    def __init__(self, results_dir):
        self.path = Path(results_dir)
        self.results_path = self.path / "results.json"
        if not self.results_path.is_file():
            raise DatasetError(f"{self.results_path}: missing; run 'ifc-bench reproduce --out "
                               f"{self.path}' first")
        try:
            self.results = json.loads(self.results_path.read_text())
            self.config = Config(**{**self.results["config"],
                                    "noise_levels": tuple(self.results["config"]["noise_levels"])})
        except (ValueError, KeyError, TypeError) as exc:
            raise DatasetError(f"{self.results_path}: not an ifc-bench results file ({exc!r}); "
                               f"run 'ifc-bench reproduce --out {self.path}' again") from None

    @functools.cached_property
    def dataset(self) -> DemoDataset:
        """demos.npz, the training demonstrations."""
        return load_dataset(self.path / "demos.npz")

    def models(self):
        """models.npz, the fitted dictionaries of every noise level."""
        return load_models(self.path / "models.npz", self.config, self.dataset)
