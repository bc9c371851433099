"""The chain world: binary search as an IRL problem (not in the paper).

States ``0 .. n-1`` on a line, actions ``0`` (left) and ``1`` (right), deterministic moves
(bumping into an end keeps the state). Hypothesis ``b`` in ``1 .. n-1`` puts the goal on
the boundary between states ``b - 1`` and ``b``: its reward pays 1 for the action that
moves toward the boundary (right below it, left at or above it) and 0 otherwise, so its
greedy policy is the threshold ``right iff x < b`` with a unique optimal action in every
state (Assumption 1), and ``Q`` differs by exactly 1 between the two actions.

Neighbouring states ``x, x + 1`` disagree only under ``b = x + 1``, so (X, H) is
1-neighborly with N = n cells and ``|H| = n - 1``. Without the two constant thresholds
(``b = 0``, ``b = n``), no hypothesis has one action optimal everywhere, so c* < 1 and
Theorem 2 applies (docs/theory/claims.md, claim 9).
"""

import numbers

import numpy as np

from .._rng import as_generator
from .._validation import check_scalar
from ..mdp import FiniteMDP
from ..noise import NoiseModel
from ..problem import make_problem

__all__ = ["chain_world", "chain_rewards"]

LEFT, RIGHT = 0, 1


def chain_rewards(n_states):
    """The state-action rewards of every interior threshold, shape (n - 1, X, 2).

    Row ``b - 1`` is the reward of boundary ``b``.

    Examples
    --------
    >>> chain_rewards(3).tolist()  # thresholds b = 1, 2 over states 0..2, actions (left, right)
    [[[0.0, 1.0], [1.0, 0.0], [1.0, 0.0]], [[0.0, 1.0], [0.0, 1.0], [1.0, 0.0]]]
    """
    x = np.arange(n_states)[None, :]
    b = np.arange(1, n_states)[:, None]
    r = np.zeros((n_states - 1, n_states, 2))
    r[:, :, RIGHT] = x < b
    r[:, :, LEFT] = x >= b
    return r


def chain_world(n_states=32, *, rng=None, true_boundary=None, beta_star=0.1, beta_hat=None, gamma=0.95):
    """The chain world with every interior threshold as a hypothesis.

    Parameters
    ----------
    n_states : int, default 32
        Length of the chain (``n >= 3``); ``|H| = n - 1`` and ``N = n``.
    rng : seed or numpy.random.Generator, optional
        Draws the true boundary when ``true_boundary`` is None.
    true_boundary : int, optional
        ``b*`` in ``1 .. n-1``.
    beta_star, beta_hat : float
        The expert's and the learner's per-action error probabilities (two actions, so
        ``gamma = 1 - beta``); ``beta_hat`` defaults to ``beta_star`` (exact model).
    gamma : float, default 0.95
        Discount.

    Returns
    -------
    Problem
        With a uniform prior over the n - 1 thresholds.

    Examples
    --------
    >>> p = chain_world(8, true_boundary=3)
    >>> p.hypotheses.n_hypotheses, p.hypotheses.n_cells, p.true_hypothesis
    (7, 8, 2)
    """
    n = check_scalar(n_states, "n_states", "chain_world", kind=numbers.Integral, low=3)
    if true_boundary is None:
        true_boundary = int(as_generator(rng).integers(1, n))
    b_star = check_scalar(true_boundary, "true_boundary", "chain_world", kind=numbers.Integral, low=1, high=n - 1)
    x = np.arange(n)
    next_state = np.stack([np.maximum(x - 1, 0), np.minimum(x + 1, n - 1)], axis=1)
    mdp = FiniteMDP.from_next_state(next_state, gamma)
    rewards = chain_rewards(n)
    noise = NoiseModel.per_action(beta_star=beta_star, n_actions=2, beta_hat=beta_hat)
    description = (f"Chain of {n} states, actions left/right, deterministic; hypotheses are the {n - 1} interior "
                   f"thresholds (goal between two neighbouring states); true boundary b* = {b_star}; uniform prior.")
    return make_problem("chain", mdp, rewards, true_reward_index=b_star - 1, noise=noise, description=description,
                        params={"n_states": n, "true_boundary": b_star, "beta_star": beta_star,
                                "beta_hat": beta_hat, "gamma": gamma})
