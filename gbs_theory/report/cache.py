"""A disk cache for the expensive stages of a report, keyed by their parameters and by the code.

Hypothesis spaces, coherence LPs, verdicts and Monte-Carlo runs are pure functions of their
parameters (domain, seed, noise, trial counts, ...) *and of the code that computes them*.
So a result is stored under a hash of three things: its kind, its parameters, and
:func:`code_hash`, a hash of every source file of the ``gbs_theory`` and ``proofs_check``
packages. Editing any of those files changes every key, so a report never reads back a
result that older code computed; a second report with the same code and parameters reads
its results back in seconds.

Location: the folder given by ``--cache-dir DIR`` (``cache_dir=`` in Python), else
``$GBS_THEORY_CACHE`` if set, else ``$XDG_CACHE_HOME/gbs-theory`` (default
``~/.cache/gbs-theory``). Results of older code are never read again and can be deleted
with the folder at any time; ``--no-cache`` recomputes (and stores) every stage.
"""

import functools
import hashlib
import json
import os
import pickle
import shutil
import tempfile
from pathlib import Path

__all__ = ["Cache", "default_cache_dir", "cache_key", "code_hash", "source_hash", "CACHE_LOCATION"]

CACHE_LOCATION = "$GBS_THEORY_CACHE if set, else $XDG_CACHE_HOME/gbs-theory (by default ~/.cache/gbs-theory)"
"""Where the cache lives unless a folder is given (the commands' ``--help`` prints it)."""


def default_cache_dir():
    """The cache folder: ``$GBS_THEORY_CACHE``, else ``$XDG_CACHE_HOME/gbs-theory`` (``~/.cache/gbs-theory``)."""
    if os.environ.get("GBS_THEORY_CACHE"):
        return Path(os.environ["GBS_THEORY_CACHE"])
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "gbs-theory"


def source_hash(roots):
    """A SHA-256 hex digest of every ``*.py`` file under the folders ``roots``.

    Files are taken in the order of their paths relative to each root's parent (e.g.
    ``gbs_theory/report/cache.py``), and both that path and the file's bytes enter the
    hash, so renaming, adding, removing or editing a file changes it.
    """
    digest = hashlib.sha256()
    files = sorted((path.relative_to(Path(root).parent).as_posix(), path)
                   for root in roots for path in Path(root).rglob("*.py"))
    for relative, path in files:
        digest.update(relative.encode() + b"\0")
        digest.update(path.read_bytes() + b"\0")
    return digest.hexdigest()


@functools.cache
def code_hash():
    """:func:`source_hash` of the ``gbs_theory`` and ``proofs_check`` packages, computed once per process."""
    import gbs_theory
    import proofs_check

    return source_hash([Path(gbs_theory.__file__).parent, Path(proofs_check.__file__).parent])


def cache_key(kind, params):
    """A stable hexadecimal key for ``(kind, params)`` under the current code (:func:`code_hash`).

    ``params`` must be JSON-able (numbers, str, lists, dicts); the order of dict keys does
    not matter.
    """
    text = json.dumps({"kind": kind, "params": params, "code": code_hash()}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:24]


class Cache:
    """Pickled results on disk, keyed by ``(kind, params)`` and the code (:func:`cache_key`).

    Parameters
    ----------
    root : path-like, optional
        Folder of the cache (default :func:`default_cache_dir`).
    enabled : bool
        When False, stored results are ignored and recomputed (then stored again), which
        is what ``--no-cache`` asks for.

    Attributes
    ----------
    hits, misses : list of str
        The kinds read back and computed, in order (the report's metadata lists them).
    """

    def __init__(self, root=None, *, enabled=True):
        self.root = Path(root) if root is not None else default_cache_dir()
        self.enabled = enabled
        self.hits = []
        self.misses = []

    def contains(self, kind, params):
        """Whether :meth:`get_or_compute` would read ``(kind, params)`` back instead of computing it."""
        return self.enabled and (self.root / kind / f"{cache_key(kind, params)}.pkl").exists()

    def get_or_compute(self, kind, params, compute):
        """``compute()``'s result, read from disk when a previous call stored it under the same key."""
        path = self.root / kind / f"{cache_key(kind, params)}.pkl"
        if self.enabled and path.exists():
            with open(path, "rb") as f:
                self.hits.append(kind)
                return pickle.load(f)
        value = compute()
        self.misses.append(kind)
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
        with os.fdopen(fd, "wb") as f:
            pickle.dump(value, f, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(tmp, path)
        return value

    def directory(self, kind, params):
        """A folder owned by ``(kind, params)``, e.g. for a run that writes and resumes its own results.

        With the cache disabled the folder is emptied first, so the run starts afresh.
        """
        path = self.root / kind / cache_key(kind, params)
        if not self.enabled and path.exists():
            shutil.rmtree(path)
        path.mkdir(parents=True, exist_ok=True)
        return path
