"""Files the command writes and reads: atomic writes, and .npz reads with errors that say why."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

__all__ = ["DatasetError", "atomic_write", "read_npz"]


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
