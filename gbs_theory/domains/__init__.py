"""The domains of the paper's Section 4, and the chain world used for teaching.

Each function takes ``rng`` (anything :func:`numpy.random.default_rng` accepts) and
returns a :class:`~gbs_theory.problem.Problem`.
"""

from ..problem import Problem
from .chain import chain_world

__all__ = ["Problem", "chain_world", "get_domain", "DOMAINS"]

DOMAINS = {
    "chain": chain_world,
}


def get_domain(name):
    """The domain constructor registered under ``name`` (see ``DOMAINS``)."""
    from .._validation import fail

    if name not in DOMAINS:
        fail("name", "get_domain", f"be one of {sorted(DOMAINS)}", repr(name))
    return DOMAINS[name]
