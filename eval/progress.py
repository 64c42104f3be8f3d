"""A command's progress on stderr: numbered stage messages with the elapsed time; a bar on a tty."""

from __future__ import annotations

import sys
import time

__all__ = ["Progress"]


class Progress:
    """Stage messages on stderr, numbered, with the elapsed time (and with ``eta``, the time
    left at the mean pace so far); a bar on a terminal."""

    def __init__(self, total, quiet=False, eta=False):
        self.total, self.done, self.quiet, self.eta = total, 0, quiet, eta
        self.start = time.perf_counter()
        self.tty = sys.stderr.isatty()

    def __call__(self, message):
        self.done += 1
        if self.quiet:
            return
        width = 24
        filled = min(width, round(width * self.done / self.total))
        bar = "#" * filled + "-" * (width - filled)
        elapsed = time.perf_counter() - self.start
        left = ""
        if self.eta and self.done < self.total:  # the mean time per step so far, times those left
            left = f", ETA {elapsed / self.done * (self.total - self.done):.0f} s"
        line = (f"[{bar}] {min(self.done, self.total)}/{self.total} {message} "
                f"({elapsed:.1f} s{left})")
        if self.tty:
            sys.stderr.write("\r\033[K" + line)
        else:
            sys.stderr.write(line + "\n")
        sys.stderr.flush()

    def close(self):
        if self.tty and not self.quiet:
            sys.stderr.write("\n")
