"""Normalisation of random seeds and independent child streams."""

import numpy as np

__all__ = ["as_generator", "spawn"]


def as_generator(rng=None):
    """Return a :class:`numpy.random.Generator` built from ``rng``.

    Parameters
    ----------
    rng : None, int, array_like of int, numpy.random.SeedSequence, numpy.random.BitGenerator or numpy.random.Generator
        Anything :func:`numpy.random.default_rng` accepts. A ``Generator`` is returned
        as is (not copied), so successive calls share its stream.
    """
    return np.random.default_rng(rng)


def spawn(seed, n):
    """Return ``n`` independent generators derived from one integer ``seed``.

    The ``i``-th generator depends only on ``seed`` and ``i``, never on ``n``, so a
    Monte-Carlo trial gets the same stream whatever the number of trials or workers.
    """
    return [np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(i,))) for i in range(n)]
