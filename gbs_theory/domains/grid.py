"""Grid worlds: the moves shared by the grid domains, and the 19 x 10 grid of Section 4.2.

Layout, used by every grid domain (puddle, trap and this one): cell ``(row, col)`` with
row 0 at the *top*, state index ``x = row * n_cols + col``; the four actions are
``UP, RIGHT, DOWN, LEFT = 0, 1, 2, 3``. A move into the outer edge stops at the edge (the
agent stays in the last cell it could reach).

The grid world of Section 4.2 (paper, Fig. 9) is a 19 x 10 grid (19 columns, 10 rows)
in which the agent must reach the top-right corner. The paper says no more; our reading:
deterministic moves, discount 0.95, r* = 1 at the goal and 0 elsewhere (a state reward),
and the goal is not absorbing (the agent keeps collecting its reward there by pushing
into the corner). Figure 11 contrasts this sparse reward with a dense, shaped one
(Ng et al. 1999) and asks the expert for *rewards*, ``u ~ N(r*(x), sigma / 2)`` (eq. 11):
the shaped reward must stay a state reward ``r(x)``. ``shaped=True`` turns every sampled
reward ``r_k`` into ``r_k(x) + Phi_k(x)``, ``Phi_k(x) = -(Manhattan distance from x to the
nearest state where r_k is non-zero)``, i.e. each reward is shaped towards its own goals.
Why not Ng et al.'s potential term ``gamma Phi(y) - Phi(x)``: it depends on the move, so it
gives state-action rewards, and reward answers ``r(x)`` would be undefined. Why each
reward its own potential: one potential shared by all rewards (r*'s) shifts every reward
of a state by the same known amount, so a reward answer would tell exactly what it tells
in the sparse case and Figure 11(b) could not differ from 11(a); the paper says that with
the shaped reward "convergence is extremely fast even in the presence of random
sampling", which holds when an answer at any state tells the distance to the goal. The
shaped r* pays 1 at the goal and ``-d(x, goal)`` elsewhere; its optimal sets are those of
the sparse r* (every shortest move to the goal raises both terms at once; tested). Not so
for every sampled reward: one paying at one state keeps its optimal sets, one paying at two
may not (on the sample of ``rng=0``, 109 of the 254 two-state rewards change), so H is
built from the shaped rewards themselves. The prior stays the
sparsity prior of the underlying sparse rewards, as the shaped ones have no zero entry.
"""

import numbers

import numpy as np

from .._rng import as_generator
from .._validation import check_scalar
from ..mdp import FiniteMDP
from ..noise import NoiseModel
from ..problem import make_problem
from ._rewards import sample_rewards

__all__ = ["grid_world", "grid_moves", "grid_coordinates", "goal_distances", "UP", "RIGHT", "DOWN", "LEFT",
           "DIRECTIONS"]

#: The four actions of a grid, in this order; rows are numbered from the top, so ``UP`` lowers the row.
UP, RIGHT, DOWN, LEFT = 0, 1, 2, 3
DIRECTIONS = np.array([[-1, 0], [0, 1], [1, 0], [0, -1]])
"""``DIRECTIONS[a]`` is the ``(d_row, d_col)`` of action ``a``."""


def grid_coordinates(n_rows, n_cols):
    """``(row, col)`` of every state, two int arrays of shape (n_rows * n_cols,).

    Examples
    --------
    >>> [c.tolist() for c in grid_coordinates(2, 3)]
    [[0, 0, 0, 1, 1, 1], [0, 1, 2, 0, 1, 2]]
    """
    return np.divmod(np.arange(n_rows * n_cols), n_cols)


def grid_moves(n_rows, n_cols, distance=1):
    """Successors after moving ``distance`` cells in each direction, stopping at the edge.

    Parameters
    ----------
    n_rows, n_cols : int
    distance : int, default 1
        Number of cells; a negative distance moves backwards (against the direction).

    Returns
    -------
    ndarray of int64, shape (X, 4)
        ``next_state[x, a]``.

    Examples
    --------
    >>> grid_moves(2, 2).tolist()  # next_state[a, x], actions UP, RIGHT, DOWN, LEFT
    [[0, 1, 2, 0], [1, 1, 3, 0], [0, 3, 2, 2], [1, 3, 3, 2]]
    """
    row, col = grid_coordinates(n_rows, n_cols)
    r = np.clip(row[:, None] + distance * DIRECTIONS[None, :, 0], 0, n_rows - 1)
    c = np.clip(col[:, None] + distance * DIRECTIONS[None, :, 1], 0, n_cols - 1)
    return r * n_cols + c


def goal_distances(goals, n_rows, n_cols):
    """Manhattan distance from every state to the nearest goal of each row.

    Parameters
    ----------
    goals : ndarray of bool, shape (K, X)
        The goal states of each row; every row has at least one.
    n_rows, n_cols : int

    Returns
    -------
    ndarray of float64, shape (K, X)
        ``min_{g : goals[k, g]} |row(x) - row(g)| + |col(x) - col(g)|``; the grid has no walls,
        so this is also the number of moves to the nearest goal.

    Examples
    --------
    >>> import numpy as np
    >>> goal_distances(np.array([[True, False, False, False]]), 2, 2).tolist()  # goal at the top left
    [[0.0, 1.0, 1.0, 2.0]]
    """
    row, col = grid_coordinates(n_rows, n_cols)
    d = np.abs(row[:, None] - row[None, :]) + np.abs(col[:, None] - col[None, :])
    return np.where(goals[:, None, :], d[None], np.iinfo(d.dtype).max).min(axis=2).astype(float)


def grid_world(*, rng=None, n_cols=19, n_rows=10, n_rewards=500, shaped=False, gamma=0.95, gamma_star=0.9,
               sparsity_factor=2.0):
    """The grid world of Section 4.2: reach the top-right corner of a 19 x 10 grid.

    Parameters
    ----------
    rng : seed or numpy.random.Generator, optional
        Draws the reward sample.
    n_cols, n_rows : int, default 19 and 10
        Width (at least 2) and height (at least 1).
    n_rewards : int, default 500
        Size of the reward sample, r* included.
    shaped : bool, default False
        Shape every reward towards its own goals (module docstring): dense state rewards.
    gamma : float, default 0.95
        Discount.
    gamma_star : float, default 0.9
        Aggregated noise model of eq. (10) (claim 12), exact.
    sparsity_factor : float, default 2.0
        See :func:`~gbs_theory.domains._rewards.sample_rewards`.

    Returns
    -------
    Problem
        ``true_reward`` of shape (X,).

    Examples
    --------
    >>> p = grid_world(rng=0, n_cols=3, n_rows=2, n_rewards=10)
    >>> p.mdp.n_states, p.mdp.n_actions, p.rewards.shape[0]
    (6, 4, 10)
    """
    owner = "grid_world"
    n_cols = check_scalar(n_cols, "n_cols", owner, kind=numbers.Integral, low=2)
    n_rows = check_scalar(n_rows, "n_rows", owner, kind=numbers.Integral, low=1)
    gen = as_generator(rng)
    next_state = grid_moves(n_rows, n_cols)
    mdp = FiniteMDP.from_next_state(next_state, gamma)
    goal = n_cols - 1
    r_star = np.zeros(n_rows * n_cols)
    r_star[goal] = 1.0
    sample = sample_rewards(r_star, n_rewards, rng=gen, sparsity_factor=sparsity_factor)
    rewards = sample.rewards
    if shaped:
        rewards = rewards - goal_distances(rewards != 0, n_rows, n_cols)
    noise = NoiseModel.aggregated(gamma_star, n_actions=4)
    description = (f"Grid world of Section 4.2: {n_cols} x {n_rows} cells, 4 deterministic moves (stopping at the "
                   f"edge), goal at the top-right corner (not absorbing), r* = 1 at the goal; {n_rewards} rewards of "
                   f"similar range and sparsity, prior proportional to sparsity"
                   + ("; every reward shaped into a dense state reward r(x) - (Manhattan distance from x to the "
                      "nearest state r pays), so r* = 1 at the goal and -distance to it elsewhere (same optimal "
                      "policy as the sparse r*; the prior is the sparse rewards')" if shaped else "")
                   + f"; discount {gamma}.")
    return make_problem("grid", mdp, rewards, true_reward_index=sample.true_index,
                        prior=sample.prior, noise=noise, description=description,
                        params={"n_cols": n_cols, "n_rows": n_rows, "n_rewards": n_rewards, "shaped": bool(shaped),
                                "gamma": gamma, "gamma_star": gamma_star, "sparsity_factor": sparsity_factor})
