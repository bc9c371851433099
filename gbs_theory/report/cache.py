"""A disk cache for the expensive stages of a report, keyed by their parameters.

Hypothesis spaces, coherence LPs and Monte-Carlo runs are pure functions of their
parameters (domain, seed, noise, trial counts, ...), so their results are stored under a
hash of those parameters and of the package version. A second report of the same domain
then reads them back in seconds. The location is ``$GBS_THEORY_CACHE`` if set, else
``$XDG_CACHE_HOME/gbs-theory`` (default ``~/.cache/gbs-theory``).
"""

import hashlib
import json
import os
import pickle
import shutil
import tempfile
from pathlib import Path

__all__ = ["Cache", "default_cache_dir", "cache_key"]


def default_cache_dir():
    """The cache folder: ``$GBS_THEORY_CACHE``, else ``$XDG_CACHE_HOME/gbs-theory``."""
    if os.environ.get("GBS_THEORY_CACHE"):
        return Path(os.environ["GBS_THEORY_CACHE"])
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "gbs-theory"


def cache_key(kind, params):
    """A stable hexadecimal key for ``(kind, params)``; ``params`` must be JSON-able (numbers, str, lists, dicts)."""
    from .. import __version__

    text = json.dumps({"kind": kind, "params": params, "version": __version__}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:24]


class Cache:
    """Pickled results on disk, keyed by ``(kind, params)``.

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
