"""The steps of a reproduction, each reading and writing files: record, fit, evaluate."""

from __future__ import annotations

import dataclasses
import json
import math
import os
import platform
import shutil
import tempfile
from pathlib import Path

import numpy as np

from ifc import RBFFeatures, mix

from .dataset import DemoDataset, load_dataset, save_dataset
from .files import DatasetError, atomic_write, read_npz
from .experiments import PAPER, Config, evaluate, fit_models
from .primitives import PRIMITIVES, default_dictionary, sample_mixtures
from .report import render_html, render_markdown

__all__ = ["ENV_ID", "versions", "record", "fit", "save_models", "load_models",
           "run_evaluation", "save_samples", "write_report", "write_json_atomic",
           "staged_directory", "save_dataset", "load_dataset"]

ENV_ID = "ifc/Slider-v0"
MODELS_SCHEMA_VERSION = 1


def versions():
    """Versions of Python and of the packages the numbers depend on."""
    import gymnasium
    import mujoco
    import scipy
    return {"python": platform.python_version(), "numpy": np.__version__,
            "scipy": scipy.__version__, "mujoco": mujoco.__version__,
            "gymnasium": gymnasium.__version__}


def make_body(features, lam, n_steps):
    """The MuJoCo body the demonstrator and imitators run on."""
    from .body import Body
    return Body(features, lam=lam, n_steps=n_steps)


def record(config: Config, body=None) -> DemoDataset:
    """Record the training demonstrations on the MuJoCo body through the batched path."""
    features = RBFFeatures()
    dictionary = default_dictionary(features)
    rng = np.random.default_rng([config.seed, 0])
    coefficients = sample_mixtures(rng, config.n_train, dictionary.shape[1])
    starts = rng.uniform(0, 1, (config.n_train, 2))
    body = body or make_body(features, config.lam, config.n_steps)
    run = body.run_betas(mix(dictionary, coefficients), starts)
    return DemoDataset(
        positions=run.positions, commands=run.commands, limit=run.limit, clipped=run.clipped,
        coefficients=coefficients, dictionary=dictionary, lam=config.lam, dt=run.dt,
        features={"grid": features.grid, "sigma": features.sigma,
                  "low": features.low.tolist(), "high": features.high.tolist()},
        meta={"env_id": ENV_ID, "seed": config.seed, "primitives": list(PRIMITIVES),
              "velocity_response": [float(h) for h in body.response],
              "versions": versions()})


def fit(dataset: DemoDataset, config: Config, progress=None):
    """Fit the learners at every noise level; returns the list ``fit_models`` gives."""
    return fit_models(dataset, config, progress)


def save_models(path, fitted, config: Config):
    """Write the fitted dictionaries (.npz, versioned), atomically."""
    arrays = {}
    for i, level in enumerate(fitted):
        arrays[f"level{i}_from_coefficients"] = level["from_coefficients"]
        arrays[f"level{i}_full"] = level["full"]
        arrays[f"level{i}_from_coefficients_first_order"] = level["from_coefficients_first_order"]
    header = {"schema_version": MODELS_SCHEMA_VERSION, "config": _config_dict(config),
              "fits": [{k: level[k] for k in ("loss", "relative_loss", "n_iter")}
                       for level in fitted]}
    atomic_write(path, lambda f: np.savez(f, header=np.array(json.dumps(header, sort_keys=True)),
                                     **arrays))


def load_models(path, config: Config):
    """Read fitted dictionaries written by ``save_models`` for the same configuration."""
    path = Path(path)
    contents = read_npz(path, "models", "ifc-bench fit")
    try:
        header = json.loads(str(contents["header"]))
    except (KeyError, json.JSONDecodeError) as exc:
        raise DatasetError(f"{path}: not an ifc-bench models file ({exc!r})") from None
    if header.get("schema_version") != MODELS_SCHEMA_VERSION:
        raise DatasetError(f"{path}: schema version {header.get('schema_version')!r}, "
                           f"expected {MODELS_SCHEMA_VERSION}")
    if header.get("config") != _config_dict(config):
        raise DatasetError(f"{path}: fitted with another configuration {header.get('config')}; "
                           f"run 'ifc-bench fit' again with these options")
    fitted = []
    for i, fit_info in enumerate(header["fits"]):
        try:
            fitted.append({name: contents[f"level{i}_{name}"] for name in
                           ("from_coefficients", "full", "from_coefficients_first_order")}
                          | fit_info)
        except KeyError as exc:
            raise DatasetError(f"{path}: missing entry {exc}") from None
    return fitted


def run_evaluation(dataset: DemoDataset, fitted, config: Config, progress=None, body=None):
    """Evaluate the fitted learners on the body; returns (results dict, samples dict)."""
    body = body or make_body(dataset.make_features(), dataset.lam, dataset.positions.shape[1] - 1)
    levels, samples = evaluate(dataset, fitted, body, config, progress)
    default = levels[0]
    results = {
        "experiment_4_1": default["experiment_4_1"],
        "experiment_4_2": default["experiment_4_2"],
        "levels": levels,
        "paper": PAPER,
        "config": _config_dict(config),
        "dataset": {"env_id": dataset.meta.get("env_id"), "dt": dataset.dt,
                    "velocity_response": dataset.meta.get("velocity_response"),
                    "n_demonstrations": len(dataset),
                    "masked_fraction": float(dataset.mask.mean())},
        "versions": versions(),
    }
    return _finite_json(results), samples


def save_samples(path, samples):
    """Write the per-trajectory errors and example trajectories (.npz), atomically."""
    atomic_write(path, lambda f: np.savez(f, **samples))


def write_report(out: Path, results, figures=(), videos=()):
    """Write report.md and report.html beside results.json.

    ``figures``: (title, file name) pairs; ``videos``: (title, mp4 name, gif name) triples,
    all relative to ``out``.
    """
    out = Path(out)
    for name in [p for _, p in figures] + [p for v in videos for p in v[1:]]:
        if not (out / name).is_file():
            raise FileNotFoundError(f"report: {out / name} does not exist")
    markdown = render_markdown(results, figures, videos)
    page = render_html(results, figures, videos)
    atomic_write(out / "report.md", lambda f: f.write(markdown.encode()))
    atomic_write(out / "report.html", lambda f: f.write(page.encode()))


def write_json_atomic(path, value):
    """Write ``value`` as JSON (sorted keys, strict: no NaN or inf), atomically."""
    text = json.dumps(value, indent=2, sort_keys=True, allow_nan=False) + "\n"
    atomic_write(path, lambda f: f.write(text.encode()))


class staged_directory:
    """A directory built beside ``target`` and swapped in only when complete.

    On success the old ``target`` (if any) is replaced whole; on error it is left untouched
    and the partial directory removed.
    """

    def __init__(self, target):
        self.target = Path(target)

    def __enter__(self) -> Path:
        self.target.parent.mkdir(parents=True, exist_ok=True)
        self.stage = Path(tempfile.mkdtemp(prefix=f".{self.target.name}.partial-",
                                           dir=self.target.parent))
        return self.stage

    def __exit__(self, exc_type, exc, tb):
        if exc_type is not None:
            shutil.rmtree(self.stage, ignore_errors=True)
            return False
        old = None
        if self.target.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{self.target.name}.old-",
                                        dir=self.target.parent))
            os.replace(self.target, old / "previous")
        os.replace(self.stage, self.target)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
        return False


def _config_dict(config: Config):
    d = dataclasses.asdict(config)
    d["noise_levels"] = list(d["noise_levels"])
    return d


def _finite_json(value):
    """Replace non-finite floats by None (their count is kept beside them by ``summarize``)."""
    if isinstance(value, dict):
        return {str(k): _finite_json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite_json(v) for v in value]
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.ndarray):
        return _finite_json(value.tolist())
    return value
