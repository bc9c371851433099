"""Normalisation of random seeds and independent child streams.

:func:`as_generator` is the one gate every ``rng`` argument goes through, so a bad seed
is refused everywhere with the same message instead of whatever numpy raises.
"""

import numbers

import numpy as np

from ._validation import fail

__all__ = ["as_generator", "check_generators", "spawn"]

_RULE = ("be None, a non-negative integer seed, a sequence of them, or a numpy.random SeedSequence, "
         "BitGenerator or Generator")


def as_generator(rng=None, owner="as_generator", name="rng"):
    """Return a :class:`numpy.random.Generator` built from ``rng``.

    Parameters
    ----------
    rng : None, int, sequence of int, numpy.random.SeedSequence, numpy.random.BitGenerator or numpy.random.Generator
        ``None`` (fresh entropy), a non-negative integer seed or a non-empty sequence of
        them (as :func:`numpy.random.default_rng` reads them), or a numpy random object. A
        ``Generator`` is returned as is (not copied), so successive calls share its stream.
    owner, name : str
        The function and argument ``rng`` was given to, for the error message.

    Raises
    ------
    InvalidInputError
        For anything else: strings, floats (even integral ones), booleans, negative integers,
        empty or nested sequences.

    Examples
    --------
    >>> g = as_generator(0)
    >>> float(g.random()) == float(as_generator(0).random()), as_generator(g) is g
    (True, True)
    """
    if rng is None or isinstance(rng, (np.random.Generator, np.random.BitGenerator, np.random.SeedSequence)):
        return np.random.default_rng(rng)
    if _is_seed(rng):
        return np.random.default_rng(int(rng))
    if isinstance(rng, (list, tuple, np.ndarray)) and len(rng) and all(_is_seed(s) for s in np.ravel(rng)) \
            and np.ndim(rng) == 1:
        return np.random.default_rng([int(s) for s in rng])
    fail(name, owner, _RULE, _describe(rng))


def _is_seed(x):
    return isinstance(x, numbers.Integral) and not isinstance(x, (bool, np.bool_)) and x >= 0


def _describe(x):
    if isinstance(x, (str, numbers.Number, np.bool_)):
        return repr(x)
    if isinstance(x, (list, tuple, np.ndarray)):
        return f"a {type(x).__name__} {x!r}" if np.size(x) <= 8 else f"a {type(x).__name__} of {np.size(x)} items"
    return f"an object of type {type(x).__name__}"


def check_generators(rngs, owner, n=None, name="rngs"):
    """Validate a sequence of ``numpy.random.Generator`` objects (``n`` of them when given) and return it.

    Examples
    --------
    >>> import numpy as np
    >>> len(check_generators([np.random.default_rng(0)] * 2, "run", n=2))
    2
    """
    if not isinstance(rngs, (list, tuple, np.ndarray)):
        fail(name, owner, "be a sequence of numpy.random.Generator objects", f"an object of type {type(rngs).__name__}")
    if n is not None and len(rngs) != n:
        fail(name, owner, f"hold one generator per row ({n})", f"{len(rngs)} generators")
    for i, g in enumerate(rngs):
        if not isinstance(g, np.random.Generator):
            fail(name, owner, "hold numpy.random.Generator objects (build them with numpy.random.default_rng)",
                 f"an object of type {type(g).__name__} at index {i}")
    return rngs


def spawn(seed, n):
    """Return ``n`` independent generators derived from one integer ``seed``.

    The ``i``-th generator depends only on ``seed`` and ``i``, never on ``n``, so a
    Monte-Carlo trial gets the same stream whatever the number of trials or workers.

    Examples
    --------
    >>> a, b = spawn(7, 2)
    >>> float(spawn(7, 5)[1].random()) == float(b.random())  # the i-th stream does not depend on n
    True
    """
    return [np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(i,))) for i in range(n)]
