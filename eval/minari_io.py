"""Minari datasets of the demonstrations: demos.npz exported as one, and one read back as it.

One episode per demonstration i, of T steps (Minari's layout, as its DataCollector records):

- ``observations`` (T + 1, 2): the positions q_0..q_T. demos.npz records no velocity, so the
  dataset's observation space is the positions' Box (the state box widened by
  ``schema.POSITION_MARGIN``), where the env observes [q, q̇]: take ``obs[:2]``.
- ``actions`` (T, 2): the commands sent (clipped to the actuators' range).
- ``rewards`` (T,): the env's reward, −(f(q_{t+1}) + α ‖(q_{t+1} − q_t)/δt‖²) with
  f = φᵀβ and the env's default α = 1; ``terminations`` all False, ``truncations`` True at
  the last step.
- ``infos``, each (T + 1, ...), entry 0 the reset's and entry t + 1 step t's: ``limit`` and
  ``clipped`` (bool; False at the reset), whose union is the learners' mask; the task's
  ``coefficients`` a (K,) and ``beta`` β = D a (F,), the same at every entry.

The dataset's metadata holds the env spec (``recover_environment()`` makes ifc/Slider-v0,
truncated at T) and, under ``ifc_bench``, demos.npz's header (λ, δt, the features, the
meta with the servo taps ``velocity_response``) and the demonstrator's dictionary D (F, K).
Reading one back builds demos.npz's entries and runs its validator
(``dataset.dataset_from_contents``), so the learners get the same arrays, bit for bit.
minari is imported only here, inside the functions, so that nothing else needs it.
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import os
import shutil
import tempfile
import warnings
from pathlib import Path

import numpy as np

from ifc_bench.ifc import mix

from .dataset import DemoDataset, dataset_from_contents, dataset_header, load_dataset
from .files import DatasetError, fsync_directory, named_option
from .output import OutputError, exchange
from .schema import fail, ifc_bench_version, position_range

__all__ = ["PREFIX", "INSTALL", "HEADER_KEY", "MinariUnavailableError", "require_minari",
           "check_dataset_id", "load_demonstrations", "export_minari", "load_minari"]

PREFIX = "minari:"
"""``--dataset minari:NAME`` names a local Minari dataset rather than a file."""
INSTALL = "pip install 'ifc-bench[minari]'"
HEADER_KEY = "ifc_bench"
"""The metadata key of demos.npz's header and the dictionary."""
ALPHA = 1.0
"""The env's default velocity weight α, for the rewards (``SliderEnv(alpha=1.0)``)."""
_ROOT_VARIABLE = "MINARI_DATASETS_PATH"


class MinariUnavailableError(Exception):
    """minari is not installed: one line on stderr saying how to install it, exit code 2."""


def require_minari():
    """The minari module; MinariUnavailableError saying how to install it if it is missing."""
    try:
        import minari
    except ImportError:
        raise MinariUnavailableError(f"the Minari format needs the minari package, which is "
                                     f"not installed; install it with {INSTALL}") from None
    return minari


def load_demonstrations(source) -> DemoDataset:
    """``--dataset``: a demos.npz path, or ``minari:NAME`` for a local Minari dataset; its
    errors name the option."""
    text = str(source)
    with named_option("--dataset"):
        if text.startswith(PREFIX):
            return load_minari(text[len(PREFIX):])
        return load_dataset(source)


def check_dataset_id(name, option):
    """``name`` if it is a Minari dataset id with a version, else the error of ``option``."""
    from minari.dataset.minari_dataset import DATASET_ID_RE
    match = DATASET_ID_RE.fullmatch(name)
    if match is None or match.group("version") is None:
        raise (OutputError if option == "--minari" else DatasetError)(
            f"{option}: expected a Minari dataset id (namespace/)name-vN, e.g. "
            f"ifc/slider-demos-v0, got {name!r}")
    return name


@contextlib.contextmanager
def _datasets_root(path):
    """Minari's datasets folder (``MINARI_DATASETS_PATH``) set to ``path`` while held."""
    old = os.environ.get(_ROOT_VARIABLE)
    os.environ[_ROOT_VARIABLE] = str(path)
    try:
        yield
    finally:
        if old is None:
            del os.environ[_ROOT_VARIABLE]
        else:
            os.environ[_ROOT_VARIABLE] = old


def _rewards(dataset: DemoDataset, betas):
    """The env's rewards of every transition, (N, T) (``envs.task.CostTask.reward``)."""
    after = dataset.positions[:, 1:]
    cost = np.einsum("ntf,nf->nt", dataset.make_features().phi(after), betas)
    velocity = np.diff(dataset.positions, axis=1) / dataset.dt
    return -(cost + ALPHA * np.einsum("nts,nts->nt", velocity, velocity))


def _buffers(dataset: DemoDataset, episode_buffer):
    """One ``episode_buffer`` (minari's EpisodeBuffer) per demonstration."""
    betas = mix(dataset.dictionary, dataset.coefficients)
    rewards = _rewards(dataset, betas)
    n_steps = dataset.commands.shape[1]
    truncations = np.arange(n_steps) == n_steps - 1
    at_reset = np.zeros((len(dataset), 1), dtype=bool)
    limit = np.concatenate((at_reset, dataset.limit), axis=1)
    clipped = np.concatenate((at_reset, dataset.clipped), axis=1)
    return [episode_buffer(
        id=i, observations=dataset.positions[i], actions=dataset.commands[i],
        rewards=rewards[i], terminations=np.zeros(n_steps, dtype=bool), truncations=truncations,
        infos={"limit": limit[i], "clipped": clipped[i],
               "coefficients": np.repeat(dataset.coefficients[i:i + 1], n_steps + 1, axis=0),
               "beta": np.repeat(betas[i:i + 1], n_steps + 1, axis=0)})
        for i in range(len(dataset))]


def _env_spec(n_steps):
    """ifc/Slider-v0's spec, truncated at ``n_steps`` like the episodes."""
    import gymnasium
    from ifc_bench.envs import SLIDER_ID
    return dataclasses.replace(gymnasium.spec(SLIDER_ID), max_episode_steps=int(n_steps))


def export_minari(dataset: DemoDataset, name, force=False) -> Path:
    """Write ``dataset`` as the local Minari dataset ``name``; returns its folder.

    It is built in a hidden folder of Minari's datasets folder and renamed into place when
    complete. An existing dataset of that name is an OutputError unless ``force``, which on
    Linux swaps the new one in with one ``renameat2`` exchange (``output.exchange``), so the
    name holds the whole old dataset or the whole new one at every instant.
    """
    minari = require_minari()
    from gymnasium import spaces
    from minari.data_collector import EpisodeBuffer
    from minari.dataset.minari_dataset import parse_dataset_id
    from minari.namespace import create_namespace, list_local_namespaces
    from minari.storage import get_dataset_path

    check_dataset_id(name, "--minari")
    target = get_dataset_path(name)
    if (target.exists() or target.is_symlink()) and not force:
        raise OutputError(f"--minari: a Minari dataset {name} exists at {target}; expected a "
                          f"new name (or --force to replace it)")
    root = get_dataset_path()
    stage = Path(tempfile.mkdtemp(prefix=".ifc-bench-export-", dir=root))
    try:
        low_high = position_range(dataset.features)
        observations = spaces.Box(np.array(low_high["low"]), np.array(low_high["high"]),
                                  dtype=np.float64)
        header = {"header": json.dumps(dataset_header(dataset), sort_keys=True),
                  "dictionary": dataset.dictionary.tolist()}
        version = ifc_bench_version()
        with _datasets_root(stage), warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)   # no permalink, e-mail or eval env
            built = minari.create_dataset_from_buffers(
                name, _buffers(dataset, EpisodeBuffer), env=_env_spec(dataset.commands.shape[1]),
                observation_space=observations, algorithm_name="ifc-bench demonstrator: "
                "dq/dt = -lam J(q)^T D a (Mangin & Oudeyer 2012, eq. 1)", author="ifc-bench",
                description="ifc-bench demonstrations on the MuJoCo slider; observations are "
                "the positions q (the env observes [q, qdot]); infos 'limit' | 'clipped' is "
                "the learners' mask; metadata 'ifc_bench' holds demos.npz's header",
                requirements=None if version == "unknown" else [f"ifc-bench=={version}"])
            built.storage.update_metadata({HEADER_KEY: header})
        namespace = parse_dataset_id(name)[0]
        if namespace is not None and namespace not in list_local_namespaces():
            create_namespace(namespace)
        target.parent.mkdir(parents=True, exist_ok=True)
        if target.exists() or target.is_symlink():   # --force: swapped whole where it can be
            if not exchange(stage / name, target):        # the old one is left in stage
                os.replace(target, stage / "replaced")
                os.replace(stage / name, target)
        else:
            os.replace(stage / name, target)
        fsync_directory(target.parent)
    finally:
        shutil.rmtree(stage, ignore_errors=True)
    return target


def load_minari(name) -> DemoDataset:
    """The local Minari dataset ``name`` that ``export_minari`` wrote, as a DemoDataset,
    validated as demos.npz is (DatasetError naming ``minari:NAME`` and the field)."""
    minari = require_minari()
    source = f"{PREFIX}{name}"
    check_dataset_id(name, "--dataset")
    try:
        loaded = minari.load_dataset(name)
    except FileNotFoundError:
        from minari.storage import get_dataset_path
        raise DatasetError(f"{source}: no such Minari dataset under {get_dataset_path()} (run "
                           f"'ifc-bench export --minari {name}' to make one)") from None
    stored = loaded.storage.metadata.get(HEADER_KEY)
    if not isinstance(stored, dict) or not {"header", "dictionary"} <= set(stored):
        raise fail(source, f"metadata.{HEADER_KEY}", "the demos.npz header and dictionary "
                   "'ifc-bench export' writes", "none" if stored is None else repr(stored)[:60])
    contents = _stack(source, list(loaded.iterate_episodes()))
    contents["header"] = np.array(stored["header"])
    try:
        contents["dictionary"] = np.array(stored["dictionary"])
    except ValueError:      # ragged rows
        contents["dictionary"] = None
    if contents["dictionary"] is None or contents["dictionary"].dtype == object:
        raise fail(source, f"metadata.{HEADER_KEY}.dictionary", "a list of equal-length rows",
                   "ragged rows")
    dataset = dataset_from_contents(source, contents)
    _check_task(source, dataset, contents.pop("beta"), loaded.env_spec)
    return dataset


def _stack(source, episodes):
    """demos.npz's arrays from the episodes (all of one length T), and the infos' β (N, F)."""
    if not episodes:
        raise fail(source, "episodes", "at least one episode", "none")
    fields = {}
    for i, episode in enumerate(episodes):
        infos = episode.infos or {}
        missing = [k for k in ("limit", "clipped", "coefficients", "beta") if k not in infos]
        if missing:
            raise fail(source, f"episode {i}.infos", "the keys limit, clipped, coefficients "
                       "and beta", f"none for {missing}")
        row = {"positions": episode.observations, "commands": episode.actions,
               "rewards": episode.rewards, "terminations": episode.terminations,
               "limit": infos["limit"][1:], "clipped": infos["clipped"][1:],
               "coefficients": infos["coefficients"], "beta": infos["beta"]}
        for key, value in row.items():
            value = np.asarray(value)
            want = np.shape(fields[key][0]) if key in fields else None
            if key == "positions" and value.ndim != 2:
                raise fail(source, f"episode {i}.observations", "positions of shape (T + 1, 2)",
                           f"shape {value.shape}")
            if want is not None and value.shape != want:
                raise fail(source, f"episode {i}.{key}", f"shape {want}, as episode 0's",
                           f"{value.shape}")
            fields.setdefault(key, []).append(value)
        n_steps = len(episode.observations) - 1
        for key in ("limit", "clipped", "coefficients", "beta"):
            if len(infos[key]) != n_steps + 1:
                raise fail(source, f"episode {i}.infos.{key}", f"{n_steps + 1} entries (T + 1)",
                           f"{len(infos[key])}")
        for key in ("coefficients", "beta"):
            if not np.array_equal(infos[key], np.broadcast_to(infos[key][0], infos[key].shape)):
                raise fail(source, f"episode {i}.infos.{key}", "one task per episode (the same "
                           "row at every step)", "rows that differ")
        if not np.all(np.isfinite(episode.rewards)) or np.any(episode.terminations):
            raise fail(source, f"episode {i}.rewards, terminations", "finite rewards and no "
                       "termination", "otherwise")
    contents = {key: np.stack(values) for key, values in fields.items()}
    contents["coefficients"] = contents["coefficients"][:, 0]
    contents["beta"] = contents["beta"][:, 0]
    del contents["rewards"], contents["terminations"]
    return contents


def _check_task(source, dataset: DemoDataset, betas, env_spec):
    """The infos' β are D a, and the env spec is the dataset's env."""
    if not np.allclose(betas, mix(dataset.dictionary, dataset.coefficients),
                       rtol=1e-9, atol=1e-12):
        raise fail(source, "infos.beta", "β = D a of the metadata's dictionary and the infos' "
                   "coefficients", "other values")
    env_id = dataset.meta.get("env_id")
    if env_spec is None or (env_id is not None and env_spec.id != env_id):
        raise fail(source, "metadata.env_spec", f"the spec of {env_id}",
                   "none" if env_spec is None else env_spec.id)
