"""FiniteMDP: validation, immutability, deterministic detection."""

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given

from gbs_theory import FiniteMDP, InvalidInputError

from .strategies import finite_mdps, stochastic_matrices


def test_from_next_state_builds_the_permutation_rows():
    nxt = np.array([[1, 0], [1, 1], [2, 0]])
    mdp = FiniteMDP.from_next_state(nxt, 0.9)
    assert mdp.is_deterministic and mdp.is_sparse
    np.testing.assert_array_equal(mdp.next_state, nxt)
    dense = mdp.dense_transitions()
    assert dense.shape == (2, 3, 3)
    np.testing.assert_array_equal(dense[0], [[0, 1, 0], [0, 1, 0], [0, 0, 1]])
    np.testing.assert_array_equal(dense[1], [[1, 0, 0], [0, 1, 0], [1, 0, 0]])


def test_dense_deterministic_input_is_detected():
    P = np.zeros((2, 2, 2))
    P[0, :, 0] = 1
    P[1, :, 1] = 1
    mdp = FiniteMDP(P, 0.5)
    np.testing.assert_array_equal(mdp.next_state, [[0, 1], [0, 1]])


def test_near_deterministic_rows_are_not_deterministic():
    P = np.zeros((1, 2, 2))
    P[0, 0] = [1.0, 0.0]
    P[0, 1] = [0.5, 0.5]
    assert not FiniteMDP(P, 0.5).is_deterministic


def test_mdp_is_immutable():
    mdp = FiniteMDP(np.full((1, 2, 2), 0.5), 0.5)
    with pytest.raises(AttributeError):
        mdp.gamma = 0.1
    with pytest.raises(ValueError):
        mdp.P[0, 0, 0] = 1.0


def test_input_array_is_copied():
    P = np.full((1, 2, 2), 0.5)
    mdp = FiniteMDP(P, 0.5)
    P[0, 0, 0] = 7.0
    assert mdp.P[0, 0, 0] == 0.5


@given(finite_mdps())
def test_dense_transitions_are_stochastic(mdp):
    P = mdp.dense_transitions()
    assert P.shape == (mdp.n_actions, mdp.n_states, mdp.n_states)
    np.testing.assert_allclose(P.sum(axis=2), 1.0, atol=1e-12)
    assert (P >= 0).all()


@given(stochastic_matrices(2, 4))
def test_sparse_and_dense_inputs_agree(P):
    a = FiniteMDP(P, 0.9)
    b = FiniteMDP([sp.csr_array(m) for m in P], 0.9)
    np.testing.assert_allclose(a.dense_transitions(), b.dense_transitions())


_good = np.full((2, 3, 3), 1 / 3)
_neg = _good.copy()
_neg[1, 2] = [1.5, -0.5, 0.0]
_unnorm = _good.copy()
_unnorm[0, 1, 1] = 0.5
_nan = _good.copy()
_nan[0, 0, 0] = np.nan

BAD = [
    ("rows-not-stochastic", lambda: FiniteMDP(_unnorm, 0.9), r"rows summing to 1.*sum\(P\[0, 1, :\]\)"),
    ("negative-probability", lambda: FiniteMDP(_neg, 0.9), r"non-negative entries.*P\[1, 2, 1\] = -0.5"),
    ("nan-probability", lambda: FiniteMDP(_nan, 0.9), r"finite values.*nan"),
    ("gamma-one", lambda: FiniteMDP(_good, 1.0), r"'gamma'.*0.0 <= gamma < 1.0; got 1.0"),
    ("gamma-negative", lambda: FiniteMDP(_good, -0.1), r"'gamma'.*got -0.1"),
    ("gamma-not-number", lambda: FiniteMDP(_good, "0.9"), r"'gamma'.*real number; got '0.9'"),
    ("not-square", lambda: FiniteMDP(np.full((2, 3, 2), 0.5), 0.9), r"'P'.*shape \(A, X, X\).*\(2, 3, 2\)"),
    ("wrong-rank", lambda: FiniteMDP(np.full((3, 3), 1 / 3), 0.9), r"'P'.*3 dimensions; got shape \(3, 3\)"),
    ("empty", lambda: FiniteMDP(np.zeros((0, 2, 2)), 0.9), r"'P'.*A >= 1"),
    ("sparse-shapes-differ",
     lambda: FiniteMDP([sp.eye_array(2), sp.eye_array(3)], 0.9), r"'P\[1\]'.*shape of P\[0\]"),
    ("sparse-not-stochastic",
     lambda: FiniteMDP([2 * sp.eye_array(2)], 0.9), r"rows summing to 1.*sum\(P\[0\]\[0, :\]\) = 2.0"),
    ("next-state-out-of-range",
     lambda: FiniteMDP.from_next_state(np.array([[0, 2], [1, 1]]), 0.9), r"'next_state'.*range\(0, 2\).*2 at index \(0, 1\)"),
    ("next-state-float",
     lambda: FiniteMDP.from_next_state(np.array([[0.0, 1.0]]), 0.9), r"'next_state'.*integers; got dtype float64"),
    ("next-state-rank",
     lambda: FiniteMDP.from_next_state(np.array([0, 1]), 0.9), r"'next_state'.*shape \(X, A\)"),
]


@pytest.mark.parametrize("make, pattern", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_input_raises_a_clear_error(make, pattern):
    with pytest.raises(InvalidInputError, match=pattern):
        make()
