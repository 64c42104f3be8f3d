"""The files' schemas: declarative checks of .npz entries and JSON values, and results.json's.

Every reader of a file kind runs one validator built from these checks: ``load_dataset``
(demos.npz), ``load_models`` (models.npz), ``paper.samples.load_samples`` (samples.npz) and
``load_results`` here (results.json). Each failure is one ``DatasetError`` line,
"FILE: FIELD: expected WHAT, got SEEN".
"""

from __future__ import annotations

import dataclasses
import json
import math
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

import numpy as np

from .config import LEAST_SQUARES, Config
from .files import DatasetError

__all__ = ["RESULTS_SCHEMA_VERSION", "POSITION_MARGIN", "position_range", "ifc_bench_version",
           "fail", "Array", "Value", "check_arrays", "parse_json", "read_header", "expect_object",
           "CONFIG_FIELDS", "NOISE_LEVEL", "check_config", "load_results"]

RESULTS_SCHEMA_VERSION = 1

POSITION_MARGIN = 0.1
"""How far beyond the state box (as a fraction of its size) a stored position may lie: the
walls are soft, but a mass never goes through them."""


def position_range(features):
    """``{"low": ..., "high": ...}`` per axis for stored positions: the box of the features'
    arguments (``low``, ``high``) widened by ``POSITION_MARGIN``."""
    low, high = np.array(features["low"], float), np.array(features["high"], float)
    margin = POSITION_MARGIN * (high - low)
    return {"low": tuple((low - margin).tolist()), "high": tuple((high + margin).tolist())}


def ifc_bench_version():
    """The installed ifc-bench's version, as results.json and samples.npz record it."""
    try:
        return version("ifc-bench")
    except PackageNotFoundError:
        return "unknown"


def fail(path, field, expected, seen) -> DatasetError:
    """The one error of every check: ``FILE: FIELD: expected WHAT, got SEEN``."""
    return DatasetError(f"{path}: {field}: expected {expected}, got {seen}")


def _show(value, limit=60):
    """A short spelling of a seen value."""
    text = repr(value)
    return text if len(text) <= limit else text[:limit - 3] + "..."


_KINDS = {"real": "floating-point values", "bool": "booleans", "index": "integers",
          "text": "a text entry"}


@dataclasses.dataclass(frozen=True)
class Array:
    """What one .npz entry must hold: its kind of values, its shape, its range."""

    kind: str = "real"
    """"real" (a floating dtype; not complex), "bool", "index" (integers) or "text" (0-d str)."""
    shape: tuple | None = None
    """One int, or None for any length, per axis; None: any number of axes."""
    low: float | tuple = -math.inf
    """Lowest allowed value; a tuple applies per element of the last axis."""
    high: float | tuple = math.inf
    """Highest allowed value, as ``low``."""
    finite: bool = True
    """NaN and inf are refused (else allowed, and the range applies to the finite values)."""

    def check(self, path, name, value):
        """DatasetError naming ``path`` and ``name`` unless ``value`` fits."""
        dtype = value.dtype
        ok = {"real": np.issubdtype(dtype, np.floating), "bool": dtype == bool,
              "index": np.issubdtype(dtype, np.integer),
              "text": dtype.kind == "U" and value.ndim == 0}[self.kind]
        if not ok:
            raise fail(path, name, _KINDS[self.kind], f"dtype {dtype} of shape {value.shape}")
        if self.shape is not None and (len(self.shape) != value.ndim or any(
                want is not None and want != got for want, got in zip(self.shape, value.shape))):
            want = tuple("any" if n is None else n for n in self.shape)
            raise fail(path, name, f"shape {want}".replace("'", ""), f"{value.shape}")
        if self.kind == "text":
            return
        if value.size == 0:
            raise fail(path, name, "at least one value", f"an empty array of shape {value.shape}")
        if self.kind == "bool":
            return
        finite = np.isfinite(value)
        if self.finite and not finite.all():
            first = tuple(int(i) for i in np.argwhere(~finite)[0])
            raise fail(path, name, "finite values",
                       f"{int((~finite).sum())} non-finite, the first {value[first]} at {first}")
        low = np.broadcast_to(self.low, value.shape)
        high = np.broadcast_to(self.high, value.shape)
        outside = finite & ((value < low) | (value > high))
        if outside.any():
            first = tuple(int(i) for i in np.argwhere(outside)[0])
            raise fail(path, name, f"values in [{_show(self.low)}, {_show(self.high)}]",
                       f"{value[first]:.6g} at {first}")


def check_arrays(path, contents, specs):
    """Check every entry ``specs`` names (name → Array) in ``contents`` (name → array)."""
    for name, spec in specs.items():
        if name not in contents:
            raise fail(path, name, f"an entry {name!r}", "none (the file lacks it)")
        spec.check(path, name, contents[name])


@dataclasses.dataclass(frozen=True)
class Value:
    """What one JSON value must be: a kind and, for numbers, a range."""

    kind: str
    """"int" (not bool), "number" (finite), "text", "list", "object" or "bool"."""
    low: float | None = None
    high: float | None = None
    above: float | None = None
    """An exclusive lower bound (``lam > 0``)."""

    def check(self, path, field, value):
        """``value`` if it fits; DatasetError naming ``path`` and ``field`` otherwise."""
        types = {"int": int, "number": (int, float), "text": str, "list": list,
                 "object": dict, "bool": bool}[self.kind]
        if not isinstance(value, types) or (isinstance(value, bool) and self.kind != "bool"):
            raise fail(path, field, f"a JSON {self.kind}", _show(value))
        if self.kind in ("int", "number"):
            if isinstance(value, float) and not math.isfinite(value):
                raise fail(path, field, "a finite number", f"{value}")
            if ((self.low is not None and value < self.low)
                    or (self.high is not None and value > self.high)
                    or (self.above is not None and value <= self.above)):
                raise fail(path, field, self.describe(), f"{value}")
        return value

    def describe(self):
        """The range in words, e.g. "an int in [1, 100000]"."""
        kind = "an int" if self.kind == "int" else f"a {self.kind}"
        if self.above is not None:
            return f"{kind} > {self.above}"
        if self.low is not None and self.high is not None:
            return f"{kind} in [{self.low}, {self.high}]"
        return f"{kind} >= {self.low}" if self.low is not None else kind


def _walk(value, field):
    """Every (field, scalar) of a JSON tree, depth first, without recursion."""
    stack = [(field, value)]
    while stack:
        where, item = stack.pop()
        if isinstance(item, dict):
            stack += [(f"{where}.{k}", v) for k, v in reversed(item.items())]
        elif isinstance(item, list):
            stack += [(f"{where}[{i}]", v) for i, v in reversed(list(enumerate(item)))]
        else:
            yield where, item


def parse_json(path, field, text):
    """Parse JSON ``text``: every number finite (no NaN, Infinity or 1e999), else DatasetError."""
    try:
        value = json.loads(text)
    except (ValueError, RecursionError) as exc:
        raise fail(path, field, "JSON text", f"{type(exc).__name__}: {exc}") from None
    for where, item in _walk(value, field):
        if isinstance(item, float) and not math.isfinite(item):
            raise fail(path, where, "a finite number (strict JSON has no NaN or Infinity)",
                       f"{item}")
    return value


FILE_KINDS = {"dataset": (("lam", "dt", "features", "meta"), "ifc-bench record"),
              "models": (("config", "fits"), "ifc-bench fit"),
              "samples": (("ifc_bench_version",), "ifc-bench evaluate")}
"""Each .npz kind's header keys, which no other kind's header holds all of, and its maker."""


def read_header(path, contents, kind, schema_version, command):
    """The JSON object in the .npz entry 'header' of a ``kind`` file of ``schema_version``;
    ``command`` is the ifc-bench step that makes the file."""
    if "header" not in contents:
        raise DatasetError(f"{path}: not an ifc-bench {kind} file: header: expected an entry "
                           f"'header', got none (run '{command}' to make one)")
    Array("text", ()).check(path, "header", contents["header"])
    header = parse_json(path, "header", str(contents["header"]))
    expect_object(path, "header", header, ())
    for other, (keys, maker) in FILE_KINDS.items():
        if other != kind and all(key in header for key in keys):
            raise DatasetError(f"{path}: a {other} file ('{maker}' writes it); expected the "
                               f"{kind} file '{command}' writes")
    if header.get("schema_version") != schema_version:
        raise DatasetError(f"{path}: header.schema_version: schema version "
                           f"{_show(header.get('schema_version'))}, expected {schema_version}; "
                           f"run '{command}' again")
    return header


def expect_object(path, field, value, keys):
    """``value`` if it is a JSON object holding every key of ``keys``."""
    Value("object").check(path, field, value)
    for key in keys:
        if key not in value:
            raise fail(path, f"{field}.{key}", "a value", "none (the key is missing)")
    return value


CONFIG_FIELDS = {"n_train": Value("int", 1, 100_000), "n_test": Value("int", 1, 100_000),
           "n_steps": Value("int", 2, 100_000), "n_new_starts": Value("int", 1),
           "n_components": Value("int", 1, 25), "lam": Value("number", above=0),
           "coef_ridge": Value("number", 0),
           "validation_fraction": Value("number", 0.01, 0.99),
           "n_init": Value("int", 1), "seed": Value("int", 0), "sparse": Value("bool")}
"""Config's fields but noise_levels, with their ranges; the command line's options parse to
the same ranges (``options``)."""

NOISE_LEVEL = Value("number", 0, 0.1)
"""One observation-noise level, in state units."""

NOISE_RATIO = Value("number", 0, 1e6)
"""One ratio r of the generalized least squares for differenced position noise."""


def check_config(path, field, value) -> Config:
    """The Config a stored configuration gives: Config's keys, each of its type and range."""
    names = [f.name for f in dataclasses.fields(Config)]
    if isinstance(value, dict):      # keys a file written before their option lacks
        value = {"position_noise": list(LEAST_SQUARES), "sparse": False, **value}
    expect_object(path, field, value, names)
    unknown = sorted(set(value) - set(names))
    if unknown:
        raise fail(path, field, f"only Config's keys {names}", f"also {unknown}")
    for name, rule in CONFIG_FIELDS.items():
        rule.check(path, f"{field}.{name}", value[name])
    levels = Value("list").check(path, f"{field}.noise_levels", value["noise_levels"])
    if not levels:
        raise fail(path, f"{field}.noise_levels", "at least one noise level", "[]")
    for i, noise in enumerate(levels):
        NOISE_LEVEL.check(path, f"{field}.noise_levels[{i}]", noise)
    ratios = Value("list").check(path, f"{field}.position_noise", value["position_noise"])
    if not ratios:
        raise fail(path, f"{field}.position_noise", "at least one noise model", "[]")
    for i, ratio in enumerate(ratios):
        NOISE_RATIO.check(path, f"{field}.position_noise[{i}]", ratio)
    if len(set(ratios)) != len(ratios):
        raise fail(path, f"{field}.position_noise", "distinct ratios", f"{ratios}")
    if value["n_components"] > value["n_train"]:
        raise fail(path, f"{field}.n_components", f"K <= n_train = {value['n_train']}",
                   f"{value['n_components']}")
    return Config(**{**value, "noise_levels": tuple(levels), "position_noise": tuple(ratios)})


_RESULTS = {"schema_version": Value("int"), "ifc_bench_version": Value("text"),
            "config": Value("object"), "levels": Value("list"), "dataset": Value("object"),
            "versions": Value("object"), "experiment_4_1": Value("object"),
            "experiment_4_2": Value("object"), "paper": Value("object")}
"""results.json's top level: key → kind. Below it only the generic shape is checked (finite
numbers, the levels' noise), so the experiments may add fields freely."""


def load_results(path):
    """results.json, checked: ``(results, config)``; DatasetError names the field if not."""
    path, again = Path(path), "run 'ifc-bench evaluate' again"
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise DatasetError(f"{path}: unreadable ({type(exc).__name__}: {exc}); {again}") from None
    results = parse_json(path, "results", text)
    expect_object(path, "results", results, ())
    if results.get("schema_version") != RESULTS_SCHEMA_VERSION:
        raise DatasetError(f"{path}: results.schema_version: schema version "
                           f"{_show(results.get('schema_version'))}, expected "
                           f"{RESULTS_SCHEMA_VERSION}; {again}")
    expect_object(path, "results", results, _RESULTS)
    for key, rule in _RESULTS.items():
        rule.check(path, f"results.{key}", results[key])
    config = check_config(path, "results.config", results["config"])
    levels = results["levels"]
    if len(levels) != len(config.noise_levels):
        raise fail(path, "results.levels", f"one level per noise level {config.noise_levels}",
                   f"{len(levels)} levels")
    for i, (level, noise) in enumerate(zip(levels, config.noise_levels)):
        where = f"results.levels[{i}]"
        expect_object(path, where, level, ("noise", "experiment_4_1", "experiment_4_2"))
        if Value("number").check(path, f"{where}.noise", level["noise"]) != noise:
            raise fail(path, f"{where}.noise", f"config's noise level {noise}", level["noise"])
        for key in ("experiment_4_1", "experiment_4_2"):
            Value("object").check(path, f"{where}.{key}", level[key])
    dataset = expect_object(path, "results.dataset", results["dataset"],
                            ("dt", "env_id", "masked_fraction"))
    Value("number", above=0).check(path, "results.dataset.dt", dataset["dt"])
    Value("text").check(path, "results.dataset.env_id", dataset["env_id"])
    Value("number", 0, 1).check(path, "results.dataset.masked_fraction",
                                dataset["masked_fraction"])
    for name, value in results["versions"].items():
        Value("text").check(path, f"results.versions.{name}", value)
    if "beyond" in results:
        Value("object").check(path, "results.beyond", results["beyond"])
    return results, config
