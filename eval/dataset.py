"""Demonstration datasets: one versioned .npz schema, written atomically, validated on load."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np

from ifc import RBFFeatures, Trajectory, unexplained

from .files import DatasetError, atomic_write, read_npz

__all__ = ["SCHEMA_VERSION", "DatasetError", "DemoDataset", "save_dataset", "load_dataset"]

SCHEMA_VERSION = 1


@dataclasses.dataclass(frozen=True)
class DemoDataset:
    """N demonstrations of T transitions each, recorded from the MuJoCo body."""

    positions: np.ndarray
    """Joint positions q_0..q_T, shape (N, T + 1, 2)."""
    commands: np.ndarray
    """Velocity commands sent (after clipping to ctrlrange), shape (N, T, 2)."""
    limit: np.ndarray
    """A joint limit was active during the transition, bool, shape (N, T)."""
    clipped: np.ndarray
    """The demonstrator's command was clipped to ctrlrange, bool, shape (N, T)."""
    coefficients: np.ndarray
    """True mixing coefficients a_i, shape (N, K)."""
    dictionary: np.ndarray
    """The demonstrator's dictionary D, shape (F, K)."""
    lam: float
    """The policy gain λ (eq. 1)."""
    dt: float
    """The control period δt, in seconds."""
    features: dict
    """RBFFeatures arguments: grid, sigma, low, high."""
    meta: dict
    """env_id, seed, primitive names, package versions and anything else, JSON-serializable."""

    def __post_init__(self):
        n, t1, s = np.shape(self.positions)
        expect = {"commands": (n, t1 - 1, s), "limit": (n, t1 - 1), "clipped": (n, t1 - 1),
                  "coefficients": (n, np.shape(self.dictionary)[1])}
        for name, shape in expect.items():
            if np.shape(getattr(self, name)) != shape:
                raise DatasetError(f"{name}: expected shape {shape} to match positions "
                                   f"{np.shape(self.positions)}, got {np.shape(getattr(self, name))}")
        for name in ("positions", "commands", "coefficients", "dictionary"):
            if not np.all(np.isfinite(getattr(self, name))):
                raise DatasetError(f"{name}: expected finite values, got non-finite entries")
        for name in ("limit", "clipped"):
            if np.asarray(getattr(self, name)).dtype != bool:
                raise DatasetError(f"{name}: expected bool, got {np.asarray(getattr(self, name)).dtype}")
        if not (np.isfinite(self.lam) and self.lam > 0 and np.isfinite(self.dt) and self.dt > 0):
            raise DatasetError(f"lam, dt: expected finite values > 0, got {self.lam}, {self.dt}")
        if np.shape(self.dictionary)[0] != self.make_features().n_features:
            raise DatasetError(f"dictionary: expected {self.make_features().n_features} rows "
                               f"for features {self.features}, got {np.shape(self.dictionary)}")

    def __len__(self):
        return self.positions.shape[0]

    @property
    def mask(self):
        """Transitions eq. 1 cannot explain (``ifc.unexplained``): bool (N, T)."""
        return unexplained(self.limit, self.clipped)

    def make_features(self):
        """The RBFFeatures the dictionary is expressed on."""
        return RBFFeatures(**self.features)

    def trajectory(self, i, positions=None):
        """Demonstration i as an ifc.Trajectory (optionally with replaced positions)."""
        return Trajectory(self.positions[i] if positions is None else positions,
                          self.commands[i], self.mask[i], self.dt)


_ARRAYS = ("positions", "commands", "limit", "clipped", "coefficients", "dictionary")


def save_dataset(path, dataset: DemoDataset):
    """Write ``dataset`` to ``path`` (.npz): to a temporary file first, then renamed."""
    header = {"schema_version": SCHEMA_VERSION, "lam": dataset.lam, "dt": dataset.dt,
              "features": _jsonable(dataset.features), "meta": dataset.meta}
    return atomic_write(path, lambda f: np.savez(
        f, header=np.array(json.dumps(header, sort_keys=True)),
        **{name: getattr(dataset, name) for name in _ARRAYS}))


def load_dataset(path) -> DemoDataset:
    """Read and validate a dataset written by ``save_dataset``; DatasetError says what is wrong."""
    path = Path(path)
    contents = read_npz(path, "dataset", "ifc-bench record")
    if "header" not in contents:
        raise DatasetError(f"{path}: not an ifc-bench dataset (no 'header' entry)")
    try:
        header = json.loads(str(contents["header"]))
    except json.JSONDecodeError as exc:
        raise DatasetError(f"{path}: corrupt header ({exc})") from None
    version = header.get("schema_version") if isinstance(header, dict) else None
    if version != SCHEMA_VERSION:
        raise DatasetError(f"{path}: schema version {version!r}, expected {SCHEMA_VERSION}")
    missing = [name for name in _ARRAYS if name not in contents]
    missing += [k for k in ("lam", "dt", "features", "meta") if k not in header]
    if missing:
        raise DatasetError(f"{path}: missing entries {missing}")
    try:
        features = dict(header["features"])
        features["grid"] = tuple(features["grid"])
        return DemoDataset(**{name: contents[name] for name in _ARRAYS},
                           lam=float(header["lam"]), dt=float(header["dt"]),
                           features=features, meta=dict(header["meta"]))
    except (DatasetError, ValueError, TypeError, KeyError) as exc:
        raise DatasetError(f"{path}: {exc}") from None


def _jsonable(value):
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, (tuple, list, np.ndarray)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value
