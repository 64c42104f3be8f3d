"""The demonstrator's dictionary: the default, or a user's file checked against the actuators."""

from __future__ import annotations

import dataclasses
import hashlib
import io
from pathlib import Path

import numpy as np

from ifc_bench.ifc import descent_field, state_grid

from .primitives import MIXTURE_SIZES, MIXTURE_WEIGHTS, PRIMITIVES, default_dictionary

__all__ = ["DictionaryFileError", "DemonstratorDictionary", "mixture_speed_bound",
           "read_dictionary_file", "load_dictionary", "default_demonstrator",
           "from_dataset"]

_RESOLUTION = 101
"""Grid points per axis of the state square on which the speed bound is evaluated."""


class DictionaryFileError(ValueError):
    """A dictionary file that cannot be used; the message says what was seen and expected."""


@dataclasses.dataclass(frozen=True)
class DemonstratorDictionary:
    """The dictionary the demonstrator mixes its tasks from, and where it came from."""

    dictionary: np.ndarray
    """D as the demonstrator uses it (after ``scale``), shape (F, K)."""
    names: tuple
    """One name per atom: the PRIMITIVES for the default, "atom 1".."atom K" for a file."""
    source: str
    """"default", or the name of the file it was read from."""
    sha256: str | None = None
    """The file's sha256 (hex); None for the default."""
    scale: float = 1.0
    """Factor applied to the file's atoms to fit the actuators' range (1.0: none)."""
    speed_bound: float | None = None
    """``mixture_speed_bound`` of the atoms as given, before ``scale``, m/s."""

    def provenance(self) -> dict:
        """What demos.npz's meta and results.json record: source, sha256, n_atoms, scale."""
        return {"source": self.source, "sha256": self.sha256,
                "n_atoms": int(self.dictionary.shape[1]), "scale": float(self.scale)}


def mixture_speed_bound(features, dictionary, lam=1.0, resolution=_RESOLUTION):
    """The largest per-axis speed |−λ J(q)ᵀ D a| any task of ``sample_mixtures`` can ask for.

    A task mixes at most max(MIXTURE_SIZES) atoms with weights at most max(MIXTURE_WEIGHTS),
    so at each q and axis its command is at most that weight times the sum of the largest
    per-atom |command|s. The bound is that, maximized over a ``resolution``² grid of the
    features' box (the state space). Returns one value per axis, shape (S,).
    """
    # Each atom's command field, eq. 1, as a task of its own: (K, G, S).
    per_atom = np.abs(descent_field(features, dictionary.T, state_grid(features, resolution),
                                    lam))
    n_active = min(max(MIXTURE_SIZES), dictionary.shape[1])
    largest = np.sort(per_atom, axis=0)[-n_active:].sum(axis=0)
    return max(MIXTURE_WEIGHTS) * largest.max(axis=0)


def _headroom(speeds, ctrl_range):
    """Per-axis speeds (S,) as a fraction of the actuators' range, on the tightest axis."""
    limit = np.minimum(np.abs(ctrl_range[:, 0]), np.abs(ctrl_range[:, 1]))
    return float(np.max(speeds / limit))


def default_demonstrator(features) -> DemonstratorDictionary:
    """The project's dictionary (``default_dictionary``), named after PRIMITIVES."""
    return DemonstratorDictionary(default_dictionary(features), tuple(PRIMITIVES), "default")


def from_dataset(dataset) -> DemonstratorDictionary:
    """The dictionary a dataset was recorded with, to record more demonstrations like it."""
    info = dataset.meta.get("dictionary") or {"source": "default"}
    k = dataset.dictionary.shape[1]
    names = tuple(dataset.meta.get("primitives") or (f"atom {j + 1}" for j in range(k)))
    return DemonstratorDictionary(np.array(dataset.dictionary), names, info["source"],
                                  info.get("sha256"), float(info.get("scale", 1.0)))


def _read_array(path: Path, data: bytes):
    """The one array of a .npy, or the dictionary of a .npz, loaded without pickle."""
    if not data.startswith((b"\x93NUMPY", b"PK\x03\x04", b"PK\x05\x06")):
        raise DictionaryFileError(f"{path}: not a readable .npy/.npz file (starts with "
                                  f"{data[:8]!r}); expected one written by numpy.save or "
                                  f"numpy.savez")
    try:
        loaded = np.load(io.BytesIO(data), allow_pickle=False)
    except ValueError as exc:
        if "allow_pickle" in str(exc):
            raise DictionaryFileError(f"{path}: holds an object array (readable only with "
                                      f"pickle, which is never used); expected numbers") from None
        raise DictionaryFileError(f"{path}: not a readable .npy/.npz file ({exc}); "
                                  f"expected one written by numpy.save or numpy.savez") from None
    except Exception as exc:  # zip and npy-format errors alike
        raise DictionaryFileError(f"{path}: not a readable .npy/.npz file "
                                  f"({type(exc).__name__}: {exc}); expected one written by "
                                  f"numpy.save or numpy.savez") from None
    if isinstance(loaded, np.ndarray):
        return loaded
    with loaded:
        names = list(loaded.files)
        if "dictionary" in names:
            name = "dictionary"
        elif len(names) == 1:
            name = names[0]
        else:
            raise DictionaryFileError(f"{path}: holds arrays {names}; expected one named "
                                      f"'dictionary' or a single array")
        try:
            return loaded[name]
        except ValueError:
            raise DictionaryFileError(f"{path}: array {name!r} is an object array (readable "
                                      f"only with pickle, which is never used); expected "
                                      f"numbers") from None


def read_dictionary_file(path, features):
    """Read and check a dictionary file; returns (D as float64 (F, K), the file's sha256).

    ``.npy``: its array. ``.npz``: the array named ``dictionary``, or its only array. The
    array must be real numbers (int or float), 2-D with F = ``features.n_features`` rows and
    1 <= K <= F columns, finite, with no all-zero column. DictionaryFileError otherwise.
    """
    path = Path(path)
    if path.is_dir():
        raise DictionaryFileError(f"{path}: a folder; expected a .npy or .npz file")
    if path.suffix not in (".npy", ".npz"):
        raise DictionaryFileError(f"{path}: suffix {path.suffix!r}; expected a .npy or .npz "
                                  f"file")
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise DictionaryFileError(f"{path}: cannot be read ({exc.strerror or exc}); expected "
                                  f"a .npy or .npz file") from None
    array = _read_array(path, data)
    f = features.n_features
    if array.dtype == bool or not (np.issubdtype(array.dtype, np.integer)
                                   or np.issubdtype(array.dtype, np.floating)):
        raise DictionaryFileError(f"{path}: dtype {array.dtype}; expected real numbers "
                                  f"(int or float)")
    if array.ndim != 2:
        raise DictionaryFileError(f"{path}: shape {array.shape}; expected 2-D (F, K) with "
                                  f"F = {f}")
    if array.shape[0] != f:
        raise DictionaryFileError(f"{path}: shape {array.shape}; expected F = {f} rows, one "
                                  f"per RBF feature of the {'×'.join(map(str, features.grid))} "
                                  f"grid")
    if not 1 <= array.shape[1] <= f:
        raise DictionaryFileError(f"{path}: shape {array.shape}; expected 1 <= K <= F = {f} "
                                  f"atoms (columns)")
    array = array.astype(np.float64)
    if not np.all(np.isfinite(array)):
        raise DictionaryFileError(f"{path}: {int(np.sum(~np.isfinite(array)))} non-finite "
                                  f"entries; expected finite values")
    zero = [j + 1 for j in range(array.shape[1]) if not np.any(array[:, j])]
    if zero:
        raise DictionaryFileError(f"{path}: atom(s) {zero} (1-based columns) are all zero; "
                                  f"expected every atom to be a task")
    return array, hashlib.sha256(data).hexdigest()


def load_dictionary(path, features, ctrl_range, lam=1.0) -> DemonstratorDictionary:
    """A user's dictionary file, checked (``read_dictionary_file``) and fitted to the actuators.

    When ``mixture_speed_bound`` exceeds ``ctrl_range`` ((S, 2), [[lo, hi]] per axis), the
    atoms are scaled down to the default dictionary's fraction of the range; else kept as is.
    """
    path = Path(path)
    array, sha256 = read_dictionary_file(path, features)
    ctrl_range = np.asarray(ctrl_range, dtype=float)
    speeds = mixture_speed_bound(features, array, lam)
    headroom = _headroom(speeds, ctrl_range)
    scale = 1.0
    if headroom > 1.0:
        default = mixture_speed_bound(features, default_dictionary(features), lam)
        scale = _headroom(default, ctrl_range) / headroom
    bound = float(np.max(speeds))
    k = array.shape[1]
    return DemonstratorDictionary(array * scale, tuple(f"atom {j + 1}" for j in range(k)),
                                  path.name, sha256, scale, bound)
