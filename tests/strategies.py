"""Hypothesis strategies shared by the whole test suite."""

import warnings

import numpy as np
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from gbs_theory import FiniteMDP
from gbs_theory.errors import AxisOrderWarning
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


def _from_next_state(nxt, gamma):
    """The tables are drawn (X, A), more actions than states included: no axis order to suspect."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", AxisOrderWarning)
        return FiniteMDP.from_next_state(nxt, gamma)


@st.composite
def finite_mdps(draw, max_states=6, max_actions=3):
    """A small stochastic or deterministic FiniteMDP."""
    X = draw(st.integers(1, max_states))
    A = draw(st.integers(1, max_actions))
    gamma = draw(st.sampled_from([0.0, 0.5, 0.9, 0.95]))
    if draw(st.booleans()):
        nxt = draw(hnp.arrays(np.int64, (X, A), elements=st.integers(0, X - 1)))
        return _from_next_state(nxt, gamma)
    return FiniteMDP(draw(stochastic_matrices(A, X)), gamma)


@st.composite
def deterministic_mdps(draw, max_states=8, max_actions=3):
    X = draw(st.integers(1, max_states))
    A = draw(st.integers(1, max_actions))
    gamma = draw(st.sampled_from([0.0, 0.5, 0.9, 0.95]))
    nxt = draw(hnp.arrays(np.int64, (X, A), elements=st.integers(0, X - 1)))
    return _from_next_state(nxt, gamma)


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
