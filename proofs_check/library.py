"""The library's modules that a check evaluates, imported when present.

The checks compare the library's computations (c*, epsilon, the bounds, the belief
update) with exact enumeration. A module that is not installed is reported as not
cross-checked, never replaced.
"""

import importlib

__all__ = ["module", "missing_note"]


def module(name):
    """``gbs_theory.<name>``, or None when that module does not exist.

    Examples
    --------
    >>> module("coherence").__name__, module("no_such_module")
    ('gbs_theory.coherence', None)
    """
    full = f"gbs_theory.{name}"
    try:
        return importlib.import_module(full)
    except ModuleNotFoundError as e:
        if e.name != full:
            raise
        return None


def missing_note(name):
    """The sentence a check's evidence gets when ``gbs_theory.<name>`` is missing.

    Examples
    --------
    >>> missing_note("coherence")
    "gbs_theory.coherence is not available, so the library's computation was not cross-checked."
    """
    return f"gbs_theory.{name} is not available, so the library's computation was not cross-checked."
