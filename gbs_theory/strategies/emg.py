"""Expected myopic gain (EMG-AQS; Cohn, Durfee & Singh 2011), the paper's expensive baseline.

The learner is uncertain only about the reward, with posterior ``p`` over the
hypotheses. The value of a fixed policy is linear in the reward, so its expected value
under ``p`` is its value under the mean reward ``rbar_p = sum_h p(h) r_h``, and the
Bayes-optimal policy ``pi_p`` is the greedy policy of ``Q*`` for ``rbar_p``. Following
Cohn et al. (2011), the gain of a query is what the learner expects to gain from acting
on the answer rather than on its current policy; for an action query at cell ``i``:

.. math::

    \\mathrm{EMG}(i) = \\sum_a P(a \\mid i, p)
        \\left[ \\bar V^{*}_{\\bar r_{p_a}} - \\bar V^{\\pi_p}_{\\bar r_{p_a}} \\right],

where ``p_a`` is the posterior after the answer ``a`` at ``[x]_i`` (update 6 or 10 with the
learner's gammahat, betahat), ``P(a | i, p) ∝ sum_h p(h) l_h(i, a)`` is the predictive
probability of that answer (``l_h = gammahat`` if ``a in A_h``, else ``betahat``;
normalised over ``a``), and ``Vbar`` is the value averaged uniformly over the states
(a uniform start distribution). Every term is ``>= 0``; EMG queries ``argmax_i``.

Cost per step and trial: one MDP solve per (cell, answer), ``N * A`` of them, batched
over trials in one :func:`~gbs_theory.solve.q_values` call, plus one policy evaluation
with ``N * A`` right-hand sides. This is the "evaluation of an MDP policy for each
state-action pair" the paper's Section 4.1 calls computationally heavy.

References
----------
R. Cohn, E. Durfee, S. Singh (2011). Comparing action-query strategies in
semi-autonomous agents. AAAI.
"""

from dataclasses import dataclass

import numpy as np

from .._validation import check_scalar, fail
from ..belief import TIE_ATOL, distinct_rows, membership_matrix
from ..mdp import FiniteMDP
from ..noise import NoiseModel
from ..problem import Problem
from ..solve import as_state_action_rewards, policy_values, q_values
from .base import Queries, QueryStrategy, check_tie, tied_choice, uniforms

__all__ = ["EMG", "hypothesis_rewards"]


def hypothesis_rewards(problem):
    """One reward per hypothesis: the prior-weighted mean of the rewards merged into it; (K, X, A).

    Action answers cannot tell merged rewards apart, so after any number of them the
    posterior inside a merged group is still the prior's, and this mean is exactly the
    group's contribution to the posterior mean reward.
    """
    if not isinstance(problem, Problem):
        fail("problem", "hypothesis_rewards", "be a Problem", f"an object of type {type(problem).__name__}")
    R = as_state_action_rewards(problem.mdp, problem.rewards, owner="hypothesis_rewards")
    hs = problem.hypotheses
    w = problem.prior
    out = np.zeros((hs.n_hypotheses,) + R.shape[1:])
    np.add.at(out, hs.hypothesis_of_input, w[:, None, None] * R)
    mass = np.bincount(hs.hypothesis_of_input, weights=w, minlength=hs.n_hypotheses)
    out /= np.where(mass > 0, mass, 1.0)[:, None, None]
    return out


@dataclass(frozen=True, eq=False)
class EMG(QueryStrategy):
    """Query the cell of largest expected myopic gain (module notes for the formula).

    Parameters
    ----------
    mdp : FiniteMDP, optional
    rewards : ndarray of shape (K, X, A), optional
        The reward of each hypothesis (:func:`hypothesis_rewards`).
    noise : NoiseModel, optional
        The learner's model, whose gammahat and betahat give the answers' likelihoods.
        :meth:`bind` fills all three from a problem.
    tie : {"random", "first"}, default "random"
        Which cell among those within ``atol`` of the largest gain.
    atol : float
    """

    mdp: FiniteMDP = None
    rewards: np.ndarray = None
    noise: NoiseModel = None
    tie: str = "random"
    atol: float = TIE_ATOL

    def __post_init__(self):
        if self.mdp is not None and not isinstance(self.mdp, FiniteMDP):
            fail("mdp", "EMG", "be a FiniteMDP", f"an object of type {type(self.mdp).__name__}")
        if self.noise is not None and not isinstance(self.noise, NoiseModel):
            fail("noise", "EMG", "be a NoiseModel", f"an object of type {type(self.noise).__name__}")
        if self.rewards is not None and (self.mdp is None or np.shape(self.rewards)[1:] != (
                self.mdp.n_states, self.mdp.n_actions)):
            fail("rewards", "EMG", "have shape (K, X, A) for the given mdp (see hypothesis_rewards)",
                 f"shape {np.shape(self.rewards)}")
        check_tie(self.tie, "EMG")
        check_scalar(self.atol, "atol", "EMG", low=0.0)

    def bind(self, problem, noise, sigma_hat=None):
        return EMG(problem.mdp, hypothesis_rewards(problem), noise, self.tie, self.atol)

    def select_batch(self, beliefs, rngs):
        self._check_batch(beliefs, rngs)
        if self.mdp is None or self.rewards is None or self.noise is None:
            fail("mdp, rewards, noise", "EMG.select_batch", "be given (EMG(mdp, rewards, noise) or "
                 "EMG().bind(problem, noise))", "None")
        u = uniforms(rngs, 1)[:, 0]
        gain = self.gains(beliefs)
        best = gain >= gain.max(axis=1, keepdims=True) - self.atol
        cells = tied_choice(best, u, self.tie)
        return Queries(cells.astype(np.int64), np.zeros(cells.shape, dtype=bool))

    def gains(self, beliefs):
        """``EMG(i)`` for every row and cell, shape (T, N); computed once per distinct row."""
        distinct, rows = distinct_rows(beliefs.log_probabilities)
        return self._gains(beliefs.hs, np.exp(distinct))[rows]

    def _gains(self, hs, p):
        mdp = self.mdp
        T, K = p.shape
        N, A, X = hs.n_cells, hs.n_actions, mdp.n_states
        R = self.rewards.reshape(K, -1)
        M = membership_matrix(hs, np.float64)
        gh = np.broadcast_to(np.asarray(self.noise.gamma_hat, dtype=float), (N,))
        bh = np.broadcast_to(np.asarray(self.noise.beta_hat, dtype=float), (N,))
        gh, bh = np.tile(gh, A), np.tile(bh, A)
        delta = p @ M
        evidence = bh + (gh - bh) * delta
        answer_p = evidence.reshape(T, A, N) / evidence.reshape(T, A, N).sum(axis=1, keepdims=True)
        mean = p @ R
        # sum_k M[k, n] p[t, k] R[k, r] as one (A N, K) @ (K, T X A) product
        weighted = (p.T[:, :, None] * R[:, None, :]).reshape(K, -1)
        approving = (M.T @ weighted).reshape(A * N, T, -1).transpose(1, 0, 2)
        after = bh[None, :, None] * mean[:, None, :] + (gh - bh)[None, :, None] * approving
        after /= evidence[:, :, None]
        after = after.reshape(T * A * N, X, mdp.n_actions)
        best = q_values(mdp, after).max(axis=2).reshape(T, A * N, X)
        policy = q_values(mdp, mean.reshape(T, X, mdp.n_actions)).argmax(axis=2)
        after = after.reshape(T, A * N, X, mdp.n_actions)
        current = policy_values(mdp, after.transpose(1, 0, 2, 3), policy).transpose(1, 0, 2)
        loss = (best - current).mean(axis=2).reshape(T, A, N)
        return (answer_p * loss).sum(axis=1)
