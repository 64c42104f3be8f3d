"""models.npz: the fitted dictionaries of every noise level, versioned, read back for one config."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ifc import CoefficientPrior

from .config import Config, config_dict
from .files import DatasetError, atomic_write, read_npz

__all__ = ["MODELS_SCHEMA_VERSION", "model_key", "save_models", "load_models"]

MODELS_SCHEMA_VERSION = 2

_DICTIONARIES = ("from_coefficients", "full", "from_coefficients_first_order")
_FIT_INFO = ("loss", "relative_loss", "n_iter", "hyperparameters", "validation")
_PRIORS = ("from_coefficients", "full", "oracle")


def model_key(level, name):
    """Key of a fitted dictionary in models.npz: level index and one of the fits' names."""
    return f"level{level}_{name}"


def save_models(path, fitted, config: Config):
    """Write the fitted dictionaries (.npz, versioned), atomically."""
    arrays = {model_key(i, name): level[name]
              for i, level in enumerate(fitted) for name in _DICTIONARIES}
    for i, level in enumerate(fitted):
        for name in _PRIORS:
            prior = level["priors"][name]
            arrays[model_key(i, f"prior_{name}_mean")] = prior.mean
            arrays[model_key(i, f"prior_{name}_precision")] = prior.precision
    header = {"schema_version": MODELS_SCHEMA_VERSION, "config": config_dict(config),
              "fits": [{**{k: level[k] for k in _FIT_INFO},
                        "prior_noise_variance": {name: level["priors"][name].noise_variance
                                                 for name in _PRIORS}}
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
    if header.get("config") != config_dict(config):
        raise DatasetError(f"{path}: fitted with another configuration {header.get('config')}; "
                           f"run 'ifc-bench fit' again with these options")
    fitted = []
    for i, fit_info in enumerate(header["fits"]):
        try:
            noise_variance = fit_info.pop("prior_noise_variance")
            priors = {name: CoefficientPrior(contents[model_key(i, f"prior_{name}_mean")],
                                             contents[model_key(i, f"prior_{name}_precision")],
                                             float(noise_variance[name]))
                      for name in _PRIORS}
            fitted.append({name: contents[model_key(i, name)] for name in _DICTIONARIES}
                          | fit_info | {"priors": priors})
        except KeyError as exc:
            raise DatasetError(f"{path}: missing entry {exc}") from None
    return fitted
