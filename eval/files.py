"""Files the command writes and reads: durable atomic writes, strict JSON, checked .npz reads."""

from __future__ import annotations

import contextlib
import json
import math
import os
import tempfile
from pathlib import Path

import numpy as np

__all__ = ["DatasetError", "atomic_write", "check_not_a_file", "read_npz", "named_option",
           "write_json_atomic", "strict_json", "finite_json", "fsync_directory", "umask_mode"]


class DatasetError(ValueError):
    """A results file that is missing, corrupt, foreign, or of another schema version."""


def umask_mode(mode):
    """``mode`` less the process's umask: what a plain ``open`` or ``mkdir`` would give."""
    mask = os.umask(0)
    os.umask(mask)
    return mode & ~mask


def fsync_directory(path):
    """Flush a folder's entries to disk, so that a rename in it survives a power cut."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def atomic_write(path, write):
    """Call ``write(binary file)`` on a temporary file beside ``path``, then rename it there.

    An interrupted or failed write leaves whatever was at ``path`` before, and no temporary.
    The file is flushed to disk before the rename and the folder after it, and it gets the
    user's umask (a temporary file would be 0600).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, umask_mode(0o666))
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    fsync_directory(path.parent)
    return path


@contextlib.contextmanager
def named_option(option):
    """A DatasetError of the file behind ``option`` (e.g. ``--dataset``) starts with the
    option's name, unless it names an option already."""
    try:
        yield
    except DatasetError as exc:
        if str(exc).startswith("--"):
            raise
        raise DatasetError(f"{option}: {exc}") from None


def check_not_a_file(path):
    """DatasetError if ``path``, given as a results folder, is a file."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise DatasetError(f"{path}: a file, not a results folder; expected one "
                           f"'ifc-bench reproduce' made")


def read_npz(path, kind, command):
    """All arrays of an .npz file as a dict; DatasetError naming ``kind`` and ``command``
    (the ifc-bench step that makes the file) if it is missing or unreadable."""
    path = Path(path)
    if path.is_dir():
        raise DatasetError(f"{path}: a folder; expected the {kind} file '{command}' writes")
    if not path.is_file():
        raise DatasetError(f"{path}: no such {kind} file (run '{command}' to make one)")
    with open(path, "rb") as handle:
        head = handle.read(8)
    if not head.startswith(b"PK"):
        raise DatasetError(f"{path}: not an .npz archive (starts with {head!r}); expected the "
                           f"{kind} file '{command}' writes")
    try:
        with np.load(path, allow_pickle=False) as data:
            return {name: data[name] for name in data.files}
    except Exception as exc:  # zipfile, npy-format and pickle errors alike
        if isinstance(exc, ValueError) and "pickle" in str(exc):
            raise DatasetError(f"{path}: holds pickled (object) arrays, which ifc-bench never "
                               f"writes; expected the {kind} file '{command}' writes") from None
        raise DatasetError(f"{path}: not a readable .npz {kind} file "
                           f"({type(exc).__name__}: {exc})") from None


def _first_non_finite(value, where):
    """(field path, value) of the first NaN or infinite float in a JSON-like value, or None."""
    if isinstance(value, dict):
        items = ((f"{where}.{key}", item) for key, item in value.items())
    elif isinstance(value, (list, tuple)):
        items = ((f"{where}[{i}]", item) for i, item in enumerate(value))
    elif isinstance(value, (float, np.floating)) and not math.isfinite(value):
        return where, value
    else:
        return None
    return next(filter(None, (_first_non_finite(item, name) for name, item in items)), None)


def strict_json(path, value, root, **dumps):
    """``value`` as JSON text with sorted keys and no NaN or inf, for the file at ``path``.

    A non-finite number raises a DatasetError naming ``path`` and the field (from ``root``,
    e.g. ``"header"``), so the writer stops before anything is written.
    """
    bad = _first_non_finite(value, root)
    if bad is not None:
        raise DatasetError(f"{path}: {bad[0]}: expected a finite number, got {bad[1]}; "
                           f"nothing was written")
    return json.dumps(value, sort_keys=True, allow_nan=False, **dumps)


def write_json_atomic(path, value):
    """Write ``value`` as JSON (sorted keys, strict: no NaN or inf), atomically."""
    text = strict_json(path, value, "results", indent=2) + "\n"
    atomic_write(path, lambda f: f.write(text.encode()))


def finite_json(value):
    """Replace non-finite floats by None (their count is kept beside them by ``summarize``)."""
    if isinstance(value, dict):
        return {str(k): finite_json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite_json(v) for v in value]
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.ndarray):
        return finite_json(value.tolist())
    return value
