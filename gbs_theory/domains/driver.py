"""The driver domain (Abbeel & Ng 2004; paper, Section 4.1, Fig. 7).

A highway seen from above: five lanes, ``0`` the left shoulder, ``1, 2, 3`` the central
lanes and ``4`` the right shoulder. The agent drives faster than the traffic; other cars
drive at constant speed in the central lanes. The paper's MDP has
``|X| = 16,875 = 5 * 15**3`` states and five actions, "driving the car into each of the
5 lanes", with deterministic transitions. Our reading:

* **State** ``x = (lane, d_1, d_2, d_3)``: the agent's lane and, for each central lane
  ``j``, the distance slot ``d_j in {0, .., n_slots - 1}`` of that lane's car ahead of the
  agent (slot 0 is level with the agent). Index
  ``x = lane * n_slots**3 + d_1 * n_slots**2 + d_2 * n_slots + d_3``.
* **Action** ``a``: the lane the agent drives into; the agent is in lane ``a`` at the
  next step (``a = lane`` keeps the lane).
* **Traffic** (not described in the paper: our choice). The agent is faster than every
  car, so relative to it each car moves back one slot per step, whatever the action:
  ``d -> d - 1``; a car that has been passed (``d = 0``) is replaced by a new car entering
  at the far end, ``d -> n_slots - 1``. The three cars therefore keep their relative
  offsets and the traffic cycles with period ``n_slots``.
* **Crash rule** (our choice): the agent crashes in state ``x`` when it is in a central
  lane whose car is level with it (``d_lane = 0``). It has to leave the lane, or not enter
  it, on the step before.

The true reward is a state-action reward (``r*[x, a]``): ``-10`` in a crash state, ``-1``
on a shoulder, ``-0.1`` for a lane change (``a != lane``), summed; discount 0.95. The
sampled rewards are state-action rewards too (:mod:`gbs_theory.domains._rewards`).
"""

import numbers

import numpy as np

from .._rng import as_generator
from .._validation import check_scalar
from ..mdp import FiniteMDP
from ..noise import NoiseModel
from ..problem import make_problem
from ._rewards import sample_rewards

__all__ = ["driver", "driver_mdp", "driver_reward", "N_LANES"]

#: Lanes of the road: the two shoulders ``0`` and ``N_LANES - 1`` and the three central lanes between.
N_LANES = 5
SHOULDERS = (0, N_LANES - 1)
CRASH, SHOULDER, LANE_CHANGE = -10.0, -1.0, -0.1


def _state_grid(n_slots):
    """``(lane, d)`` of every state: lane (X,), d (X, 3) in index order."""
    lane, d1, d2, d3 = np.unravel_index(np.arange(N_LANES * n_slots ** 3), (N_LANES,) + (n_slots,) * 3)
    return lane, np.stack([d1, d2, d3], axis=1)


def driver_mdp(n_slots=15, gamma=0.95):
    """The deterministic driver MDP with ``5 * n_slots**3`` states and 5 actions.

    Returns
    -------
    FiniteMDP
        Built with :meth:`FiniteMDP.from_next_state`; ``next_state[x, a]`` is
        ``(a, advance(d_1), advance(d_2), advance(d_3))`` with
        ``advance(d) = d - 1 if d > 0 else n_slots - 1``.

    Examples
    --------
    >>> mdp = driver_mdp(n_slots=2)
    >>> mdp.n_states, mdp.n_actions, mdp.is_deterministic
    (40, 5, True)
    """
    n_slots = check_scalar(n_slots, "n_slots", "driver_mdp", kind=numbers.Integral, low=2)
    _, d = _state_grid(n_slots)
    d_next = np.where(d > 0, d - 1, n_slots - 1)
    traffic = d_next[:, 0] * n_slots ** 2 + d_next[:, 1] * n_slots + d_next[:, 2]
    next_state = traffic[:, None] + np.arange(N_LANES)[None, :] * n_slots ** 3
    return FiniteMDP.from_next_state(next_state, gamma)


def driver_reward(n_slots=15):
    """The true state-action reward ``r*[x, a]`` of shape (X, 5).

    ``-10`` if ``x`` is a crash, ``-1`` if ``x`` is on a shoulder, ``-0.1`` if ``a``
    changes lane; the three penalties add up.

    Examples
    --------
    >>> driver_reward(n_slots=2).shape
    (40, 5)
    """
    n_slots = check_scalar(n_slots, "n_slots", "driver_reward", kind=numbers.Integral, low=2)
    lane, d = _state_grid(n_slots)
    central = (lane >= 1) & (lane <= 3)
    crash = central & (d[np.arange(lane.size), np.clip(lane - 1, 0, 2)] == 0)
    shoulder = np.isin(lane, SHOULDERS)
    state_part = CRASH * crash + SHOULDER * shoulder
    change = np.arange(N_LANES)[None, :] != lane[:, None]
    return state_part[:, None] + LANE_CHANGE * change


def driver(*, rng=None, n_slots=15, n_rewards=500, gamma=0.95, gamma_star=0.9, sparsity_factor=2.0):
    """The driver domain: 16,875 states, 5 actions, deterministic (paper, Section 4.1).

    Parameters
    ----------
    rng : seed or numpy.random.Generator, optional
        Draws the reward sample.
    n_slots : int, default 15
        Distance slots per central lane; ``|X| = 5 * n_slots**3``.
    n_rewards : int, default 500
        Size of the reward sample, r* included.
    gamma : float, default 0.95
        Discount.
    gamma_star : float, default 0.9
        The expert's probability of answering an optimal action, in the aggregated noise
        model of eq. (10) (claim 12: ``gamma* = .9`` with 5 actions is only consistent
        there); exact noise model.
    sparsity_factor : float, default 2.0
        See :func:`~gbs_theory.domains._rewards.sample_rewards`.

    Returns
    -------
    Problem

    Examples
    --------
    >>> p = driver(rng=0, n_slots=2, n_rewards=10)
    >>> p.mdp.n_states, p.rewards.shape[0]
    (40, 10)
    """
    gen = as_generator(rng)
    mdp = driver_mdp(n_slots, gamma)
    r_star = driver_reward(n_slots)
    sample = sample_rewards(r_star, n_rewards, rng=gen, sparsity_factor=sparsity_factor)
    noise = NoiseModel.aggregated(gamma_star, n_actions=N_LANES)
    description = (f"Driver (Abbeel & Ng 2004): 5 lanes (two shoulders, three central) x {n_slots}^3 car slots = "
                   f"{mdp.n_states} states, action = lane to drive into, deterministic; cars move back one slot "
                   f"per step and re-enter at slot {n_slots - 1} once passed; crash = being level (slot 0) with the "
                   f"car of one's central lane; r*(x, a) = -10 crash - 1 shoulder - 0.1 lane change; "
                   f"{n_rewards} state-action rewards of similar range and sparsity, prior proportional to "
                   f"sparsity; discount {gamma}.")
    return make_problem("driver", mdp, sample.rewards, true_reward_index=sample.true_index,
                        prior=sample.prior, noise=noise, description=description,
                        params={"n_slots": n_slots, "n_rewards": n_rewards, "gamma": gamma,
                                "gamma_star": gamma_star, "sparsity_factor": sparsity_factor})
