"""models.npz: the fitted dictionaries of every noise level, versioned, read back for one config."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ifc_bench.ifc import CoefficientPrior

from .config import Config, config_dict
from .files import DatasetError, atomic_write, read_npz, strict_json
from .schema import Array, Value, check_arrays, expect_object, fail, read_header

__all__ = ["MODELS_SCHEMA_VERSION", "DICTIONARIES", "PRIORS", "FIT_INFO", "model_key",
           "save_models", "load_models"]

MODELS_SCHEMA_VERSION = 2

DICTIONARIES = {"from_coefficients": ("F", "K_demo"), "full": ("F", "K"),
                "from_coefficients_first_order": ("F", "K_demo")}
"""Each level's arrays, in file order: name → shape, in the features' F, the learners' K
(``config.n_components``) and the demonstrator's K_demo atoms (the dataset's dictionary).
A new entry needs only a row here."""

PRIORS = {"from_coefficients": "K_demo", "full": "K", "oracle": "K_demo"}
"""Each level's coefficient priors (``ifc.CoefficientPrior``): method → its atoms' count;
stored as ``prior_METHOD_mean`` (K,) and ``prior_METHOD_precision`` (K, K), their noise
variances in the fit summary's ``prior_noise_variance``."""

FIT_INFO = {"loss": Value("number", 0), "relative_loss": Value("number", 0),
            "n_iter": Value("int", 0), "hyperparameters": Value("object"),
            "validation": Value("object"), "prior_noise_variance": Value("object")}
"""Each level's fit summary in the header's ``fits``: key → its kind and range."""


def model_key(level, name):
    """Key of a fitted dictionary in models.npz: level index and one of the fits' names."""
    return f"level{level}_{name}"


def save_models(path, fitted, config: Config):
    """Write the fitted dictionaries (.npz, versioned), atomically."""
    arrays = {model_key(i, name): level[name]
              for i, level in enumerate(fitted) for name in DICTIONARIES}
    for i, level in enumerate(fitted):
        for name in PRIORS:
            prior = level["priors"][name]
            arrays[model_key(i, f"prior_{name}_mean")] = prior.mean
            arrays[model_key(i, f"prior_{name}_precision")] = prior.precision
    summaries = [{**{k: level[k] for k in FIT_INFO if k != "prior_noise_variance"},
                  "prior_noise_variance": {name: level["priors"][name].noise_variance
                                           for name in PRIORS}}
                 for level in fitted]
    header = {"schema_version": MODELS_SCHEMA_VERSION, "config": config_dict(config),
              "fits": summaries}
    text = strict_json(path, header, "header")
    atomic_write(path, lambda f: np.savez(f, header=np.array(text), **arrays))


def load_models(path, config: Config, dataset):
    """Read fitted dictionaries written by ``save_models`` for ``config`` and the dataset
    (a ``DemoDataset``) they were fitted on; a list of one dict per noise level."""
    path = Path(path)
    contents = read_npz(path, "models", "ifc-bench fit")
    header = read_header(path, contents, "models", MODELS_SCHEMA_VERSION, "ifc-bench fit")
    expect_object(path, "header", header, ("config", "fits"))
    expected = config_dict(config)
    if header["config"] != expected:
        stored = header["config"] if isinstance(header["config"], dict) else {}
        # sparse is stored only when on (config_dict)
        stored, expected = {"sparse": False, **stored}, {**expected, "sparse": config.sparse}
        differ = ", ".join(f"{key} {stored.get(key, 'absent')} (this run: {value})"
                           for key, value in expected.items() if stored.get(key) != value)
        raise DatasetError(f"{path}: header.config: fitted with another configuration "
                           f"({differ or header['config']}); run 'ifc-bench fit' again with "
                           f"these options")
    fits = Value("list").check(path, "header.fits", header["fits"])
    if len(fits) != len(config.noise_levels):
        raise fail(path, "header.fits", f"one fit per noise level {config.noise_levels}",
                   f"{len(fits)} fits")
    sizes = {"F": dataset.dictionary.shape[0], "K": config.n_components,
             "K_demo": dataset.dictionary.shape[1]}
    fitted = []
    for i, fit_info in enumerate(fits):
        expect_object(path, f"header.fits[{i}]", fit_info, FIT_INFO)
        for key, rule in FIT_INFO.items():
            rule.check(path, f"header.fits[{i}].{key}", fit_info[key])
        noise_variance = expect_object(path, f"header.fits[{i}].prior_noise_variance",
                                       fit_info["prior_noise_variance"], PRIORS)
        specs = {model_key(i, name): Array("real", tuple(sizes[s] for s in shape))
                 for name, shape in DICTIONARIES.items()}
        for name, atoms in PRIORS.items():
            specs[model_key(i, f"prior_{name}_mean")] = Array("real", (sizes[atoms],))
            specs[model_key(i, f"prior_{name}_precision")] = Array(
                "real", (sizes[atoms], sizes[atoms]))
        check_arrays(path, contents, specs)
        priors = {name: CoefficientPrior(
            contents[model_key(i, f"prior_{name}_mean")],
            contents[model_key(i, f"prior_{name}_precision")],
            float(Value("number", 0).check(path, f"header.fits[{i}].prior_noise_variance."
                                           f"{name}", noise_variance[name])))
            for name in PRIORS}
        summary = {k: v for k, v in fit_info.items() if k != "prior_noise_variance"}
        fitted.append({name: contents[model_key(i, name)] for name in DICTIONARIES}
                      | summary | {"priors": priors})
    return fitted
