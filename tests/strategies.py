"""Hypothesis strategies shared by the whole test suite."""

import warnings

import numpy as np
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from gbs_theory import FiniteMDP
from gbs_theory.errors import AxisOrderWarning
from gbs_theory.hypotheses import HypothesisSpace

__all__ = ["stochastic_matrices", "finite_mdps", "deterministic_mdps", "sign_tables", "one_neighborly_sign_tables",
           "hypothesis_spaces", "priors", "posteriors", "real_arrays", "seeds"]

#: Seeds, for tests of the random streams themselves; to draw data, draw the data (it shrinks).
seeds = st.integers(min_value=0, max_value=2**32 - 1)


@st.composite
def stochastic_matrices(draw, n_actions, n_states, sparse_rows=True):
    """A transition array P[a, x, y] whose rows are probability vectors (with ``sparse_rows``, some zeros).

    Drawn as integer weights, so a failure shrinks towards rows with one successor.
    """
    low = 0 if sparse_rows else 1
    W = draw(hnp.arrays(np.int64, (n_actions, n_states, n_states), elements=st.integers(low, 9))).astype(float)
    W[..., 0] += (W.sum(axis=2) == 0)
    return W / W.sum(axis=2, keepdims=True)


def real_arrays(shape, low=-10.0, high=10.0):
    """Finite float64 arrays of ``shape`` with entries in [low, high] (no subnormals)."""
    return hnp.arrays(np.float64, shape, elements=st.floats(low, high, allow_subnormal=False))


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
def one_neighborly_sign_tables(draw, max_hypotheses=5, max_states=7, max_actions=3, assumption1=True,
                               keep_fraction=0.0):
    """A sign table whose states form a tree of 1-neighbours, so its space is 1-neighborly (Definition 2).

    State 0 draws a set for every hypothesis; every later state copies a parent state and
    changes the set of exactly one hypothesis, so each tree edge joins cells at distance 1.
    Every hypothesis is changed on some edge (hence ``X >= K + 1``): with ``assumption1``
    no hypothesis then keeps one action in every cell, so ``c* < 1`` (claim 9). With
    probability about ``keep_fraction`` the first edges skip one hypothesis instead, which
    then keeps its state-0 action everywhere unless a later edge changes it (``c* = 1``).
    The draw is structure (parents, changed hypotheses, sets), so failures shrink.
    """
    K = draw(st.integers(1, max_hypotheses))
    X = draw(st.integers(K + 1, max(K + 1, max_states)))
    A = draw(st.integers(2, max_actions))
    # sets as bit codes 1 .. 2^A - 1 (non-empty); with Assumption 1, single actions 1, 2, 4, ...
    codes = [1 << a for a in range(A)] if assumption1 else list(range(1, 2**A))
    rows = np.zeros((X, K), dtype=np.int64)
    rows[0] = draw(hnp.arrays(np.int64, (K,), elements=st.sampled_from(codes)))
    order = draw(st.permutations(range(K)))
    if keep_fraction and draw(st.integers(1, round(1 / keep_fraction))) == 1:
        order = order[:-1]
    changed = order + draw(st.lists(st.integers(0, K - 1), min_size=X - 1 - len(order), max_size=X - 1 - len(order)))
    for x, k in enumerate(changed, start=1):
        rows[x] = rows[draw(st.integers(0, x - 1))]
        others = [c for c in codes if c != rows[x, k]]
        rows[x, k] = draw(st.sampled_from(others))
    sets = (rows.T[:, :, None] >> np.arange(A)) & 1
    return np.where(sets == 1, 1, -1).astype(np.int8)


@st.composite
def priors(draw, size):
    """A probability vector of length ``size`` with entries bounded away from 0."""
    w = draw(hnp.arrays(np.float64, (size,), elements=st.floats(0.05, 1.0)))
    return w / w.sum()


@st.composite
def posteriors(draw, n_rows, size, dead=0):
    """``n_rows`` probability vectors of length ``size``, shape (n_rows, size).

    The first ``min(dead, size - 1)`` entries of every row are 0 (ruled-out hypotheses); the
    others are drawn weights, possibly 0 too, with at least one positive entry per row.
    """
    w = draw(hnp.arrays(np.float64, (n_rows, size), elements=st.floats(0.0, 1.0, allow_subnormal=False)))
    w[w < 1e-3] = 0.0
    w[:, :min(dead, size - 1)] = 0.0
    w[w.sum(axis=1) == 0, -1] = 1.0
    return w / w.sum(axis=1, keepdims=True)


@st.composite
def hypothesis_spaces(draw, uniform_prior=False, tables=None, **table_kwargs):
    """A HypothesisSpace from a sign table, with a random or uniform prior.

    The table comes from ``tables`` (a strategy) if given, else from ``sign_tables(**table_kwargs)``.
    """
    signs = draw(sign_tables(**table_kwargs) if tables is None else tables)
    prior = None if uniform_prior else draw(priors(signs.shape[0]))
    return HypothesisSpace.from_signs(signs, prior)


__all__ += ["pm_one_matrices"]


def pm_one_matrices(max_rows=9, max_cols=9, min_side=1):
    """A +-1 payoff matrix of shape (R, C), ``min_side <= R <= max_rows``, ``min_side <= C <= max_cols``.

    Entries are drawn one by one (no seed), so failing examples shrink towards fewer rows,
    fewer columns and more -1 entries.
    """
    shapes = st.tuples(st.integers(min_side, max_rows), st.integers(min_side, max_cols))
    return shapes.flatmap(lambda shape: hnp.arrays(np.int8, shape, elements=st.sampled_from([-1, 1]),
                                                   fill=st.nothing()))
