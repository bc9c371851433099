"""The puddle world (Boyan & Moore 1995; paper, Section 4.1, Fig. 5).

A 20 x 20 grid (400 states, 4 actions; layout of :mod:`gbs_theory.domains.grid`) with two
puddles and a goal in the top-right corner; discount 0.95.

* **Moves** (paper): after choosing direction ``d`` the agent rolls back one cell
  (against ``d``) with probability .06, stays with .24, moves one cell along ``d`` with
  .40, two cells with .24 and three cells with .06; a move that would leave the grid
  stops at the edge (our reading), so the probabilities of targets that coincide add up.
* **Puddles**: the cell centres are mapped onto the unit
  square, ``(u, v) = ((col + .5) / n, 1 - (row + .5) / n)`` (``v`` pointing up), and each
  puddle is Boyan & Moore's capsule of radius 0.1 around a segment, from (0.10, 0.75) to
  (0.45, 0.75) and from (0.45, 0.40) to (0.45, 0.80). Inside a puddle the penalty is
  ``-(1 - d / 0.1) ** 2``, ``d`` the distance to the segment: 0 on the puddle's edge,
  -1 on its centre line, growing with the squared distance to the nearest edge (paper).
  Where the puddles overlap the larger penalty counts, as in the continuous original.
* **Goal**: r* = +1 in the top-right cell (the only cell centre in Boyan & Moore's goal
  region ``u + v > 1.9``); not absorbing (the agent keeps collecting it).

r* is the state reward ``penalty + goal``; the sample of :mod:`~gbs_theory.domains._rewards`
resamples its non-zero values (puddle penalties and the +1).
"""

import numbers

import numpy as np
import scipy.sparse as sp

from .._rng import as_generator
from .._validation import check_scalar
from ..mdp import FiniteMDP
from ..noise import NoiseModel
from ..problem import make_problem
from ._rewards import sample_rewards
from .grid import grid_coordinates, grid_moves

__all__ = ["puddle_world", "puddle_mdp", "puddle_reward", "MOVE_PROBABILITIES", "PUDDLES", "PUDDLE_RADIUS"]

MOVE_PROBABILITIES = {-1: 0.06, 0: 0.24, 1: 0.40, 2: 0.24, 3: 0.06}
"""Probability of moving ``k`` cells along the chosen direction (``-1``: one cell back)."""
#: The centre segments ``((u0, v0), (u1, v1))`` of the two puddles, in the unit square.
PUDDLES = (((0.10, 0.75), (0.45, 0.75)), ((0.45, 0.40), (0.45, 0.80)))
#: Radius of each puddle's capsule around its segment.
PUDDLE_RADIUS = 0.1


def puddle_mdp(n=20, gamma=0.95):
    """The stochastic puddle-world MDP on an ``n x n`` grid, one sparse ``P[a]`` per action.

    Examples
    --------
    >>> mdp = puddle_mdp(n=3)
    >>> mdp.n_states, mdp.n_actions
    (9, 4)
    """
    n = check_scalar(n, "n", "puddle_mdp", kind=numbers.Integral, low=2)
    X = n * n
    rows = np.arange(X)
    P = []
    for a in range(4):
        Pa = sp.csr_array((X, X))
        for k, p in MOVE_PROBABILITIES.items():
            Pa = Pa + sp.csr_array((np.full(X, p), (rows, grid_moves(n, n, k)[:, a])), shape=(X, X))
        P.append(Pa)
    return FiniteMDP(P, gamma)


def _distance_to_segment(points, start, end):
    p, a, b = np.asarray(points), np.asarray(start), np.asarray(end)
    t = np.clip(((p - a) @ (b - a)) / ((b - a) @ (b - a)), 0.0, 1.0)
    return np.linalg.norm(p - (a + t[:, None] * (b - a)), axis=1)


def puddle_reward(n=20):
    """The true state reward r* (X,): puddle penalties in (-1, 0], +1 in the top-right cell.

    Examples
    --------
    >>> r = puddle_reward(n=4)
    >>> r.shape, float(r.max())
    ((16,), 1.0)
    """
    n = check_scalar(n, "n", "puddle_reward", kind=numbers.Integral, low=2)
    row, col = grid_coordinates(n, n)
    centres = np.stack([(col + 0.5) / n, 1.0 - (row + 0.5) / n], axis=1)
    depth = np.stack([np.clip(1.0 - _distance_to_segment(centres, a, b) / PUDDLE_RADIUS, 0.0, 1.0)
                      for a, b in PUDDLES])
    r = 0.0 - (depth ** 2).max(axis=0)  # 0.0 - x, not -x: no negative zeros outside the puddles
    r[n - 1] = 1.0
    return r


def puddle_world(*, rng=None, n=20, n_rewards=500, gamma=0.95, gamma_star=0.9, sparsity_factor=2.0):
    """The puddle world: 20 x 20 cells, 4 stochastic moves, two puddles, goal top right.

    Parameters
    ----------
    rng : seed or numpy.random.Generator, optional
        Draws the reward sample.
    n : int, default 20
        Side of the grid; the puddles scale with it (they live on the unit square).
    n_rewards : int, default 500
        Size of the reward sample, r* included.
    gamma : float, default 0.95
        Discount.
    gamma_star : float, default 0.9
        Aggregated noise model of eq. (10) (claim 12), exact.
    sparsity_factor : float, default 2.0
        See :func:`~gbs_theory.domains._rewards.sample_rewards`.

    Returns
    -------
    Problem

    Examples
    --------
    >>> p = puddle_world(rng=0, n=4, n_rewards=10)
    >>> p.mdp.n_states, p.mdp.n_actions, p.mdp.is_deterministic
    (16, 4, False)
    """
    gen = as_generator(rng)
    mdp = puddle_mdp(n, gamma)
    r_star = puddle_reward(n)
    sample = sample_rewards(r_star, n_rewards, rng=gen, sparsity_factor=sparsity_factor)
    noise = NoiseModel.aggregated(gamma_star, n_actions=4)
    n_puddle = int((r_star < 0).sum())
    description = (f"Puddle world (Boyan & Moore 1995): {n} x {n} grid, 4 moves that go back 1 / stay / go 1, 2, 3 "
                   f"cells with probabilities .06/.24/.40/.24/.06 (stopping at the edge); two capsule puddles of "
                   f"radius 0.1 on the unit square ({n_puddle} cells), penalty -(1 - d/0.1)^2 growing to -1 on the "
                   f"centre line; r* = +1 at the top-right cell (not absorbing); {n_rewards} rewards of similar "
                   f"range and sparsity, prior proportional to sparsity; discount {gamma}.")
    return make_problem("puddle", mdp, sample.rewards, true_reward_index=sample.true_index,
                        prior=sample.prior, noise=noise, description=description,
                        params={"n": n, "n_rewards": n_rewards, "gamma": gamma, "gamma_star": gamma_star,
                                "sparsity_factor": sparsity_factor})
