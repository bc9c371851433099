"""The domains of the paper's Section 4, and the chain world used for teaching.

Each function takes ``rng`` (anything :func:`numpy.random.default_rng` accepts) and
returns a :class:`~gbs_theory.problem.Problem` whose reward sample follows
:func:`~gbs_theory.domains.sample_rewards` (500 rewards including r*, similar
range and sparsity, prior proportional to sparsity) for the paper's domains:

========== ================================ ======== ======== ==============
name       constructor                      ``|X|``  ``|A|``  transitions
========== ================================ ======== ======== ==============
chain      :func:`chain_world`              32       2        deterministic
random     :func:`random_mdp`               10       5        stochastic
puddle     :func:`puddle_world`             400      4        stochastic
trap       :func:`trap_world`               900      4        deterministic
driver     :func:`driver`                   16,875   5        deterministic
grid       :func:`grid_world`               190      4        deterministic
========== ================================ ======== ======== ==============

and any Gymnasium environment that exposes its model (the toy-text family), under the
name ``"gymnasium:<id>"`` (e.g. ``"gymnasium:FrozenLake-v1"``, 16 or 64 states, 4
actions; ``"gymnasium:Taxi-v4"``, 500 states, 6 actions): :func:`gymnasium_env`, which
needs the optional ``gym`` extra.
"""

from ..problem import Problem
from ._rewards import RewardSample, sample_rewards, sparsity_level
from .chain import chain_world
from .driver import driver
from .grid import grid_world
from .gymnasium_env import GYMNASIUM_PREFIX, gymnasium_domain, gymnasium_env
from .puddle import puddle_world
from .random_mdp import random_mdp
from .trap import trap_world

__all__ = ["Problem", "chain_world", "random_mdp", "puddle_world", "trap_world", "driver", "grid_world",
           "gymnasium_env", "GYMNASIUM_PREFIX", "sample_rewards", "sparsity_level", "RewardSample", "get_domain",
           "DOMAINS"]

#: The constructor of each of the paper's domains and of the chain world, by the name :func:`get_domain` takes.
DOMAINS = {
    "chain": chain_world,
    "random": random_mdp,
    "puddle": puddle_world,
    "trap": trap_world,
    "driver": driver,
    "grid": grid_world,
}


def get_domain(name):
    """The domain constructor registered under ``name``.

    Parameters
    ----------
    name : str
        A key of ``DOMAINS``, or ``"gymnasium:<environment id>"`` (e.g.
        ``"gymnasium:FrozenLake-v1"``) for :func:`gymnasium_env` on that environment.

    Returns
    -------
    callable
        Called with keyword arguments (``rng=...`` and the constructor's own), returns a
        :class:`Problem`.

    Raises
    ------
    InvalidInputError
        If ``name`` is neither, or names an unregistered Gymnasium environment.
    OptionalDependencyError
        For a ``"gymnasium:"`` name when gymnasium is not installed.

    Examples
    --------
    >>> get_domain("chain") is chain_world, get_domain("gymnasium:FrozenLake-v1")(rng=0, n_rewards=5).mdp.n_states
    (True, 16)
    """
    from .._validation import fail

    if isinstance(name, str) and name.startswith(GYMNASIUM_PREFIX):
        return gymnasium_domain(name[len(GYMNASIUM_PREFIX):])
    if name not in DOMAINS:
        fail("name", "get_domain", f"be one of {sorted(DOMAINS)} or '{GYMNASIUM_PREFIX}<environment id>'",
             repr(name))
    return DOMAINS[name]
