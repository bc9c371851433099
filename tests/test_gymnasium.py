"""Gymnasium environments as MDPs and as domains: hand-checked models, end-to-end runs, clear errors.

gymnasium is a declared dev dependency (the ``gym`` extra), so these tests fail, rather than
skip, when it is missing.
"""

import sys

import gymnasium
import numpy as np
import pytest

import gbs_theory as gt
from gbs_theory import FiniteMDP, InvalidInputError
from gbs_theory.domains import get_domain, gymnasium_env
from gbs_theory.errors import OptionalDependencyError
from gbs_theory.solve import solve_optimal_sets

LEFT, DOWN, RIGHT, UP = 0, 1, 2, 3  # FrozenLake's actions
THIRD = 1 / 3


def model(env_id, **kwargs):
    env = gymnasium.make(env_id, **kwargs)
    try:
        return FiniteMDP.from_gymnasium(env, 0.95)
    finally:
        env.close()


def row(P, a, x):
    """The non-zero entries of P[a, x, :] as {next state: probability}."""
    return {int(y): float(P[a, x, y]) for y in np.flatnonzero(P[a, x])}


# ---------------------------------------------------------------- the models, hand-checked

def test_frozenlake_4x4_slippery_cells():
    # SFFF / FHFH / FFFH / HFFG: holes 5, 7, 11, 12, goal 15; a move slips to either side with 1/3 each.
    mdp, reward, terminal = model("FrozenLake-v1")
    P = mdp.dense_transitions()
    assert (mdp.n_states, mdp.n_actions, mdp.is_deterministic) == (16, 4, False)
    np.testing.assert_array_equal(np.flatnonzero(terminal), [5, 7, 11, 12, 15])
    # From the start, LEFT slips UP (stays), LEFT (stays) or DOWN: Gymnasium lists state 0 twice.
    assert row(P, LEFT, 0) == pytest.approx({0: 2 * THIRD, 4: THIRD}, abs=1e-15)
    assert row(P, DOWN, 0) == pytest.approx({0: THIRD, 4: THIRD, 1: THIRD}, abs=1e-15)
    # Next to the goal: RIGHT from 14 reaches 15 (reward 1) with 1/3, else DOWN (stays) or UP to 10.
    assert row(P, RIGHT, 14) == pytest.approx({14: THIRD, 15: THIRD, 10: THIRD}, abs=1e-15)
    assert reward[14, RIGHT] == pytest.approx(THIRD, abs=1e-15)
    assert reward[14, UP] == pytest.approx(THIRD, abs=1e-15)  # slips RIGHT into the goal
    assert reward[14, LEFT] == 0.0
    # Holes and goal are absorbing with reward 0; only moves into the goal pay.
    for x in (5, 15):
        assert all(row(P, a, x) == {x: 1.0} for a in range(4))
    assert set(zip(*np.nonzero(reward))) == {(14, DOWN), (14, RIGHT), (14, UP)}


def test_frozenlake_4x4_not_slippery_is_deterministic():
    mdp, reward, terminal = model("FrozenLake-v1", is_slippery=False)
    assert mdp.is_deterministic
    np.testing.assert_array_equal(mdp.next_state[0], [0, 4, 1, 0])  # LEFT, DOWN, RIGHT, UP from the corner
    np.testing.assert_array_equal(mdp.next_state[14], [13, 14, 15, 10])
    assert set(zip(*np.nonzero(reward))) == {(14, RIGHT)} and reward[14, RIGHT] == 1.0


def test_frozenlake_8x8_slippery_cells():
    mdp, reward, terminal = model("FrozenLake-v1", map_name="8x8")
    P = mdp.dense_transitions()
    assert (mdp.n_states, mdp.n_actions) == (64, 4)
    # Holes of the 8x8 map, and the goal 63.
    np.testing.assert_array_equal(np.flatnonzero(terminal), [19, 29, 35, 41, 42, 46, 49, 52, 54, 59, 63])
    # RIGHT from 62 (bottom row): DOWN stays, RIGHT reaches the goal, UP falls into hole 54.
    assert row(P, RIGHT, 62) == pytest.approx({62: THIRD, 63: THIRD, 54: THIRD}, abs=1e-15)
    assert reward[62, RIGHT] == pytest.approx(THIRD, abs=1e-15)
    # From the start corner, UP slips LEFT (stays), UP (stays) or RIGHT.
    assert row(P, UP, 0) == pytest.approx({0: 2 * THIRD, 1: THIRD}, abs=1e-15)
    # The goal is reached from 55 (above it) by DOWN or a slip from LEFT or RIGHT, and from 62 (left of it).
    assert set(zip(*np.nonzero(reward))) == {(55, DOWN), (55, LEFT), (55, RIGHT), (62, DOWN), (62, RIGHT), (62, UP)}


def test_taxi_cells():
    env = gymnasium.make("Taxi-v4")
    encode = env.unwrapped.encode  # (taxi row, taxi column, passenger location (4 = in the taxi), destination)
    mdp, reward, terminal = FiniteMDP.from_gymnasium(env, 0.95)
    assert (mdp.n_states, mdp.n_actions, mdp.is_deterministic) == (500, 6, True)
    # The episode ends when the passenger is dropped at its destination: four states, one per location.
    delivered = [encode(0, 0, 0, 0), encode(0, 4, 1, 1), encode(4, 0, 2, 2), encode(4, 3, 3, 3)]
    np.testing.assert_array_equal(np.flatnonzero(terminal), sorted(delivered))
    loaded = encode(0, 0, 4, 0)  # at R with the passenger aboard, destination R
    assert mdp.next_state[loaded, 5] == encode(0, 0, 0, 0) and reward[loaded, 5] == 20.0
    empty = encode(1, 1, 0, 1)  # passenger waiting at R: pickup here is illegal, and so is dropoff
    assert mdp.next_state[empty, 4] == empty and reward[empty, 4] == -10.0 and reward[empty, 5] == -10.0
    assert mdp.next_state[empty, 0] == encode(2, 1, 0, 1) and reward[empty, 0] == -1.0  # south
    assert all(mdp.next_state[x, a] == x and reward[x, a] == 0 for x in delivered for a in range(6))
    assert set(np.unique(reward)) == {-10.0, -1.0, 0.0, 20.0}


def test_cliffwalking_goal_becomes_absorbing():
    mdp, reward, terminal = model("CliffWalking-v1")
    assert mdp.is_deterministic and np.flatnonzero(terminal).tolist() == [47]
    assert mdp.next_state[36, 1] == 36 and reward[36, 1] == -100.0  # off the start into the cliff: back
    assert mdp.next_state[35, 2] == 47 and reward[35, 2] == -1.0  # down into the goal
    assert (mdp.next_state[47] == 47).all() and (reward[47] == 0).all()  # Gymnasium's P moves on from 47


# ---------------------------------------------------------------- the domains, end to end

CASES = {
    "frozenlake-4x4": ("FrozenLake-v1", {}, 16, 4, False),
    "frozenlake-8x8": ("FrozenLake-v1", {"map_name": "8x8"}, 64, 4, False),
    "taxi": ("Taxi-v4", {}, 500, 6, True),
}


@pytest.fixture(scope="module", params=list(CASES))
def case(request):
    env_id, kwargs, X, A, deterministic = CASES[request.param]
    return gymnasium_env(env_id, n_rewards=120, rng=0, **kwargs), env_id, kwargs, X, A, deterministic


def test_domain_problem_structure(case):
    p, env_id, kwargs, X, A, deterministic = case
    mdp, reward, _ = model(env_id, **kwargs)
    assert p.name == f"gymnasium:{env_id}" and env_id in p.description
    assert (p.mdp.n_states, p.mdp.n_actions, p.mdp.is_deterministic) == (X, A, deterministic)
    np.testing.assert_array_equal(p.mdp.dense_transitions(), mdp.dense_transitions())
    np.testing.assert_array_equal(p.true_reward, reward)  # r* is the environment's own reward
    np.testing.assert_array_equal(p.rewards[p.true_reward_index], reward)
    assert p.rewards.shape == (120, X, A)
    assert set(np.unique(p.rewards[p.rewards != 0])) <= set(np.unique(reward[reward != 0]))
    np.testing.assert_allclose(p.prior.sum(), 1.0)
    assert p.noise.model == "aggregated" and p.noise.gamma_star == 0.9 and p.noise.n_actions == A
    assert p.params == {"env_id": env_id, "make_kwargs": kwargs, "n_rewards": 120, "gamma": 0.95,
                        "gamma_star": 0.9, "sparsity_factor": 2.0}


def test_domain_hypothesis_space(case):
    p, *_ = case
    hs = p.hypotheses
    assert (hs.n_states, hs.n_actions) == (p.mdp.n_states, p.mdp.n_actions)
    assert 1 <= hs.n_hypotheses <= 120 and 1 <= hs.n_cells <= hs.n_states
    np.testing.assert_allclose(hs.prior.sum(), 1.0)
    # h* is the greedy policy of the environment's reward, solved on its own.
    np.testing.assert_array_equal(p.true_optimal_sets(), solve_optimal_sets(p.mdp, p.true_reward[None])[0])


def test_domain_conditions_and_a_short_experiment(case):
    p, *_ = case
    report = gt.conditions(p.hypotheses, p.noise, p.true_hypothesis)
    assert (report.n_hypotheses, report.n_actions) == (p.hypotheses.n_hypotheses, p.mdp.n_actions)
    # Every action is optimal in an absorbing state, so Assumption 1 fails; the aggregated noise fits update (10).
    assert not report.condition("assumption1").holds and report.condition("update10").holds
    assert "Assumption 1" in str(report)
    result = gt.run_experiment(p, {"GBS v3": gt.GBS(version=3), "random": gt.RandomQueries()},
                               n_trials=3, n_steps=6, seed=0, progress=False)
    for name in ("GBS v3", "random"):
        s = result.summary(name)
        assert s.n_trials == 3 and s.error_rate.shape == (7,)
        assert ((0 <= s.error_rate) & (s.error_rate <= 1)).all()


def test_get_domain_resolves_gymnasium_names():
    build = get_domain("gymnasium:FrozenLake-v1")
    a = build(rng=3, n_rewards=40, map_name="8x8")
    b = gymnasium_env("FrozenLake-v1", n_rewards=40, rng=3, map_name="8x8")
    assert a.name == b.name == "gymnasium:FrozenLake-v1"
    np.testing.assert_array_equal(a.rewards, b.rewards)
    np.testing.assert_array_equal(a.hypotheses.signs, b.hypotheses.signs)


def test_same_seed_same_problem_other_seed_other_sample():
    a, b, c = (gymnasium_env("FrozenLake-v1", n_rewards=30, rng=s) for s in (5, 5, 6))
    np.testing.assert_array_equal(a.rewards, b.rewards)
    assert a.true_reward_index == b.true_reward_index
    assert not np.array_equal(a.rewards, c.rewards)


# ---------------------------------------------------------------- errors

class ZeroRewardEnv(gymnasium.Env):
    """Two states, one action, no reward anywhere."""

    observation_space = gymnasium.spaces.Discrete(2)
    action_space = gymnasium.spaces.Discrete(1)
    P = {0: {0: [(1.0, 1, 0.0, False)]}, 1: {0: [(1.0, 0, 0.0, False)]}}

    def reset(self, *, seed=None, options=None):
        return 0, {}

    def step(self, action):
        return 0, 0.0, False, False, {}


@pytest.fixture
def zero_reward_env():
    gymnasium.register("ZeroRewardTest-v0", entry_point=ZeroRewardEnv, disable_env_checker=True)
    yield "ZeroRewardTest-v0"
    del gymnasium.registry["ZeroRewardTest-v0"]


BAD = [
    ("unknown-id", lambda: gymnasium_env("NoSuchEnv-v0"),
     r"'env_id' parameter of gymnasium_env must name a registered Gymnasium environment with a finite model, "
     r"such as 'FrozenLake-v1'.*got 'NoSuchEnv-v0'"),
    ("unknown-id-by-name", lambda: get_domain("gymnasium:NoSuchEnv-v0"),
     r"'name' parameter of get_domain must name a registered Gymnasium environment.*got 'NoSuchEnv-v0'"),
    ("not-a-string", lambda: gymnasium_env(7), r"'env_id' parameter of gymnasium_env must be a Gymnasium .*got 7"),
    ("bad-make-kwargs", lambda: gymnasium_env("FrozenLake-v1", map_name="8x8", size=3),
     r"'make_kwargs' parameter of gymnasium_env must be keyword arguments gymnasium.make\('FrozenLake-v1', \.\.\.\) "
     r"accepts.*got \{'map_name': '8x8', 'size': 3\}"),
    ("no-finite-model", lambda: gymnasium_env("CartPole-v1"),
     r"'env' parameter of FiniteMDP.from_gymnasium must expose a finite model.*got 'CartPole-v1' with observation "
     r"space Box, action space Discrete\(2\) and no table P"),
    ("tuple-observations", lambda: gymnasium_env("Blackjack-v1"),
     r"finite model.*got 'Blackjack-v1' with observation space Tuple"),
    ("n-rewards", lambda: gymnasium_env("FrozenLake-v1", n_rewards=0), r"'n_rewards'.*1 <= n_rewards; got 0"),
    ("gamma", lambda: gymnasium_env("FrozenLake-v1", gamma=1.0), r"'gamma' parameter of FiniteMDP"),
    ("unknown-plain-name", lambda: get_domain("frozenlake"),
     r"'name' parameter of get_domain must be one of \['chain', .*\] or 'gymnasium:<environment id>'"),
]


@pytest.mark.parametrize("make, pattern", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_input_raises_a_clear_error(make, pattern):
    with pytest.raises(InvalidInputError, match=pattern):
        make()


def test_an_environment_without_reward_is_refused(zero_reward_env):
    with pytest.raises(InvalidInputError, match=r"'env_id'.*whose reward is not zero everywhere.*'ZeroRewardTest-v0'"):
        gymnasium_env(zero_reward_env)


@pytest.mark.parametrize("call", [lambda: gymnasium_env("FrozenLake-v1"), lambda: get_domain("gymnasium:Taxi-v4")],
                         ids=["gymnasium_env", "get_domain"])
def test_missing_gymnasium_names_the_extra(monkeypatch, call):
    monkeypatch.setitem(sys.modules, "gymnasium", None)  # `import gymnasium` now raises ImportError
    with pytest.raises(OptionalDependencyError, match=r"needs the optional package gymnasium.*pip install -e "
                                                      r"\"\.\[gym\]\"") as info:
        call()
    assert isinstance(info.value, ImportError)
