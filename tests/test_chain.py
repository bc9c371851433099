"""The chain world: the structure its docstring promises, checked from the solved MDP."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from gbs_theory import InvalidInputError
from gbs_theory.domains import chain_world
from gbs_theory.domains.chain import RIGHT


@given(st.integers(3, 40), st.data())
def test_greedy_policies_are_thresholds(n, data):
    b_star = data.draw(st.integers(1, n - 1))
    p = chain_world(n, true_boundary=b_star)
    hs = p.hypotheses
    assert hs.n_hypotheses == n - 1 and hs.n_cells == n
    assert hs.satisfies_assumption1()
    x = np.arange(n)
    for k in range(n - 1):
        b = hs.sources[k][0] + 1
        np.testing.assert_array_equal(hs.state_signs()[k, :, RIGHT] == 1, x < b)
    np.testing.assert_array_equal(p.true_optimal_sets()[:, RIGHT], x < b_star)
    np.testing.assert_allclose(hs.prior, 1 / (n - 1))


@given(st.integers(3, 30))
def test_neighbouring_cells_differ_in_exactly_one_hypothesis(n):
    hs = chain_world(n, true_boundary=1).hypotheses
    diff = (hs.signs[:, 1:, :] != hs.signs[:, :-1, :]).any(axis=2).sum(axis=0)
    np.testing.assert_array_equal(diff, 1)


def test_true_boundary_is_drawn_from_the_rng():
    a = chain_world(16, rng=3)
    b = chain_world(16, rng=3)
    assert a.true_hypothesis == b.true_hypothesis
    drawn = {chain_world(16, rng=s).params["true_boundary"] for s in range(30)}
    assert len(drawn) > 5 and drawn <= set(range(1, 16))


@pytest.mark.parametrize("kwargs, pattern", [
    ({"n_states": 2}, r"'n_states'.*3 <= n_states; got 2"),
    ({"n_states": 8, "true_boundary": 8}, r"'true_boundary'.*1 <= true_boundary <= 7; got 8"),
    ({"n_states": 8, "beta_star": 1.5}, r"'beta_star'.*lie in \[0, 1\]; got 1.5"),
], ids=["too-short", "boundary-out-of-range", "noise-not-probability"])
def test_bad_input(kwargs, pattern):
    with pytest.raises(InvalidInputError, match=pattern):
        chain_world(**kwargs)
