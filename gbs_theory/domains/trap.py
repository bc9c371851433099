"""The trap world (Judah et al. 2011; paper, Section 4.1, Fig. 6).

A 30 x 30 grid (900 states, 4 deterministic moves; layout of
:mod:`gbs_theory.domains.grid`) split into 3 x 3 rooms of 10 x 10 cells; the goal is the
bottom-right cell; discount 0.95; r* = 1 at the goal, 0 elsewhere. The paper shows the
layout only in its Fig. 6, and no public code exists, so the
layout is ours:

* **Rooms** ``(i, j)``, ``i`` the room row from the top, ``j`` the room column from the
  left. The **trap rooms** are ``TRAP_ROOMS = ((0, 1), (1, 0), (1, 2))``: the top-middle,
  middle-left and middle-right rooms, no two of them adjacent. Every other room is safe.
* **Walls** ("dark lines", which the agent cannot cross) separate two adjacent safe
  rooms, except for a **door** of two cells in the middle of their shared side (cells 4
  and 5 of the 10). The side between a trap room and a safe room is a "dotted line":
  no wall, the agent can step into the trap room anywhere along it.
* **Traps**: inside a trap room, every move that would leave the room is blocked (the
  agent stays) except from the room's bottom-left cell, from which the agent may step
  left or down into the neighbouring room. So the top-left and top-right safe rooms,
  whose only neighbours are trap rooms, can be left only through a trap.
* The outer edge stops every move; the goal is not absorbing.

With this layout every way to the goal from the top-left and top-right rooms runs
through a trap and out of its bottom-left cell.
"""

import numbers

import numpy as np

from .._rng import as_generator
from .._validation import check_scalar
from ..mdp import FiniteMDP
from ..noise import NoiseModel
from ..problem import make_problem
from ._rewards import sample_rewards
from .grid import DIRECTIONS, DOWN, LEFT, grid_coordinates, grid_moves

__all__ = ["trap_world", "trap_mdp", "TRAP_ROOMS"]

#: The trap rooms ``(room row, room column)`` from the top left: top-middle, middle-left, middle-right.
TRAP_ROOMS = ((0, 1), (1, 0), (1, 2))
N_ROOMS = 3


def _room_moves(room, is_trap):
    """``next_state`` (X, 4) of the trap world, for rooms of side ``room``."""
    n = N_ROOMS * room
    row, col = grid_coordinates(n, n)
    target = grid_moves(n, n)
    t_row, t_col = np.divmod(target, n)
    here = (row // room)[:, None], (col // room)[:, None]
    there = t_row // room, t_col // room
    crosses = (here[0] != there[0]) | (here[1] != there[1])
    trap_here = is_trap[here]
    trap_there = is_trap[there]
    local = np.stack([row % room, col % room], axis=1)[:, None, :]
    door_cell = np.isin(np.where(DIRECTIONS[None, :, 0] != 0, local[..., 1], local[..., 0]),
                        (room // 2 - 1, room // 2))
    bottom_left = (local[..., 0] == room - 1) & (local[..., 1] == 0)
    exit_move = bottom_left & np.isin(np.arange(4), (LEFT, DOWN))[None, :]
    allowed = np.where(trap_here, exit_move, trap_there | door_cell)
    return np.where(crosses & ~allowed, np.arange(n * n)[:, None], target)


def trap_mdp(room=10, gamma=0.95):
    """The deterministic trap-world MDP on a ``3 room x 3 room`` grid, traps ``TRAP_ROOMS``.

    Parameters
    ----------
    room : int, default 10
        Side of a room (at least 2, so that doors and bottom-left exits exist).
    gamma : float, default 0.95

    Examples
    --------
    >>> mdp = trap_mdp(room=2)
    >>> mdp.n_states, mdp.n_actions
    (36, 4)
    """
    room = check_scalar(room, "room", "trap_mdp", kind=numbers.Integral, low=2)
    is_trap = np.zeros((N_ROOMS, N_ROOMS), dtype=bool)
    is_trap[tuple(np.array(TRAP_ROOMS).T)] = True
    return FiniteMDP.from_next_state(_room_moves(room, is_trap), gamma)


def trap_world(*, rng=None, room=10, n_rewards=500, gamma=0.95, gamma_star=0.9, sparsity_factor=2.0):
    """The trap world: 30 x 30 cells in 9 rooms, three of them traps, goal bottom right.

    Parameters
    ----------
    rng : seed or numpy.random.Generator, optional
        Draws the reward sample.
    room : int, default 10
        Side of a room; the grid is ``3 room x 3 room``.
    n_rewards : int, default 500
        Size of the reward sample, r* included. r* is one-hot, so the sample is made of
        one- and two-hot rewards of value 1 (see :mod:`~gbs_theory.domains._rewards`).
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
    >>> p = trap_world(rng=0, room=2, n_rewards=10)
    >>> p.mdp.n_states, p.mdp.is_deterministic
    (36, True)
    """
    gen = as_generator(rng)
    mdp = trap_mdp(room, gamma)
    r_star = np.zeros(mdp.n_states)
    r_star[-1] = 1.0
    sample = sample_rewards(r_star, n_rewards, rng=gen, sparsity_factor=sparsity_factor)
    noise = NoiseModel.aggregated(gamma_star, n_actions=4)
    n = N_ROOMS * room
    description = (f"Trap world (Judah et al. 2011): {n} x {n} grid in 3 x 3 rooms of {room} x {room}, 4 "
                   f"deterministic moves; walls between safe rooms with a 2-cell door in the middle of each shared "
                   f"side; trap rooms {TRAP_ROOMS} (room row, column from the top left) open to enter from any "
                   f"neighbouring safe room, left only from their bottom-left cell (stepping left or down); r* = 1 at "
                   f"the bottom-right goal (not absorbing), 0 elsewhere; {n_rewards} rewards of similar range and "
                   f"sparsity, prior proportional to sparsity; discount {gamma}.")
    return make_problem("trap", mdp, sample.rewards, true_reward_index=sample.true_index,
                        prior=sample.prior, noise=noise, description=description,
                        params={"room": room, "n_rewards": n_rewards, "gamma": gamma, "gamma_star": gamma_star,
                                "sparsity_factor": sparsity_factor})
