"""NoiseModel: the two normalisations, per-cell values, the expert's answer distribution, validation."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from gbs_theory import AssumptionViolationError, InvalidInputError
from gbs_theory.noise import NoiseModel


def test_hand_checked_constructors():
    n = NoiseModel.per_action(beta_star=0.1, n_actions=3, beta_hat=0.2)
    # gamma = 1 - (m - 1) beta: 1 - 2 * 0.1 = 0.8 and 1 - 2 * 0.2 = 0.6.
    assert n.at(None) == pytest.approx((0.8, 0.1, 0.6, 0.2))
    assert n.model == "per_action" and n.n_actions == 3 and n.n_cells is None
    assert n.alpha == 0.1 and not n.is_exact
    a = NoiseModel.aggregated(gamma_star=0.9, n_actions=5)
    assert a.at(7) == pytest.approx((0.9, 0.1, 0.9, 0.1)) and a.is_exact and a.model == "aggregated"


def test_per_cell_values_and_alpha():
    n = NoiseModel.per_action(beta_star=[0.1, 0.3, 0.2], n_actions=2, beta_hat=0.35)
    assert n.n_cells == 3 and n.alpha == 0.3
    assert n.at(1) == pytest.approx((0.7, 0.3, 0.65, 0.35))
    assert n.gamma_star.flags.writeable is False


def test_exactness_compares_values_not_shapes():
    assert NoiseModel.per_action(beta_star=[0.1, 0.1], n_actions=2, beta_hat=0.1).is_exact
    assert not NoiseModel.per_action(beta_star=[0.1, 0.2], n_actions=2, beta_hat=0.1).is_exact


def test_hand_checked_answer_probabilities():
    n = NoiseModel.per_action(beta_star=0.1, n_actions=3)
    np.testing.assert_allclose(n.answer_probabilities(np.array([False, True, False])), [0.1, 0.8, 0.1])
    a = NoiseModel.aggregated(gamma_star=0.9, n_actions=4)
    # gamma* = 0.9 spread over two optimal actions, beta* = 0.1 over the two others.
    np.testing.assert_allclose(a.answer_probabilities(np.array([True, False, True, False])),
                               [0.45, 0.05, 0.45, 0.05])
    np.testing.assert_allclose(a.answer_probabilities(np.ones(4, dtype=bool)), [0.25] * 4)


@given(st.integers(2, 6), st.data())
def test_answer_probabilities_are_a_distribution(m, data):
    beta = data.draw(st.floats(0, 1 / (m - 1)))
    optimal_action = data.draw(st.integers(0, m - 1))
    mask = np.zeros(m, dtype=bool)
    mask[optimal_action] = True
    p = NoiseModel.per_action(beta_star=beta, n_actions=m).answer_probabilities(mask)
    assert p.sum() == pytest.approx(1.0) and (p >= 0).all()
    assert p[optimal_action] == pytest.approx(1 - (m - 1) * beta)
    several = mask | data.draw(hnp.arrays(np.bool_, m))
    q = NoiseModel.aggregated(gamma_star=1 - beta).answer_probabilities(several)
    assert q.sum() == pytest.approx(1.0) and (q >= 0).all()
    if not several.all():
        assert q[several].sum() == pytest.approx(1 - beta)


def _per_cell():
    return NoiseModel.per_action(beta_star=[0.1, 0.2], n_actions=2)


BAD = [
    ("model", lambda: NoiseModel(0.9, 0.1, model="other"),
     InvalidInputError, "The 'model' parameter of NoiseModel must be one of"),
    ("no n_actions", lambda: NoiseModel(0.9, 0.1),
     InvalidInputError, "The 'n_actions' parameter of NoiseModel must be an integer >= 2"),
    ("probability", lambda: NoiseModel(1.2, -0.2, n_actions=2),
     InvalidInputError, "The 'gamma_star' parameter of NoiseModel must lie in [0, 1]; got 1.2 instead."),
    ("nan", lambda: NoiseModel(0.9, float("nan"), n_actions=2),
     InvalidInputError, "The 'beta_star' parameter of NoiseModel must contain only finite values"),
    ("normalisation (6)", lambda: NoiseModel(0.9, 0.1, n_actions=5),
     InvalidInputError, "must satisfy gamma + (m - 1) * beta = 1 with m = 5 (eq. 6)"),
    ("normalisation (10)", lambda: NoiseModel(0.9, 0.2, model="aggregated"),
     InvalidInputError, "must satisfy gamma + beta = 1 in the aggregated model (eq. 10)"),
    ("shapes", lambda: NoiseModel([0.9, 0.8, 0.9], [0.1, 0.2], n_actions=2),
     InvalidInputError, "must be scalars or arrays of one common shape (N,), indexed by cell; got shapes"),
    ("cell missing", lambda: _per_cell().at(None),
     InvalidInputError, "The 'cell' parameter of NoiseModel.at must be a cell index in 0..1"),
    ("cell range", lambda: _per_cell().at(2),
     InvalidInputError, "The 'cell' parameter of NoiseModel.at must satisfy 0 <= cell <= 1; got 2 instead."),
    ("mask dtype", lambda: _per_cell().answer_probabilities([1, 0], cell=0),
     InvalidInputError, "The 'optimal' parameter of NoiseModel.answer_probabilities must be a boolean mask"),
    ("mask length", lambda: _per_cell().answer_probabilities(np.array([True, False, False]), cell=0),
     InvalidInputError, "must have length n_actions = 2; got length 3 instead."),
    ("mask empty", lambda: _per_cell().answer_probabilities(np.array([False, False]), cell=0),
     InvalidInputError, "must contain at least one optimal action; got an all-false mask instead."),
    ("several optimal, eq. (2)", lambda: _per_cell().answer_probabilities(np.array([True, True]), cell=0),
     AssumptionViolationError, "needs one optimal action (Assumption 1); got 2 optimal actions"),
    ("per_action beta too large for m", lambda: NoiseModel.per_action(0.3, 5),
     InvalidInputError, "The 'beta_star' parameter of NoiseModel.per_action must lie in [0, 1/(n_actions - 1)] = "
     "[0, 0.25] with n_actions = 5, so that gamma = 1 - (n_actions - 1) * beta_star >= 0; got 0.3 instead."),
    ("per_action beta_hat too large", lambda: NoiseModel.per_action(0.1, 3, beta_hat=0.6),
     InvalidInputError, "The 'beta_hat' parameter of NoiseModel.per_action must lie in [0, 1/(n_actions - 1)] = "
     "[0, 0.5] with n_actions = 3"),
    ("per_action beta above 1", lambda: NoiseModel.per_action(1.5, 2),
     InvalidInputError, "The 'beta_star' parameter of NoiseModel.per_action must lie in [0, 1]; got 1.5 instead."),
    ("per_action n_actions string", lambda: NoiseModel.per_action(0.1, "2"),
     InvalidInputError, "The 'n_actions' parameter of NoiseModel.per_action must be an integer >= 2 for the "
     "per_action model; got '2' instead."),
    ("per_action n_actions None", lambda: NoiseModel.per_action(0.1, None),
     InvalidInputError, "The 'n_actions' parameter of NoiseModel.per_action must be an integer >= 2"),
    ("per_action n_actions 2.0", lambda: NoiseModel.per_action(0.1, 2.0),
     InvalidInputError, "The 'n_actions' parameter of NoiseModel.per_action must be an integer >= 2 for the "
     "per_action model; got 2.0 instead."),
    ("per_action n_actions True", lambda: NoiseModel.per_action(0.1, True),
     InvalidInputError, "The 'n_actions' parameter of NoiseModel.per_action must be an integer >= 2 for the "
     "per_action model; got True instead."),
    ("n_actions 2.0", lambda: NoiseModel(0.9, 0.1, n_actions=2.0),
     InvalidInputError, "The 'n_actions' parameter of NoiseModel must be an integer >= 2 for the per_action model; "
     "got 2.0 instead."),
    ("aggregated n_actions 1.5", lambda: NoiseModel.aggregated(0.9, n_actions=1.5),
     InvalidInputError, "The 'n_actions' parameter of NoiseModel.aggregated must be an integer >= 1 for the "
     "aggregated model; got 1.5 instead."),
    ("aggregated n_actions True", lambda: NoiseModel.aggregated(0.9, n_actions=True),
     InvalidInputError, "The 'n_actions' parameter of NoiseModel.aggregated must be an integer >= 1"),
    ("numeric string", lambda: NoiseModel("0.9", "0.1", n_actions=2),
     InvalidInputError, "The 'gamma_star' parameter of NoiseModel must hold real numbers; got '0.9' instead."),
    ("per_action numeric string", lambda: NoiseModel.per_action("0.1", 2),
     InvalidInputError, "The 'beta_star' parameter of NoiseModel.per_action must hold real numbers; got '0.1' "
     "instead."),
    ("per_action beta_hat numeric string", lambda: NoiseModel.per_action(0.1, 2, beta_hat="0.2"),
     InvalidInputError, "The 'beta_hat' parameter of NoiseModel.per_action must hold real numbers; got '0.2'"),
    ("aggregated numeric string", lambda: NoiseModel.aggregated("0.9"),
     InvalidInputError, "The 'gamma_star' parameter of NoiseModel.aggregated must hold real numbers; got '0.9'"),
    ("per-cell strings", lambda: NoiseModel.per_action(["0.1", "0.2"], 2),
     InvalidInputError, "The 'beta_star' parameter of NoiseModel.per_action must hold real numbers; got an array "
     "of dtype <U3 instead."),
    ("bool probability", lambda: NoiseModel(True, False, n_actions=2),
     InvalidInputError, "The 'gamma_star' parameter of NoiseModel must hold real numbers; got True instead."),
    ("empty per-cell", lambda: NoiseModel.per_action([], 2),
     InvalidInputError, "The 'beta_star' parameter of NoiseModel.per_action must be a probability or a non-empty "
     "array of them, one per cell; got an empty array instead."),
    ("atol nan", lambda: NoiseModel(0.9, 0.1, n_actions=2, atol=float("nan")),
     InvalidInputError, "The 'atol' parameter of NoiseModel must be finite; got nan instead."),
    ("atol negative", lambda: NoiseModel(0.9, 0.1, n_actions=2, atol=-1.0),
     InvalidInputError, "The 'atol' parameter of NoiseModel must satisfy 0.0 <= atol; got -1.0 instead."),
    ("model not a string", lambda: NoiseModel(0.9, 0.1, n_actions=2, model=["per_action"]),
     InvalidInputError, "The 'model' parameter of NoiseModel must be one of ('per_action', 'aggregated'); got "
     "['per_action'] instead."),
]


@pytest.mark.parametrize("call, error, message", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_inputs(call, error, message):
    with pytest.raises(error) as info:
        call()
    assert message in str(info.value)
