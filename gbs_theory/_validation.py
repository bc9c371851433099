"""Boundary checks with uniform error messages.

Every public function validates its arguments once, with these helpers, and hands clean
arrays inward. Messages follow one pattern: they name the argument, the value (or a
summary of it) and the rule it broke, e.g. ``"The 'gamma' parameter of FiniteMDP must
satisfy 0 <= gamma < 1; got 1.0 instead."``.
"""

import numbers

import numpy as np

from .errors import InvalidInputError

__all__ = ["fail", "check_scalar", "check_array", "check_finite", "check_probability_vector", "check_index"]


def fail(name, owner, rule, got):
    """Raise :class:`InvalidInputError` with the house message."""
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


def check_array(x, name, owner, *, ndim=None, dtype=np.float64, shape=None):
    """Convert ``x`` to an array of ``dtype`` and check its rank and shape.

    Parameters
    ----------
    ndim : int or tuple of int or None
        Allowed ranks.
    shape : tuple or None
        Expected shape; ``None`` entries match any length.
    """
    try:
        a = np.asarray(x, dtype=dtype)
    except (TypeError, ValueError):
        fail(name, owner, f"be convertible to an array of {np.dtype(dtype).name}", _summary_safe(x))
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
    """Raise unless every entry of the float array ``a`` is finite (no NaN, no inf)."""
    bad = ~np.isfinite(a)
    if bad.any():
        where = tuple(int(i) for i in np.argwhere(bad)[0])
        fail(name, owner, "contain only finite values (no NaN or inf)",
             f"{a[where].item()!r} at index {where} ({int(bad.sum())} non-finite entries)")
    return a


def check_probability_vector(p, name, owner, *, size=None, atol=1e-9):
    """Validate a probability vector: 1-D, finite, non-negative, summing to 1 within ``atol``.

    Returns the vector renormalised to sum to exactly 1 (in floating point).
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
    """Validate an integer index in ``range(n)`` and return it as ``int``."""
    return check_scalar(i, name, owner, kind=numbers.Integral, low=0, high=n - 1)
