"""Active reward queries (the paper's Section 3.3, "Integrating reward feedback").

Instead of asking for the action at the cell GBS would query, ``x_{t+1} = argmin_i W``,
ask for the reward at the state ``x'`` whose reward best separates the groups
``R_a = {r : pi_r(x_{t+1}) = a}``. Here a group is the set of hypotheses with the same
optimal set ``A_h(x_{t+1})`` (under Assumption 1, the same action; with several optimal
actions no reward is put in two groups). The paper leaves "best discriminates" open;
with ``P(g)`` the posterior mass of group ``g`` and ``mu_g(x'), s2_g(x')`` the posterior
mean and variance of ``r(x')`` within it:

* ``"fisher"`` (default), Fisher's discriminant ratio
  ``B(x') / (S(x') + sigmahat / 2)`` with the between-group variance
  ``B = sum_g P(g) (mu_g - mu)^2`` and the within-group variance ``S = sum_g P(g) s2_g``:
  the observation ``u ~ N(r*(x'), sigma / 2)`` (eq. 11) tells the groups apart when their
  means differ by more than the spread inside each group plus the noise;
* ``"between"``: ``B(x')`` alone, ignoring the spread.
"""

import weakref
from dataclasses import dataclass

import numpy as np

from .._validation import check_scalar, fail
from ..belief import TIE_ATOL, weighted_prediction
from .base import Queries, QueryStrategy, check_tie, tied_choice, uniforms
from .gbs import argmin_cells

__all__ = ["RewardQueries", "group_separation", "optimal_set_patterns"]

_PATTERNS = weakref.WeakKeyDictionary()

_CRITERIA = ("fisher", "between")


def optimal_set_patterns(hs):
    """A dense label of each optimal set ``A_h([x]_i)``: equal sets, equal labels; (K, N) int64, cached."""
    if hs not in _PATTERNS:
        bits = np.packbits(hs.signs > 0, axis=2).reshape(hs.n_hypotheses * hs.n_cells, -1)
        _, label = np.unique(bits, axis=0, return_inverse=True)
        _PATTERNS[hs] = label.reshape(hs.n_hypotheses, hs.n_cells)
    return _PATTERNS[hs]


def group_separation(p, groups, rewards, sigma_hat, criterion="fisher"):
    """The separation of the groups by the reward of every state.

    Parameters
    ----------
    p : ndarray of shape (T, K)
        Posteriors.
    groups : ndarray of int, shape (T, K)
        The group ``0 .. G-1`` of every hypothesis in every row.
    rewards : ndarray of shape (K, X)
    sigma_hat : float
    criterion : {"fisher", "between"}

    Returns
    -------
    ndarray of shape (T, X)
    """
    G = int(groups.max()) + 1
    weighted = p[:, :, None] * (groups[:, :, None] == np.arange(G))
    mass = weighted.sum(axis=1)
    wt = weighted.transpose(0, 2, 1)
    safe = np.where(mass > 0, mass, 1.0)[:, :, None]
    mean_g = (wt @ rewards) / safe
    mean = (p @ rewards) / p.sum(axis=1, keepdims=True)
    between = (mass[:, :, None] * (mean_g - mean[:, None, :]) ** 2).sum(axis=1)
    if criterion == "between":
        return between
    within = (mass[:, :, None] * ((wt @ rewards**2) / safe - mean_g**2)).sum(axis=1)
    return between / (np.maximum(within, 0.0) + sigma_hat / 2.0)


@dataclass(frozen=True, eq=False)
class RewardQueries(QueryStrategy):
    """Ask for the reward at the state that best separates the actions GBS is unsure of.

    Parameters
    ----------
    criterion : {"fisher", "between"}, default "fisher"
        The separation criterion (module notes).
    sigma_hat : float, default 1.0
        The learner's ``sigmahat`` of eq. (11), the noise term of the Fisher ratio;
        :func:`~gbs_theory.experiment.run_experiment` binds its own.
    tie : {"random", "first"}, default "random"
        Ties in ``argmin W`` and in the separation (within ``atol``).
    atol : float
    dtype : numpy dtype, default float32
    """

    criterion: str = "fisher"
    sigma_hat: float = 1.0
    tie: str = "random"
    atol: float = TIE_ATOL
    dtype: object = np.float32

    feedback = "reward"
    n_uniforms = 2

    def __post_init__(self):
        owner = "RewardQueries"
        if self.criterion not in _CRITERIA:
            fail("criterion", owner, f"be one of {_CRITERIA}", repr(self.criterion))
        check_scalar(self.sigma_hat, "sigma_hat", owner, low=0.0, low_inclusive=False)
        check_tie(self.tie, owner)
        check_scalar(self.atol, "atol", owner, low=0.0)

    @property
    def name(self):
        return "GBS-rewards"

    def bind(self, problem, noise, sigma_hat=None):
        return self if sigma_hat is None else RewardQueries(self.criterion, sigma_hat, self.tie, self.atol, self.dtype)

    def select_batch(self, beliefs, rngs):
        self._check_batch(beliefs, rngs)
        if beliefs.rewards is None:
            fail("beliefs", f"{self.name}.select_batch", "carry the rewards of its hypotheses", "rewards=None")
        u = uniforms(rngs, self.n_uniforms)
        hs = beliefs.hs
        p = beliefs.probabilities
        cells = argmin_cells(weighted_prediction(beliefs.action_mass(self.dtype)), u[:, 0], self.tie, self.atol)
        groups = optimal_set_patterns(hs)[:, cells].T
        score = group_separation(p, groups, beliefs.rewards, self.sigma_hat, self.criterion)
        states = tied_choice(score >= score.max(axis=1, keepdims=True) - self.atol, u[:, 1], self.tie)
        return Queries(states.astype(np.int64), np.ones(states.shape, dtype=bool))
