"""Exceptions and warnings of gbs-theory.

Bad input raises a subclass of :class:`ValueError`; a numerical procedure that cannot
finish (a solver that fails, a certificate whose gap is too wide) raises a subclass of
:class:`RuntimeError`. Warnings use categories of ours, so users can filter them with
``warnings.filterwarnings("ignore", category=gbs_theory.errors.GBSWarning)``.
"""

__all__ = [
    "GBSError",
    "InvalidInputError",
    "AssumptionViolationError",
    "SolverError",
    "OptionalDependencyError",
    "GBSWarning",
    "AssumptionWarning",
    "ConvergenceWarning",
    "AxisOrderWarning",
]


class GBSError(Exception):
    """Base class of every exception raised by gbs-theory."""


class InvalidInputError(GBSError, ValueError):
    """An argument does not have the shape, type or value the function requires."""


class AssumptionViolationError(InvalidInputError):
    """The input is well formed but breaks an assumption a statement of the paper needs."""


class SolverError(GBSError, RuntimeError):
    """A numerical procedure did not reach a certified answer."""


class OptionalDependencyError(GBSError, ImportError):
    """A feature needs a package of an optional extra that is not installed; the message names the extra."""


class GBSWarning(UserWarning):
    """Base class of every warning issued by gbs-theory."""


class AssumptionWarning(GBSWarning):
    """The input is usable but breaks an assumption of one of the paper's statements."""


class ConvergenceWarning(GBSWarning):
    """An iterative procedure stopped before reaching its requested accuracy."""


class AxisOrderWarning(GBSWarning):
    """An array is valid as given but its axes may be in the wrong order (the message says how to fix it)."""
