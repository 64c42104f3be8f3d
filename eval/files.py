"""Files the command writes and reads: atomic writes and swaps, strict JSON, checked .npz reads."""

from __future__ import annotations

import json
import math
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

__all__ = ["DatasetError", "atomic_write", "read_npz", "write_json_atomic", "finite_json",
           "staged_directory"]


class DatasetError(ValueError):
    """A results file that is missing, corrupt, foreign, or of another schema version."""


def atomic_write(path, write):
    """Call ``write(binary file)`` on a temporary file beside ``path``, then rename it there.

    An interrupted or failed write leaves whatever was at ``path`` before, and no temporary.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def read_npz(path, kind, command):
    """All arrays of an .npz file as a dict; DatasetError naming ``kind`` and ``command``
    (the ifc-bench step that makes the file) if it is missing or unreadable."""
    path = Path(path)
    if not path.is_file():
        raise DatasetError(f"{path}: no such {kind} file (run '{command}' to make one)")
    try:
        with np.load(path, allow_pickle=False) as data:
            return {name: data[name] for name in data.files}
    except Exception as exc:  # zipfile, npy-format and pickle errors alike
        raise DatasetError(f"{path}: not a readable .npz {kind} file "
                           f"({type(exc).__name__}: {exc})") from None


def write_json_atomic(path, value):
    """Write ``value`` as JSON (sorted keys, strict: no NaN or inf), atomically."""
    text = json.dumps(value, indent=2, sort_keys=True, allow_nan=False) + "\n"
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
