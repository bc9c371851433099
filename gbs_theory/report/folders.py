"""Output and cache folders, checked before any computation.

A report that runs for minutes and then cannot write its pages wastes those minutes, so
:func:`build_report` and :func:`build_figures` check their folders first with
:func:`writable_folder`, which creates the folder and writes a probe file in it.
"""

import os
import tempfile
from pathlib import Path

from .._validation import fail

__all__ = ["writable_folder"]


def writable_folder(path, name, owner):
    """Create the folder ``path`` if needed and check that files can be written in it.

    Parameters
    ----------
    path : path-like
    name, owner : str
        The argument's name and its function (for the message).

    Returns
    -------
    Path

    Raises
    ------
    InvalidInputError
        If ``path`` is an existing file, or cannot be created, or is not writable; the
        message names the argument, the path and the reason the system gave.
    """
    folder = Path(path)
    if folder.exists() and not folder.is_dir():
        fail(name, owner, "be a folder (it is created if missing)", f"{str(folder)!r}, an existing file")
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(dir=folder, prefix=".write-probe-")
        os.close(fd)
        os.remove(probe)
    except OSError as e:
        fail(name, owner, "be a folder where files can be written", f"{str(folder)!r} ({e.strerror or e})")
    return folder
