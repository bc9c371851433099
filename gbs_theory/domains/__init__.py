"""The domains of the paper's Section 4, and the chain world used for teaching.

Each function takes ``rng`` (anything :func:`numpy.random.default_rng` accepts) and
returns a :class:`~gbs_theory.problem.Problem` whose reward sample follows
:func:`~gbs_theory.domains._rewards.sample_rewards` (500 rewards including r*, similar
range and sparsity, prior proportional to sparsity) for the paper's domains:

========== ================================ ======== ======== ==============
name       constructor                      |X|      |A|      transitions
========== ================================ ======== ======== ==============
chain      :func:`chain_world`              32       2        deterministic
random     :func:`random_mdp`               10       5        stochastic
puddle     :func:`puddle_world`             400      4        stochastic
trap       :func:`trap_world`               900      4        deterministic
driver     :func:`driver`                   16,875   5        deterministic
grid       :func:`grid_world`               190      4        deterministic
========== ================================ ======== ======== ==============
"""

from ..problem import Problem
from ._rewards import RewardSample, sample_rewards, sparsity_level
from .chain import chain_world
from .driver import driver
from .grid import grid_world
from .puddle import puddle_world
from .random_mdp import random_mdp
from .trap import trap_world

__all__ = ["Problem", "chain_world", "random_mdp", "puddle_world", "trap_world", "driver", "grid_world",
           "sample_rewards", "sparsity_level", "RewardSample", "get_domain", "DOMAINS"]

DOMAINS = {
    "chain": chain_world,
    "random": random_mdp,
    "puddle": puddle_world,
    "trap": trap_world,
    "driver": driver,
    "grid": grid_world,
}


def get_domain(name):
    """The domain constructor registered under ``name`` (see ``DOMAINS``)."""
    from .._validation import fail

    if name not in DOMAINS:
        fail("name", "get_domain", f"be one of {sorted(DOMAINS)}", repr(name))
    return DOMAINS[name]
