"""Random MDPs without structure (paper, Section 4.1: ``|X|`` in {10, 50, 100}, ``|A|`` in {5, 10}).

"MDPs with no particular structure (both in terms of transitions and in terms of
rewards)". Our reading, all drawn from ``rng``:

* every row ``P[a, x, :]`` is an independent draw from the flat Dirichlet distribution
  on the simplex over X (uniform on the simplex: any state may follow any state);
* r* is a state reward with ``ceil(X / 2)`` non-zero entries, at uniformly chosen
  states, with values uniform in ``[-1, 1]`` (a sparse r*, so that the sparsity prior of
  :mod:`~gbs_theory.domains._rewards` has something to weigh);
* the discount is 0.95, as in the paper's other domains (the paper states none here).

The paper draws 10 MDPs per size and runs 200 trials on each; one call builds one MDP.
"""

import math
import numbers

import numpy as np

from .._rng import as_generator
from .._validation import check_scalar
from ..mdp import FiniteMDP
from ..noise import NoiseModel
from ..problem import make_problem
from ._rewards import sample_rewards

__all__ = ["random_mdp"]


def random_mdp(n_states=10, n_actions=5, *, rng=None, n_rewards=500, gamma=0.95, gamma_star=0.9,
               sparsity_factor=2.0):
    """A random MDP with dense Dirichlet transitions and a sparse random reward.

    Parameters
    ----------
    n_states : int, default 10
        ``|X| >= 2`` (the paper: 10, 50, 100).
    n_actions : int, default 5
        ``|A| >= 2`` (the paper: 5, 10).
    rng : seed or numpy.random.Generator, optional
        Draws the transitions, r* and the reward sample, in that order.
    n_rewards : int, default 500
        Size of the reward sample, r* included.
    gamma : float, default 0.95
        Discount.
    gamma_star : float, default 0.9
        Aggregated noise model of eq. (10) (claim 12: the paper's ``gamma* = .9`` with 5 or
        10 actions is only consistent there; with 2 actions the two models coincide); exact.
    sparsity_factor : float, default 2.0
        See :func:`~gbs_theory.domains._rewards.sample_rewards`.

    Returns
    -------
    Problem

    Examples
    --------
    >>> p = random_mdp(10, 5, rng=0, n_rewards=20)
    >>> p.mdp.n_states, p.mdp.n_actions, p.rewards.shape
    (10, 5, (20, 10))
    """
    owner = "random_mdp"
    X = check_scalar(n_states, "n_states", owner, kind=numbers.Integral, low=2)
    A = check_scalar(n_actions, "n_actions", owner, kind=numbers.Integral, low=2)
    gen = as_generator(rng)
    P = gen.dirichlet(np.ones(X), size=(A, X))
    mdp = FiniteMDP(P / P.sum(axis=2, keepdims=True), gamma)
    r_star = np.zeros(X)
    r_star[gen.choice(X, size=math.ceil(X / 2), replace=False)] = gen.uniform(-1.0, 1.0, size=math.ceil(X / 2))
    sample = sample_rewards(r_star, n_rewards, rng=gen, sparsity_factor=sparsity_factor)
    noise = NoiseModel.aggregated(gamma_star, n_actions=A)
    description = (f"Random MDP: {X} states, {A} actions, every transition row drawn from the flat Dirichlet on "
                   f"the {X} states; r* a state reward on {math.ceil(X / 2)} random states, uniform in [-1, 1]; "
                   f"{n_rewards} rewards of similar range and sparsity, prior proportional to sparsity; "
                   f"discount {gamma}.")
    return make_problem("random", mdp, sample.rewards, true_reward_index=sample.true_index,
                        prior=sample.prior, noise=noise, description=description,
                        params={"n_states": X, "n_actions": A, "n_rewards": n_rewards, "gamma": gamma,
                                "gamma_star": gamma_star, "sparsity_factor": sparsity_factor})
