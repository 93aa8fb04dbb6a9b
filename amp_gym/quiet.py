"""Silence C-level output while a library prints a banner (HiGHS, PyBullet).

The command line prints JSON on stdout and at most one error line on stderr; HiGHS prints
its banner on C's stdout the first time a ``Highs`` object is made, and PyBullet prints its
build time on C's stderr when imported. ``contextlib.redirect_stdout`` cannot catch
either, so the file descriptors themselves are pointed at ``/dev/null``.
"""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Iterator

__all__ = ["c_output_silenced"]


@contextlib.contextmanager
def c_output_silenced(*fds: int) -> Iterator[None]:
    """Point the given file descriptors (default: 1, stdout) at ``/dev/null`` in the block.

    Args:
        fds: File descriptors to silence, e.g. ``1, 2`` for stdout and stderr.
    """
    fds = fds or (1,)
    sys.stdout.flush()
    sys.stderr.flush()
    saved = []
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        for fd in fds:
            try:
                saved.append((fd, os.dup(fd)))
            except OSError:  # descriptor not open: nothing to protect
                continue
            os.dup2(devnull, fd)
        yield
    finally:
        for fd, copy in saved:
            os.dup2(copy, fd)
            os.close(copy)
        os.close(devnull)
