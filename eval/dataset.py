"""Demonstration datasets: one versioned .npz schema, written atomically, validated on load."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from ifc_bench.envs.bodies import BODIES, SLIDER
from ifc_bench.ifc import RBFFeatures, Trajectory, unexplained

from .body import body_features, joint_range
from .files import DatasetError, atomic_write, read_npz, strict_json
from .schema import (Array, Value, check_arrays, expect_object, fail, position_range,
                     read_header)

__all__ = ["SCHEMA_VERSION", "DatasetError", "DemoDataset", "dataset_header", "save_dataset",
           "load_dataset", "dataset_from_contents"]

SCHEMA_VERSION = 1


@dataclasses.dataclass(frozen=True)
class DemoDataset:
    """N demonstrations of T transitions each, recorded from the MuJoCo body."""

    positions: np.ndarray
    """Joint positions q_0..q_T, shape (N, T + 1, 2) (the arm's joint angles, rad)."""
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
    body: str = SLIDER.name
    """The body recorded on (``envs.bodies``): ``"slider"`` or ``"arm"``."""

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
        if self.body not in BODIES:
            raise DatasetError(f"body: expected one of {sorted(BODIES)}, got {self.body!r}")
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
        """φ of the joint state: the RBFFeatures the dictionary is expressed on, composed with
        the arm's kinematics for the arm (``body_features``)."""
        return body_features(self.body, RBFFeatures(**self.features))

    def state_box(self) -> dict:
        """``{"low", "high"}`` of the states positions hold: the features' box on the slider,
        the joint ranges on the arm (``schema.position_range`` widens it)."""
        return self.features if self.body == SLIDER.name else joint_range(self.body)

    def trajectory(self, i, positions=None):
        """Demonstration i as an ifc.Trajectory (optionally with replaced positions)."""
        return Trajectory(self.positions[i] if positions is None else positions,
                          self.commands[i], self.mask[i], self.dt)


_ARRAYS = ("positions", "commands", "limit", "clipped", "coefficients", "dictionary")


def dataset_header(dataset: DemoDataset) -> dict:
    """The JSON header of ``dataset``: schema version, λ, δt, features and meta."""
    return {"schema_version": SCHEMA_VERSION, "lam": dataset.lam, "dt": dataset.dt,
            "features": _jsonable(dataset.features), "meta": dataset.meta,
            "body": dataset.body}


def save_dataset(path, dataset: DemoDataset):
    """Write ``dataset`` to ``path`` (.npz): to a temporary file first, then renamed."""
    header = dataset_header(dataset)
    text = strict_json(path, header, "header")
    return atomic_write(path, lambda f: np.savez(
        f, header=np.array(text), **{name: getattr(dataset, name) for name in _ARRAYS}))


def load_dataset(path) -> DemoDataset:
    """Read and validate a dataset written by ``save_dataset``; DatasetError says what is wrong."""
    path = Path(path)
    return dataset_from_contents(path, read_npz(path, "dataset", "ifc-bench record"))


def dataset_from_contents(path, contents) -> DemoDataset:
    """The DemoDataset of a demos.npz's entries (name → array: 'header' and the arrays),
    validated; ``path`` names the source in every DatasetError (a file, or 'minari:NAME')."""
    header = read_header(path, contents, "dataset", SCHEMA_VERSION, "ifc-bench record")
    expect_object(path, "header", header, ("lam", "dt", "features", "meta"))
    lam = Value("number", above=0).check(path, "header.lam", header["lam"])
    dt = Value("number", above=0).check(path, "header.dt", header["dt"])
    features = _check_features(path, header["features"])
    meta = _check_meta(path, header["meta"])
    body = _check_body(path, header.get("body", SLIDER.name))  # files before the arm: slider
    check_arrays(path, contents, _array_specs(contents, features, body))
    try:
        return DemoDataset(**{name: contents[name] for name in _ARRAYS}, lam=float(lam),
                           dt=float(dt), features=features, meta=meta, body=body)
    except (DatasetError, ValueError, TypeError, KeyError) as exc:
        raise DatasetError(f"{path}: {exc}") from None


def _check_body(path, body):
    """The header's body: the name of one of ``envs.bodies.BODIES``."""
    Value("text").check(path, "header.body", body)
    if body not in BODIES:
        raise fail(path, "header.body", f"one of {sorted(BODIES)}", repr(body))
    return body


def _check_features(path, features):
    """The header's RBFFeatures arguments: a grid of two ints, sigma > 0, low < high."""
    expect_object(path, "header.features", features, ("grid", "sigma", "low", "high"))
    for name in ("grid", "low", "high"):
        value = Value("list").check(path, f"header.features.{name}", features[name])
        if len(value) != 2:
            raise fail(path, f"header.features.{name}", "two values, one per axis",
                       f"{len(value)}")
    for i in range(2):
        Value("int", 1, 1000).check(path, f"header.features.grid[{i}]", features["grid"][i])
        low = Value("number").check(path, f"header.features.low[{i}]", features["low"][i])
        Value("number", above=low).check(path, f"header.features.high[{i}]",
                                         features["high"][i])
    Value("number", above=0).check(path, "header.features.sigma", features["sigma"])
    return {**features, "grid": tuple(features["grid"])}


_META = {"env_id": Value("text"), "seed": Value("int", 0), "primitives": Value("list"),
         "velocity_response": Value("list"), "dictionary": Value("object"),
         "versions": Value("object")}
"""The meta entries ifc-bench writes and reads back: each optional, of its kind if present."""


def _check_meta(path, meta):
    Value("object").check(path, "header.meta", meta)
    for key, rule in _META.items():
        if key in meta:
            rule.check(path, f"header.meta.{key}", meta[key])
    for i, name in enumerate(meta.get("primitives", ())):
        Value("text").check(path, f"header.meta.primitives[{i}]", name)
    taps = meta.get("velocity_response")
    if taps is not None:
        if not taps:
            raise fail(path, "header.meta.velocity_response", "at least one tap", "[]")
        for i, tap in enumerate(taps):
            Value("number").check(path, f"header.meta.velocity_response[{i}]", tap)
    return dict(meta)


def _array_specs(contents, features, body=SLIDER.name):
    """Each array's Array: shapes follow positions (N, T + 1, 2), the features' F and the
    dictionary's K; positions lie in the features' box (the arm's: its joint ranges),
    widened by POSITION_MARGIN."""
    n_features = int(np.prod(features["grid"]))
    box = features if body == SLIDER.name else joint_range(body)
    specs = {"positions": Array("real", (None, None, 2), **position_range(box))}
    shape = np.shape(contents.get("positions"))
    n, t1 = shape[:2] if len(shape) == 3 else (None, None)
    t = None if t1 is None else t1 - 1
    k = np.shape(contents.get("dictionary"))[1:2] or (None,)
    specs.update({"commands": Array("real", (n, t, 2)), "limit": Array("bool", (n, t)),
                  "clipped": Array("bool", (n, t)),
                  "dictionary": Array("real", (n_features, None)),
                  "coefficients": Array("real", (n, k[0]))})
    return specs


def _jsonable(value):
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, (tuple, list, np.ndarray)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value
