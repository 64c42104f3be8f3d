"""The results folder: replaced only if ifc-bench made it, swapped in whole, locked for writers.

A run builds its results in a staging folder beside ``--out`` and swaps it in when complete.
On Linux the swap is one ``renameat2(RENAME_EXCHANGE)``: at every instant ``--out`` holds the
complete old results or the complete new ones. Elsewhere it falls back to two renames, with
a moment in between where ``--out`` is missing (the old results are then in the staging
folder's sibling, ``.NAME.old-*``). Every staging folder records its owner's pid, and a later
run removes those whose owner is gone, so a killed run leaves nothing behind for long.

``--out`` is replaced only when it is missing, an empty folder, or a folder with the marker
``MARKER`` that ifc-bench writes into every results folder; anything else needs ``force``.
The steps write into such folders only, too: ``evaluate``'s folder is checked as ``--out``
is, and ``record``'s and ``fit``'s file may replace only a file in a marked folder.
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import fcntl
import json
import os
import shutil
import tempfile
from pathlib import Path

from .files import fsync_directory, umask_mode, write_json_atomic

__all__ = ["MARKER", "OutputError", "check_writable", "check_replaceable",
           "check_file_replaceable", "check_out", "claim", "staged_directory", "locked",
           "update_json"]

MARKER = ".ifc-bench"
"""The file that marks a folder as an ifc-bench results folder, safe to replace."""

_OWNER = ".owner"
_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


class OutputError(ValueError):
    """An output path that ifc-bench will not replace, or cannot write."""


def _fault(step):
    """A test hook: exit at once at ``step`` if IFC_BENCH_FAULT names it (crash injection)."""
    if os.environ.get("IFC_BENCH_FAULT") == step:
        os._exit(75)


def check_replaceable(target: Path, force=False):
    """Raise OutputError unless ``target`` may be replaced by a results folder."""
    if force or not (target.exists() or target.is_symlink()):
        return
    if not target.is_dir() or target.is_symlink():
        what = "a symbolic link" if target.is_symlink() else "a file"
        raise OutputError(f"--out: {target} is {what}, not a results folder; expected a "
                          f"missing path, an empty folder or one ifc-bench made (or --force)")
    entries = [p.name for p in target.iterdir()]
    if entries and MARKER not in entries:
        shown = ", ".join(sorted(entries)[:3]) + (", ..." if len(entries) > 3 else "")
        raise OutputError(f"--out: {target} holds files ifc-bench did not make ({shown}); "
                          f"expected a missing path, an empty folder or one ifc-bench made "
                          f"(or --force)")


def check_file_replaceable(path: Path, force=False):
    """Raise OutputError unless the file ``path`` (``record``'s and ``fit``'s ``--out``) may
    be written: a new path, or a file in a folder that carries ``MARKER``."""
    path = Path(path)
    if force or not (path.exists() or path.is_symlink()) or (path.parent / MARKER).is_file():
        return
    raise OutputError(f"--out: {path} exists in a folder ifc-bench did not make; expected a "
                      f"new path, a file in an ifc-bench results folder, or --force")


def check_out(command, out, force=False):
    """OutputError, before any work, unless ``command`` may write its ``--out``:
    ``check_writable``, then ``check_replaceable`` for ``evaluate``'s folder and
    ``check_file_replaceable`` for ``record``'s and ``fit``'s file (``reproduce``'s staged
    folder checks its own)."""
    check_writable(out, folder=command in ("evaluate", "reproduce"))
    if command == "evaluate":
        check_replaceable(out, force)
    elif command in ("record", "fit"):
        check_file_replaceable(out, force)


def check_writable(path, folder):
    """OutputError, before any work, if ``--out`` cannot be written: a file path (``folder``
    False) that is a folder, a parent that is a file, or a folder without write access.
    Whether an existing results folder may be replaced is ``check_replaceable``'s call."""
    path = Path(path)
    if not path.name:
        raise OutputError(f"--out: {str(path)!r} names nothing; expected a path")
    if not folder and path.is_dir():
        raise OutputError(f"--out: {path} is a folder; expected a file path such as "
                          f"{path / 'demos.npz'}")
    existing = path.parent
    while not existing.exists():
        existing = existing.parent
    if folder and path.is_dir():
        existing = path
    if not existing.is_dir():
        raise OutputError(f"--out: {existing} is a file, so {path} cannot be written; "
                          f"expected a path under a folder")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise OutputError(f"--out: {existing} is not writable; expected a folder you may "
                          f"write to")


def _mark(folder: Path):
    """Write the marker that makes ``folder`` ifc-bench's."""
    (folder / MARKER).write_text(json.dumps({"made_by": "ifc-bench"}) + "\n")


def claim(folder):
    """Mark ``folder`` as ifc-bench's if it is new or empty (the steps record, fit and
    evaluate call it for the folder they write into), so ``reproduce`` may replace it later.
    A folder that already holds other files is left unmarked."""
    folder = Path(folder)
    try:
        if folder.exists() and any(folder.iterdir()):
            return
        folder.mkdir(parents=True, exist_ok=True)
        _mark(folder)
    except OSError as exc:
        raise OutputError(f"--out: cannot write to {folder} ({exc.strerror}); expected a "
                          f"writable folder") from None


def _alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def clean_stale(target: Path):
    """Remove the staging folders beside ``target`` that earlier, dead runs left; old
    results that the fallback swap left outside ``target`` are moved back first."""
    for stale in target.parent.glob(f".{target.name}.*-*"):
        if not stale.name.startswith((f".{target.name}.partial-", f".{target.name}.old-")):
            continue
        try:
            pid = int((stale / _OWNER).read_text())
        except (OSError, ValueError):
            pid = None
        if pid is not None and _alive(pid):
            continue
        previous = stale / "previous"
        if stale.name.startswith(f".{target.name}.old-") and previous.exists() \
                and not target.exists():
            os.replace(previous, target)      # a crash between the fallback's two renames
        shutil.rmtree(stale, ignore_errors=True)


def exchange(a: Path, b: Path) -> bool:
    """Swap two paths atomically (Linux renameat2); False where the call is not available."""
    libc_name = ctypes.util.find_library("c")
    if libc_name is None:
        return False
    libc = ctypes.CDLL(libc_name, use_errno=True)
    renameat2 = getattr(libc, "renameat2", None)
    if renameat2 is None:
        return False
    if renameat2(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    errno = ctypes.get_errno()
    if errno in (22, 38, 95):          # EINVAL, ENOSYS, EOPNOTSUPP: not on this filesystem
        return False
    raise OSError(errno, os.strerror(errno), str(b))


class staged_directory:
    """A results folder built beside ``target`` and swapped in only when complete.

    On error the old ``target`` is left untouched and the staging folder removed. Refuses
    (``OutputError``, before any work) a ``target`` that ifc-bench did not make, unless
    ``force``.
    """

    def __init__(self, target, force=False):
        self.target = Path(target)
        self.force = force

    def __enter__(self) -> Path:
        check_writable(self.target, folder=True)
        check_replaceable(self.target, self.force)
        try:
            self.target.parent.mkdir(parents=True, exist_ok=True)
            clean_stale(self.target)
            self.stage = Path(tempfile.mkdtemp(prefix=f".{self.target.name}.partial-",
                                               dir=self.target.parent))
        except OSError as exc:
            raise OutputError(f"--out: cannot write beside {self.target} ({exc.strerror}); "
                              f"expected a writable folder") from None
        os.chmod(self.stage, umask_mode(0o777))
        (self.stage / _OWNER).write_text(str(os.getpid()))
        _mark(self.stage)
        return self.stage

    def __exit__(self, exc_type, exc, tb):
        if exc_type is not None:
            shutil.rmtree(self.stage, ignore_errors=True)
            return False
        (self.stage / _OWNER).unlink()
        fsync_directory(self.stage)
        _fault("before-swap")
        if self.target.is_dir() and not self.target.is_symlink():
            if exchange(self.stage, self.target):
                _fault("after-exchange")                # the new results are in place
                shutil.rmtree(self.stage, ignore_errors=True)
            else:
                old = Path(tempfile.mkdtemp(prefix=f".{self.target.name}.old-",
                                            dir=self.target.parent))
                (old / _OWNER).write_text(str(os.getpid()))
                os.replace(self.target, old / "previous")
                os.replace(self.stage, self.target)
                shutil.rmtree(old, ignore_errors=True)
        else:
            if self.target.exists() or self.target.is_symlink():
                self.target.unlink()                    # a file, replaced under --force
            os.replace(self.stage, self.target)
        fsync_directory(self.target.parent)
        return False


@contextlib.contextmanager
def locked(folder):
    """An exclusive lock on a results folder (``flock`` on its ``.lock`` file) while held."""
    folder = Path(folder)
    with open(folder / ".lock", "a") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def update_json(path, update):
    """Read the JSON at ``path``, apply ``update(value)`` and write it back, under the lock
    of its folder, so that concurrent writers of one results folder lose nothing."""
    path = Path(path)
    with locked(path.parent):
        value = json.loads(path.read_text())
        update(value)
        write_json_atomic(path, value)
    return value
