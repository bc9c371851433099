"""run_experiment: records, reproducibility across workers and back ends, resuming; summaries and Wilson intervals."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from gbs_theory import FiniteMDP, InvalidInputError
from gbs_theory.domains import chain_world
from gbs_theory.experiment import learner_policies, policy_metrics, run_experiment
from gbs_theory.noise import NoiseModel
from gbs_theory.problem import make_problem
from gbs_theory.strategies import EMG, GBS, IQBC, RandomQueries, RewardQueries
from gbs_theory.summary import summarize, wilson_interval

CHAIN = chain_world(12, true_boundary=5, beta_star=0.2)
STRATEGIES = [GBS(version=1), GBS(version=3), IQBC(), RandomQueries(), EMG()]
ACCURACY, LOSS = policy_metrics(CHAIN)


def _same(a, b):
    for name in a.records:
        ra, rb = a.records[name], b.records[name]
        for field in ("state", "cell", "reward_query", "action", "map_hypothesis", "map_correct", "accuracy",
                      "value_loss"):
            np.testing.assert_array_equal(getattr(ra, field), getattr(rb, field), err_msg=f"{name}.{field}")
        np.testing.assert_array_equal(np.isnan(ra.reward_value), np.isnan(rb.reward_value))


@pytest.fixture(scope="module")
def reference():
    return run_experiment(CHAIN, STRATEGIES, n_trials=7, n_steps=12, seed=3, batch_size=7)


def test_records_are_consistent(reference):
    n = CHAIN.hypotheses.n_states
    for name, r in reference.records.items():
        assert r.state.shape == (7, 12) and r.map_correct.shape == (7, 13)
        assert not r.map_correct[:, 0].any(), "a uniform prior has no unique MAP"
        asked = r.state >= 0
        assert (r.action[asked] >= 0).all() and (r.action[~asked] == -1).all()
        np.testing.assert_array_equal(r.cell[asked], CHAIN.hypotheses.cell_of_state[r.state[asked]])
        assert (r.accuracy <= n).all() and (r.value_loss >= -1e-9).all() and (r.time >= 0).all()
        # the MAP's policy is optimal when the MAP is h*
        assert (r.accuracy[r.map_correct] == n).all() and np.allclose(r.value_loss[r.map_correct], 0, atol=1e-9)
        assert (r.map_hypothesis[r.map_correct] == CHAIN.true_hypothesis).all()
        np.testing.assert_array_equal(r.accuracy, ACCURACY[r.map_hypothesis])
        np.testing.assert_allclose(r.value_loss, LOSS[r.map_hypothesis], rtol=1e-12)
    s = reference.summary("GBS-v1")
    assert s.error_rate[0] == 1 and s.error_rate[-1] < 1
    assert ((s.error_low <= s.error_rate) & (s.error_rate <= s.error_high)).all()


def test_gbs_v3_stops_and_records_the_stop():
    problem = chain_world(8, true_boundary=3, beta_star=0.05)
    r = run_experiment(problem, GBS(version=3, c_hat=0.5), n_trials=5, n_steps=40, seed=0).records["GBS-v3"]
    stopped = r.state == -1
    assert stopped[:, -1].all(), "every trial should have stopped"
    # once stopped, stopped for good, and the posterior is frozen
    assert (np.diff(stopped.astype(int), axis=1) >= 0).all()


def test_one_or_two_workers_and_any_batch_size_give_the_same_results(reference):
    # (EMG's worker-independence is covered by the Dask test; its compiled solver would slow worker start-up)
    _same(run_experiment(CHAIN, STRATEGIES[:4], n_trials=7, n_steps=12, seed=3, batch_size=4, n_jobs=2), reference)
    _same(reference, run_experiment(CHAIN, STRATEGIES, n_trials=7, n_steps=12, seed=3, batch_size=2))
    other = run_experiment(CHAIN, STRATEGIES, n_trials=7, n_steps=12, seed=4, batch_size=7)
    assert any((other.records[n].cell != reference.records[n].cell).any() for n in reference.records)


def test_a_dask_cluster_gives_the_same_results(reference):
    import dask.distributed as distributed  # a dev dependency: its absence must fail, not skip

    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        _same(reference, run_experiment(CHAIN, STRATEGIES, n_trials=7, n_steps=12, seed=3, batch_size=3,
                                        client=client))


def test_resuming_equals_one_uninterrupted_run(tmp_path, reference):
    strategies = STRATEGIES[:2]
    first = run_experiment(CHAIN, strategies, n_trials=7, n_steps=12, seed=3, batch_size=2, directory=tmp_path)
    assert first.n_computed == {"GBS-v1": 7, "GBS-v3": 7}
    files = sorted(first.directory.glob("GBS-v1-*/trials_*.npz"))
    assert len(files) == 4
    files[1].unlink()  # as if the run had been interrupted before this batch was written
    kept = files[2].stat().st_mtime_ns
    resumed = run_experiment(CHAIN, strategies, n_trials=7, n_steps=12, seed=3, batch_size=5, directory=tmp_path)
    assert resumed.n_computed == {"GBS-v1": 2, "GBS-v3": 0}
    assert files[2].stat().st_mtime_ns == kept
    _same(resumed, type(reference)({k: reference.records[k] for k in resumed.records}, {}))
    again = run_experiment(CHAIN, strategies, n_trials=9, n_steps=12, seed=3, directory=tmp_path)
    assert again.n_computed == {"GBS-v1": 2, "GBS-v3": 2}
    fresh = run_experiment(CHAIN, strategies, n_trials=9, n_steps=12, seed=3)
    _same(again, fresh)
    other_seed = run_experiment(CHAIN, strategies, n_trials=2, n_steps=12, seed=5, directory=tmp_path)
    assert other_seed.directory != first.directory and other_seed.n_computed["GBS-v1"] == 2


def _goal_chain():
    """A 5-state chain with state rewards: goal at g with value 1 or 2 (so pairs of rewards merge)."""
    x = np.arange(5)
    mdp = FiniteMDP.from_next_state(np.stack([np.maximum(x - 1, 0), np.minimum(x + 1, 4)], axis=1), 0.9)
    rewards = np.array([np.eye(5)[g] * v for g in range(5) for v in (1.0, 2.0)])
    return make_problem("goal-chain", mdp, rewards, prior=np.full(10, 0.1), true_reward_index=5,
                        noise=NoiseModel.aggregated(0.9, n_actions=2), description="test")


def test_reward_queries_with_merged_rewards():
    problem = _goal_chain()
    assert problem.hypotheses.n_hypotheses < 10
    result = run_experiment(problem, [RewardQueries(), RandomQueries(feedback="both"), GBS(version=2)],
                            n_trials=20, n_steps=15, seed=1, sigma=0.1)
    r = result.records["GBS-rewards"]
    assert r.reward_query.all() and np.isfinite(r.reward_value).all()
    mixed = result.records["Random-both"]
    assert mixed.reward_query.any() and (~mixed.reward_query).any()
    assert np.isnan(mixed.reward_value[~mixed.reward_query]).all()
    assert result.summary("GBS-rewards").error_rate[-1] < 0.2


def test_policy_metrics_on_the_chain():
    p = chain_world(10, true_boundary=4)
    accuracy, loss = policy_metrics(p)
    b = np.arange(1, 10)
    # threshold b's policy disagrees with b* = 4 on the |b - 4| states between the two boundaries
    np.testing.assert_array_equal(accuracy, 10 - np.abs(b - 4))
    assert loss[p.true_hypothesis] == pytest.approx(0, abs=1e-9) and (loss[b != 4] > 0).all()
    np.testing.assert_array_equal(learner_policies(p.hypotheses)[0], [1] + [0] * 9)
    some = np.array([6, 0, 3])
    np.testing.assert_array_equal(policy_metrics(p, some)[0], accuracy[some])
    np.testing.assert_allclose(policy_metrics(p, some)[1], loss[some], rtol=1e-12)


def test_wilson_interval_by_hand():
    low, high = wilson_interval(0, 10)
    z2 = 1.959963984540054**2
    assert low == 0 and high == pytest.approx(z2 / (10 + z2), rel=1e-12)
    low, high = wilson_interval(5, 10)
    assert low + high == pytest.approx(1.0) and low == pytest.approx(0.236593, abs=1e-6)


@given(n=st.integers(1, 500), frac=st.floats(0, 1), conf=st.sampled_from([0.5, 0.9, 0.95, 0.99]))
def test_wilson_interval_contains_the_estimate(n, frac, conf):
    s = round(frac * n)
    low, high = wilson_interval(s, n, conf)
    assert 0 <= low <= s / n <= high <= 1
    wider_low, wider_high = wilson_interval(s, n, min(conf + 0.009, 0.999))
    assert wider_low <= low + 1e-12 and wider_high >= high - 1e-12


BAD = [
    ("not-a-problem", lambda: run_experiment("chain", GBS()), "'problem' parameter of run_experiment"),
    ("not-strategies", lambda: run_experiment(CHAIN, 3), "'strategies' parameter of run_experiment must be"),
    ("not-a-strategy", lambda: run_experiment(CHAIN, {"x": 3}), "hold QueryStrategy objects"),
    ("duplicate-names", lambda: run_experiment(CHAIN, [GBS(), GBS()]), "distinct names"),
    ("no-strategies", lambda: run_experiment(CHAIN, []), "at least one strategy"),
    ("zero-trials", lambda: run_experiment(CHAIN, GBS(), n_trials=0), "'n_trials' parameter"),
    ("negative-seed", lambda: run_experiment(CHAIN, GBS(), seed=-1), "'seed' parameter"),
    ("noise-not-a-model", lambda: run_experiment(CHAIN, GBS(), noise=0.1), "'noise' parameter"),
    ("rewards-without-sigma", lambda: run_experiment(_goal_chain(), RewardQueries()), "'sigma' parameter"),
    ("rewards-need-state-rewards", lambda: run_experiment(CHAIN, RewardQueries(), sigma=1.0),
     "state rewards"),
    ("wilson-n", lambda: wilson_interval(1, 0), "'n' parameter of wilson_interval"),
    ("wilson-successes", lambda: wilson_interval(11, 10), "'successes' parameter of wilson_interval"),
    ("wilson-successes-nan", lambda: wilson_interval([np.nan], 10),
     r"^The 'successes' parameter of wilson_interval must contain only finite values \(no NaN or inf\)"),
    ("wilson-successes-strings", lambda: wilson_interval(["3"], 10),
     r"^The 'successes' parameter of wilson_interval must hold real numbers; got an array of dtype <U1 instead.$"),
    ("wilson-n-float", lambda: wilson_interval(1, 10.0), r"'n' parameter of wilson_interval must be a integer"),
    ("summarize-ragged", lambda: summarize([[True], [True, False]], [[1], [1]], [[0.0], [0.0]]),
     r"^The 'map_correct' parameter of summarize must be a regular array"),
    ("summarize-not-bool", lambda: summarize([[1, 0]], [[1, 1]], [[0.0, 0.0]]),
     r"^The 'map_correct' parameter of summarize must hold booleans; got an array of dtype int64 instead.$"),
    ("summarize-no-trials", lambda: summarize(np.zeros((0, 3), dtype=bool), np.zeros((0, 3)), np.zeros((0, 3))),
     r"'map_correct' parameter of summarize must hold at least one trial"),
    ("summarize-shapes", lambda: summarize([[True, False]], [[1.0]], [[0.0, 0.0]]),
     r"^The 'accuracy' parameter of summarize must have shape \(1, 2\); got shape \(1, 1\) instead.$"),
    ("summarize-nan", lambda: summarize([[True]], [[1.0]], [[np.nan]]),
     r"'value_loss' parameter of summarize must contain only finite values"),
    ("integer-name", lambda: run_experiment(CHAIN, {1: GBS()}),
     r"^The 'strategies' parameter of run_experiment must be named by non-empty strings \(the keys of a dict\); "
     r"got 1 instead.$"),
    ("empty-name", lambda: run_experiment(CHAIN, {"": GBS()}), r"'strategies'.*non-empty strings .*; got '' instead"),
    ("float-trials", lambda: run_experiment(CHAIN, GBS(), n_trials=2.0), r"'n_trials'.*must be a integer; got 2.0"),
    ("bool-seed", lambda: run_experiment(CHAIN, GBS(), seed=True), r"'seed'.*must be a integer; got True"),
    ("nan-sigma", lambda: run_experiment(_goal_chain(), RewardQueries(), sigma=float("nan")),
     r"'sigma' parameter of run_experiment must be finite; got nan"),
    ("directory-not-a-path", lambda: run_experiment(CHAIN, GBS(), directory=3),
     r"^The 'directory' parameter of run_experiment must be a path \(str or os.PathLike\) or None; got an object "
     r"of type int instead.$"),
    ("metrics-float-hypotheses", lambda: policy_metrics(CHAIN, [0.5]),
     r"^The 'hypotheses' parameter of policy_metrics must be a 1-D array of integers; got an array of shape \(1,\) "
     r"and dtype float64 instead.$"),
    ("metrics-hypothesis-out-of-range", lambda: policy_metrics(CHAIN, [0, 99]),
     r"'hypotheses' parameter of policy_metrics must lie in range\(0, 11\); got 99 at index 1"),
    ("metrics-not-a-problem", lambda: policy_metrics(CHAIN.hypotheses), r"'problem' parameter of policy_metrics"),
    ("policies-not-a-space", lambda: learner_policies(CHAIN), r"'hs' parameter of learner_policies"),
    ("colliding-folders", lambda: run_experiment(CHAIN, {"GBS v1": GBS(), "GBS_v1": GBS()}, directory="unused"),
     r"'strategies' parameter of run_experiment must have names that stay distinct as folder names .*; got "
     r"'GBS v1' and 'GBS_v1' instead."),
]


@pytest.mark.parametrize("call, message", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_inputs(call, message):
    with pytest.raises(InvalidInputError, match=message):
        call()
