"""Hypothesis strategies shared by the whole test suite."""

import numpy as np
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from gbs_theory import FiniteMDP
from gbs_theory.hypotheses import HypothesisSpace

__all__ = ["stochastic_matrices", "finite_mdps", "deterministic_mdps", "sign_tables", "hypothesis_spaces",
           "priors", "seeds"]

seeds = st.integers(min_value=0, max_value=2**32 - 1)


@st.composite
def stochastic_matrices(draw, n_actions, n_states, sparse_rows=True):
    """A transition array P[a, x, y] whose rows are probability vectors (some with zeros)."""
    seed = draw(seeds)
    rng = np.random.default_rng(seed)
    P = rng.random((n_actions, n_states, n_states))
    if sparse_rows:
        P *= rng.random(P.shape) < 0.5
        P[..., 0] += (P.sum(axis=2) == 0)
    return P / P.sum(axis=2, keepdims=True)


@st.composite
def finite_mdps(draw, max_states=6, max_actions=3):
    """A small stochastic or deterministic FiniteMDP."""
    X = draw(st.integers(1, max_states))
    A = draw(st.integers(1, max_actions))
    gamma = draw(st.sampled_from([0.0, 0.5, 0.9, 0.95]))
    if draw(st.booleans()):
        nxt = draw(hnp.arrays(np.int64, (X, A), elements=st.integers(0, X - 1)))
        return FiniteMDP.from_next_state(nxt, gamma)
    return FiniteMDP(draw(stochastic_matrices(A, X)), gamma)


@st.composite
def deterministic_mdps(draw, max_states=8, max_actions=3):
    X = draw(st.integers(1, max_states))
    A = draw(st.integers(1, max_actions))
    gamma = draw(st.sampled_from([0.0, 0.5, 0.9, 0.95]))
    nxt = draw(hnp.arrays(np.int64, (X, A), elements=st.integers(0, X - 1)))
    return FiniteMDP.from_next_state(nxt, gamma)


@st.composite
def sign_tables(draw, max_hypotheses=6, max_states=6, max_actions=4, min_actions=2, assumption1=False):
    """A +-1 table signs[k, x, a] with at least one +1 per (k, x).

    With ``assumption1`` every (k, x) has exactly one +1.
    """
    K = draw(st.integers(1, max_hypotheses))
    X = draw(st.integers(1, max_states))
    A = draw(st.integers(min_actions, max_actions))
    best = draw(hnp.arrays(np.int64, (K, X), elements=st.integers(0, A - 1)))
    sets = np.zeros((K, X, A), dtype=bool)
    np.put_along_axis(sets, best[:, :, None], True, axis=2)
    if not assumption1:
        sets |= draw(hnp.arrays(np.bool_, (K, X, A)))
    return np.where(sets, 1, -1).astype(np.int8)


@st.composite
def priors(draw, size):
    """A probability vector of length ``size`` with entries bounded away from 0."""
    w = draw(hnp.arrays(np.float64, (size,), elements=st.floats(0.05, 1.0)))
    return w / w.sum()


@st.composite
def hypothesis_spaces(draw, uniform_prior=False, **table_kwargs):
    """A HypothesisSpace from a random sign table, with a random or uniform prior."""
    signs = draw(sign_tables(**table_kwargs))
    prior = None if uniform_prior else draw(priors(signs.shape[0]))
    return HypothesisSpace.from_signs(signs, prior)


__all__ += ["one_neighborly_sign_tables", "pm_one_matrices"]


def pm_one_matrices(max_rows=9, max_cols=9, min_side=1):
    """A +-1 payoff matrix of shape (R, C), ``min_side <= R <= max_rows``, ``min_side <= C <= max_cols``.

    Entries are drawn one by one (no seed), so failing examples shrink towards fewer rows,
    fewer columns and more -1 entries.
    """
    shapes = st.tuples(st.integers(min_side, max_rows), st.integers(min_side, max_cols))
    return shapes.flatmap(lambda shape: hnp.arrays(np.int8, shape, elements=st.sampled_from([-1, 1]),
                                                   fill=st.nothing()))


@st.composite
def one_neighborly_sign_tables(draw, max_hypotheses=6, max_cells=9, max_actions=3, keep_fraction=0.125):
    """A +-1 table signs[k, x, a] (Assumption 1) whose states form a tree of 1-neighbours.

    State 0 gets one optimal action per hypothesis; every later state ``j`` copies a
    parent ``j' < j`` and changes the action of one hypothesis, so ``j`` and ``j'`` are
    1-neighbours and the space is 1-neighborly (merging equal states into cells keeps the
    tree connected). There are at least ``min(K, max_cells - 1)`` edges, and the first ones
    change the hypotheses in a drawn order, so every hypothesis changes somewhere and no
    action is optimal for it everywhere (c* < 1) when ``max_cells > K``; with probability
    ``keep_fraction`` one hypothesis is left unchanged instead (it keeps its state-0 action
    everywhere, c* = 1).
    """
    K = draw(st.integers(1, max_hypotheses))
    X = draw(st.integers(min(K + 1, max_cells), max_cells))
    A = draw(st.integers(2, max_actions))
    order = draw(st.permutations(range(K)))
    if draw(st.integers(1, round(1 / keep_fraction))) == 1:
        order = order[:-1]
    best = np.zeros((X, K), dtype=np.int64)
    best[0] = draw(hnp.arrays(np.int64, (K,), elements=st.integers(0, A - 1)))
    for j in range(1, X):
        parent = draw(st.integers(0, j - 1))
        k = order[j - 1] if j - 1 < len(order) else draw(st.integers(0, K - 1))
        best[j] = best[parent]
        best[j, k] = (best[parent, k] + draw(st.integers(1, A - 1))) % A
    signs = -np.ones((K, X, A), dtype=np.int8)
    np.put_along_axis(signs, best.T[:, :, None], np.int8(1), axis=2)
    return signs
