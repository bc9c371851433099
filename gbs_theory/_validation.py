"""Boundary checks with uniform error messages.

Every public function validates its arguments once, with these helpers, and hands clean
arrays inward. Messages follow one pattern: they name the argument, the value (or a
summary of it) and the rule it broke, e.g. ``"The 'gamma' parameter of FiniteMDP must
satisfy 0 <= gamma < 1; got 1.0 instead."``.
"""

import numbers

import numpy as np

from .errors import InvalidInputError

__all__ = ["fail", "as_array", "check_choice", "check_scalar", "check_array", "check_finite",
           "check_probability_vector", "check_index", "check_indices"]

# The dtype kinds an input may have to become an array of a given kind: numbers become
# floats, integers become integers, booleans stay booleans. Booleans are not numbers here
# (a mask passed as a probability is a mistake), nor are strings, complex or object arrays.
_ACCEPTED_KINDS = {"f": "fiu", "i": "iu", "u": "iu", "b": "b"}
_KIND_NAMES = {"f": "real numbers", "i": "integers", "u": "integers", "b": "booleans"}


def fail(name, owner, rule, got):
    """Raise :class:`InvalidInputError` with the house message.

    Examples
    --------
    >>> try:
    ...     fail("n_trials", "run_experiment", "be positive", -1)
    ... except InvalidInputError as e:
    ...     print(e)
    The 'n_trials' parameter of run_experiment must be positive; got -1 instead.
    """
    raise InvalidInputError(f"The '{name}' parameter of {owner} must {rule}; got {got} instead.")


def _summary(x):
    a = np.asarray(x)
    if a.ndim == 0:
        return repr(a.item())
    return f"an array of shape {a.shape} and dtype {a.dtype}"


def check_scalar(x, name, owner, *, kind=numbers.Real, low=None, high=None,
                 low_inclusive=True, high_inclusive=True):
    """Validate a real or integer scalar and return it as ``float`` or ``int``.

    Parameters
    ----------
    x : object
        The value to check.
    name, owner : str
        The argument's name and the function or class it belongs to (for the message).
    kind : type
        ``numbers.Real`` or ``numbers.Integral``.
    low, high : float or None
        Bounds; ``None`` for no bound.
    low_inclusive, high_inclusive : bool
        Whether each bound is allowed.

    Examples
    --------
    >>> check_scalar(0.25, "beta_star", "NoiseModel", low=0.0, high=1.0)
    0.25
    """
    if isinstance(x, bool) or not isinstance(x, kind):
        fail(name, owner, f"be a {'integer' if kind is numbers.Integral else 'real number'}", repr(x))
    if kind is numbers.Real and not np.isfinite(x):
        fail(name, owner, "be finite", repr(x))
    lo_ok = low is None or (x >= low if low_inclusive else x > low)
    hi_ok = high is None or (x <= high if high_inclusive else x < high)
    if not (lo_ok and hi_ok):
        left = "" if low is None else f"{low} {'<=' if low_inclusive else '<'} "
        right = "" if high is None else f" {'<=' if high_inclusive else '<'} {high}"
        fail(name, owner, f"satisfy {left}{name}{right}", repr(x))
    return int(x) if kind is numbers.Integral else float(x)


def as_array(x, name, owner, *, kind=None):
    """``numpy.asarray(x)``, refusing ragged nested sequences and, with ``kind``, foreign dtypes.

    Parameters
    ----------
    x : object
        The value to convert (not copied when already an array).
    name, owner : str
        The argument's name and the function or class it belongs to (for the message).
    kind : {"f", "i", "u", "b"} or None
        The dtype kind the caller will convert to (real, integer, unsigned, boolean); ``x``
        must then hold numbers (``"f"``: integers or reals), integers or booleans. Strings,
        complex numbers, objects and, for numbers, booleans are refused rather than cast.

    Examples
    --------
    >>> as_array([[1, 2], [3, 4]], "x", "f", kind="f").shape
    (2, 2)
    """
    try:
        a = np.asarray(x)
    except ValueError:
        fail(name, owner, "be a regular array (nested sequences of equal lengths)", _ragged_summary(x))
    if kind is not None and a.dtype.kind not in _ACCEPTED_KINDS[kind]:
        fail(name, owner, f"hold {_KIND_NAMES[kind]}", _summary_safe(x) if a.ndim == 0 else
             f"an array of dtype {a.dtype}")
    return a


def _ragged_summary(x):
    lengths = sorted({len(v) if hasattr(v, "__len__") else 0 for v in x}) if hasattr(x, "__iter__") else []
    return f"a ragged sequence (sub-sequences of lengths {lengths})" if len(lengths) > 1 else \
        "a ragged sequence (sub-sequences of unequal lengths)"


def check_choice(x, name, owner, choices):
    """Validate that ``x`` is one of the strings ``choices`` and return it.

    Examples
    --------
    >>> check_choice("first", "tie", "GBS", ("random", "first"))
    'first'
    """
    if not isinstance(x, str) or x not in choices:
        text = repr(x)
        fail(name, owner, f"be one of {tuple(choices)}",
             text if len(text) <= 80 else f"an object of type {type(x).__name__}")
    return x


def check_array(x, name, owner, *, ndim=None, dtype=np.float64, shape=None):
    """Convert ``x`` to an array of ``dtype`` and check its rank and shape.

    ``x`` must already hold values of that kind (see :func:`as_array`): numbers for a float
    dtype, integers for an integer one; a numeric string, a boolean or a complex number is
    refused, not cast.

    Parameters
    ----------
    ndim : int or tuple of int or None
        Allowed ranks.
    shape : tuple or None
        Expected shape; ``None`` entries match any length.

    Examples
    --------
    >>> check_array([[1, 0]], "signs", "f", ndim=2, dtype=np.int64).dtype
    dtype('int64')
    """
    a = as_array(x, name, owner, kind=np.dtype(dtype).kind).astype(dtype, copy=False)
    if ndim is not None:
        allowed = (ndim,) if isinstance(ndim, int) else tuple(ndim)
        if a.ndim not in allowed:
            fail(name, owner, f"have {' or '.join(map(str, allowed))} dimensions", f"shape {a.shape}")
    if shape is not None:
        if a.ndim != len(shape) or any(s is not None and s != t for s, t in zip(shape, a.shape)):
            want = "(" + ", ".join("any" if s is None else str(s) for s in shape) + (",)" if len(shape) == 1 else ")")
            fail(name, owner, f"have shape {want}", f"shape {a.shape}")
    return a


def _summary_safe(x):
    try:
        return _summary(x)
    except (TypeError, ValueError):
        return f"an object of type {type(x).__name__}"


def check_finite(a, name, owner):
    """Raise unless every entry of the float array ``a`` is finite (no NaN, no inf).

    Examples
    --------
    >>> try:
    ...     check_finite(np.array([1.0, np.nan]), "rewards", "q_values")
    ... except InvalidInputError as e:
    ...     print(e)
    The 'rewards' parameter of q_values must contain only finite values (no NaN or inf); got nan at index (1,) (1 non-finite entries) instead.
    """
    bad = ~np.isfinite(a)
    if bad.any():
        where = tuple(int(i) for i in np.argwhere(bad)[0])
        fail(name, owner, "contain only finite values (no NaN or inf)",
             f"{a[where].item()!r} at index {where} ({int(bad.sum())} non-finite entries)")
    return a


def check_probability_vector(p, name, owner, *, size=None, atol=1e-9):
    """Validate a probability vector: 1-D, finite, non-negative, summing to 1 within ``atol``.

    Returns the vector renormalised to sum to exactly 1 (in floating point).

    Examples
    --------
    >>> check_probability_vector([0.25, 0.75], "prior", "f").tolist()
    [0.25, 0.75]
    """
    p = check_array(p, name, owner, ndim=1, shape=None if size is None else (size,))
    check_finite(p, name, owner)
    if p.size == 0:
        fail(name, owner, "be non-empty", "an empty array")
    if (p < 0).any():
        i = int(np.argmin(p))
        fail(name, owner, "have non-negative entries", f"{float(p[i])!r} at index {i}")
    total = p.sum()
    if abs(total - 1.0) > atol:
        fail(name, owner, f"sum to 1 (within atol={atol})", f"a sum of {float(total)!r}")
    return p / total


def check_index(i, name, owner, n):
    """Validate an integer index in ``range(n)`` and return it as ``int``.

    Examples
    --------
    >>> check_index(np.int64(2), "true_hypothesis", "f", 3)
    2
    """
    return check_scalar(i, name, owner, kind=numbers.Integral, low=0, high=n - 1)


def check_indices(idx, name, owner, n, *, length=None):
    """Validate a 1-D array of integer indices in ``range(n)`` (of ``length`` entries when given).

    Returns it as int64. Booleans and floats are refused, even integral ones.

    Examples
    --------
    >>> check_indices([0, 2], "cells", "f", 3).tolist()
    [0, 2]
    """
    a = np.asarray(idx)
    if a.ndim != 1 or a.dtype.kind not in "iu" or (length is not None and a.size != length):
        size = "" if length is None else f" of length {length}"
        fail(name, owner, f"be a 1-D array of integers{size}", _summary_safe(idx))
    bad = (a < 0) | (a >= n)
    if bad.any():
        fail(name, owner, f"lie in range(0, {n})", f"{int(a[bad][0])!r} at index {int(np.argmax(bad))}")
    return a.astype(np.int64, copy=False)
