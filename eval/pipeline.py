"""The steps of a reproduction as data: record the demonstrations, fit, evaluate into results."""

from __future__ import annotations

import platform

import numpy as np

from ifc_bench.ifc import RBFFeatures, mix

from . import streams
from .body import Body
from .config import Config, config_dict
from .dataset import DemoDataset
from .dictionary_file import DemonstratorDictionary, default_demonstrator
from .files import atomic_write, finite_json
from .memory import fit_workers
from .paper import PAPER, Evaluation, evaluate, fit_models, fit_tasks, samples_header
from .primitives import sample_mixtures
from .processes import usable_cores
from .schema import RESULTS_SCHEMA_VERSION, ifc_bench_version

__all__ = ["ENV_ID", "versions", "record", "fit", "run_evaluation", "fit_and_evaluate",
           "save_samples"]

ENV_ID = "ifc/Slider-v0"
"""The default body's env id (a dataset's meta names its own body's)."""


def versions():
    """Versions of Python and of the packages the numbers depend on."""
    # Imported here, never at the top: MuJoCo reads MUJOCO_GL once, and `import ifc_bench.envs` sets it.
    import gymnasium
    import mujoco
    import scipy
    return {"python": platform.python_version(), "numpy": np.__version__,
            "scipy": scipy.__version__, "mujoco": mujoco.__version__,
            "gymnasium": gymnasium.__version__}


def record(config: Config, body=None, demonstrator: DemonstratorDictionary | None = None
           ) -> DemoDataset:
    """Record the training demonstrations on the MuJoCo body through the batched path.

    The demonstrator mixes the atoms of ``demonstrator`` (default: ``default_demonstrator``,
    the PRIMITIVES) on the task box; their names and provenance go into the dataset's meta.
    Its tasks and start points are stream ``RECORD``; ``body`` (default the slider) says
    which body, the dataset records it.
    """
    features = RBFFeatures()
    if demonstrator is None:
        demonstrator = default_demonstrator(features)
    dictionary = demonstrator.dictionary
    rng = streams.generator(config.seed, streams.RECORD)
    coefficients = sample_mixtures(rng, config.n_train, dictionary.shape[1])
    body = body or Body(features, lam=config.lam, n_steps=config.n_steps)
    starts = body.starts(rng.uniform(0, 1, (config.n_train, 2)))
    run = body.run_betas(mix(dictionary, coefficients), starts)
    return DemoDataset(body=body.name,
        positions=run.positions, commands=run.commands, limit=run.limit, clipped=run.clipped,
        coefficients=coefficients, dictionary=dictionary, lam=config.lam, dt=run.dt,
        features={"grid": features.grid, "sigma": features.sigma,
                  "low": features.low.tolist(), "high": features.high.tolist()},
        meta={"env_id": body.spec.env_id, "seed": config.seed, "primitives": list(demonstrator.names),
              "dictionary": demonstrator.provenance(),
              "velocity_response": [float(h) for h in body.response],
              "versions": versions()})


def fit(dataset: DemoDataset, config: Config, progress=None, on_level=None):
    """Fit the learners at every noise level, their validation tasks in parallel on this
    machine's cores as its memory allows (``memory.fit_workers``); returns the list
    ``fit_models`` gives, the same bits with any number of processes. ``on_level`` takes
    each level's dict when ``fit_models`` hands it over, while the processes may still run."""
    return fit_models(dataset, config, progress,
                      workers=fit_workers(config, usable_cores(), fit_tasks(config)),
                      on_level=on_level)


def run_evaluation(dataset: DemoDataset, fitted, config: Config, progress=None, body=None):
    """Evaluate the fitted learners on the body; returns (results dict, samples dict)."""
    return _results(dataset, *evaluate(dataset, fitted, _body_of(dataset, body), config,
                                       progress), config)


def fit_and_evaluate(dataset: DemoDataset, config: Config, progress=None, body=None):
    """``fit``, then ``run_evaluation``, with the fitted levels evaluated here while the
    processes still validate the last ones (``fit_models``' ``on_level``); returns (fitted,
    results, samples), the same bits as the two in turn."""
    evaluation = Evaluation(dataset, _body_of(dataset, body), config, progress)
    fitted = fit(dataset, config, progress, on_level=evaluation.add)
    return (fitted, *_results(dataset, *evaluation.result(), config))


def _body_of(dataset: DemoDataset, body=None):
    """``body``, or the body the dataset was recorded on, at its number of steps."""
    return body or Body.for_dataset(dataset, dataset.positions.shape[1] - 1)


def _results(dataset: DemoDataset, levels, samples, config: Config):
    """(results dict, samples dict) of the evaluation ``levels`` and ``samples`` of every
    noise level (``paper.evaluate``)."""
    default = levels[0]
    results = {
        "schema_version": RESULTS_SCHEMA_VERSION, "ifc_bench_version": ifc_bench_version(),
        "experiment_4_1": default["experiment_4_1"],
        "experiment_4_2": default["experiment_4_2"],
        "levels": levels,
        "paper": PAPER,
        "config": config_dict(config),
        "dataset": {"env_id": dataset.meta.get("env_id"), "dt": dataset.dt,
                    "velocity_response": dataset.meta.get("velocity_response"),
                    "n_demonstrations": len(dataset),
                    "dictionary": dataset.meta.get("dictionary"),
                    "masked_fraction": float(dataset.mask.mean())},
        "versions": versions(),
    }
    return finite_json(results), samples


def save_samples(path, samples):
    """Write the per-trajectory errors and example trajectories (.npz, versioned), atomically."""
    atomic_write(path, lambda f: np.savez(f, header=samples_header(), **samples))
