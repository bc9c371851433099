"""A learning problem: an MDP, the expert's reward, a reward sample and its hypothesis space."""

from dataclasses import dataclass, field

import numpy as np

from ._validation import check_index, check_probability_vector
from .hypotheses import HypothesisSpace
from .mdp import FiniteMDP
from .noise import NoiseModel
from .solve import as_state_action_rewards

__all__ = ["Problem", "make_problem"]


@dataclass(frozen=True, eq=False)
class Problem:
    """Everything a learner and its analysis need about one domain instance.

    Attributes
    ----------
    name : str
        The domain's name (``"chain"``, ``"puddle"``, ...).
    mdp : FiniteMDP
    true_reward : ndarray of shape (X,) or (X, A)
        The expert's reward ``r*``.
    rewards : ndarray of shape (K_in, X) or (K_in, X, A)
        The reward sample ``R_rho``; it contains ``r*`` at ``true_reward_index``.
    prior : ndarray of shape (K_in,)
        Prior over the sampled rewards (``p_0(r_k)``), summing to 1.
    true_reward_index : int
        Row of ``rewards`` that is ``r*``.
    hypotheses : HypothesisSpace
        H built from ``rewards``; its prior is ``prior`` merged.
    true_hypothesis : int
        Index of ``h*`` (the greedy policy of ``r*``) in ``hypotheses``.
    noise : NoiseModel
        The default noise of the domain's experiments (paper, Section 4).
    description : str
        What the instance is, with its modelling choices.
    params : dict
        The parameters that built it (for caching and reports).
    """

    name: str
    mdp: FiniteMDP
    true_reward: np.ndarray
    rewards: np.ndarray
    prior: np.ndarray
    true_reward_index: int
    hypotheses: HypothesisSpace
    true_hypothesis: int
    noise: NoiseModel
    description: str
    params: dict = field(default_factory=dict)

    def true_optimal_sets(self):
        """``A*(x)`` for every state, boolean of shape (X, A)."""
        return self.hypotheses.state_signs()[self.true_hypothesis] > 0

    def __repr__(self):
        hs = self.hypotheses
        return (f"Problem({self.name!r}, n_states={hs.n_states}, n_actions={hs.n_actions}, "
                f"n_hypotheses={hs.n_hypotheses}, n_cells={hs.n_cells})")


def make_problem(name, mdp, rewards, prior, true_reward_index, noise, description, *, params=None,
                 atol=1e-9, rtol=1e-9):
    """Solve ``mdp`` for every reward, build H, and bundle a :class:`Problem`.

    Parameters
    ----------
    name : str
    mdp : FiniteMDP
    rewards : array_like of shape (K_in, X) or (K_in, X, A)
    prior : array_like of shape (K_in,)
    true_reward_index : int
        Row of ``rewards`` that is ``r*``.
    noise : NoiseModel
    description : str
    params : dict, optional
    atol, rtol : float
        Tie tolerances of the optimal action sets.
    """
    owner = "make_problem"
    rewards = np.array(rewards, dtype=np.float64)
    as_state_action_rewards(mdp, rewards, owner=owner)
    prior = check_probability_vector(prior, "prior", owner, size=rewards.shape[0])
    k_true = check_index(true_reward_index, "true_reward_index", owner, rewards.shape[0])
    hs = HypothesisSpace.from_mdp(mdp, rewards, prior, atol=atol, rtol=rtol)
    for a in (rewards, prior):
        a.setflags(write=False)
    return Problem(name=name, mdp=mdp, true_reward=rewards[k_true], rewards=rewards, prior=prior,
                   true_reward_index=k_true, hypotheses=hs, true_hypothesis=int(hs.hypothesis_of_input[k_true]),
                   noise=noise, description=description, params=dict(params or {}))
