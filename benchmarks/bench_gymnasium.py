"""Benchmark: Gymnasium domains' hypothesis spaces end to end, against a plain per-reward loop.

Run: ``python benchmarks/bench_gymnasium.py [--repeats 3] [--baseline-rewards 100]`` (needs the
``gym`` extra).

Measured, in one process:

* ``gymnasium_env("Taxi-v4", rng=0)`` end to end (``gymnasium.make``, reading ``P``, the
  reward sample of 500 rewards, solve + optimal sets, partition, Problem): best and median
  of ``--repeats`` runs after a warm-up that compiles the kernels, and its stages timed
  apart. Target: under 3 s.
* the baseline on the same 500 rewards: the numpy value iteration of
  ``bench_hypothesis_space.py`` (one reward at a time, to ``max |V_new - V| < 1e-8``), then
  :func:`~gbs_theory.optimal_action_sets` and the same partition; run on the first
  ``--baseline-rewards`` rewards and extrapolated linearly to 500;
* the same for ``FrozenLake-v1`` 8 x 8, slippery (stochastic), the baseline being value
  iteration with a sparse matrix product per sweep.

Wall times depend on what else runs on the machine: the load average is printed, and CPU
times (summed over threads) beside the wall times. The speed-up reported is baseline
(extrapolated) / ours, both for the full space.
"""

import argparse
import os
import time

import numpy as np
import scipy.sparse as sp
from bench_hypothesis_space import timed, value_iteration_one

from gbs_theory.domains import gymnasium_env
from gbs_theory.domains._rewards import sample_rewards
from gbs_theory.domains.gymnasium_env import make_gymnasium
from gbs_theory.hypotheses import HypothesisSpace
from gbs_theory.mdp import FiniteMDP
from gbs_theory.solve import optimal_action_sets, solve_optimal_sets


def value_iteration_stochastic(stacked, r, gamma, tol=1e-8):
    """Plain value iteration for one reward ``r`` (X, A) with ``stacked`` = the ``P[a]`` stacked, (A * X, X)."""
    X, A = r.shape
    r_t = np.ascontiguousarray(r.T).ravel()
    V = np.zeros(X)
    sweeps = 0
    while True:
        Q = r_t + gamma * (stacked @ V)
        V_new = Q.reshape(A, X).max(axis=0)
        sweeps += 1
        if np.abs(V_new - V).max() < tol:
            return (r_t + gamma * (stacked @ V_new)).reshape(A, X).T, sweeps
        V = V_new


def compare(label, env_id, make_kwargs, repeats, n_baseline):
    problem, best, median, cpu = timed(lambda: gymnasium_env(env_id, rng=0, **make_kwargs), repeats)
    K = problem.rewards.shape[0]
    hs = problem.hypotheses
    print(f"{label} end to end: best {best:.2f} s (CPU {cpu:.2f} s), median {median:.2f} s over {repeats} runs "
          f"(|X| = {problem.mdp.n_states}, |A| = {problem.mdp.n_actions}, "
          f"{'deterministic' if problem.mdp.is_deterministic else 'stochastic'}, K = {K}, "
          f"|H| = {hs.n_hypotheses}, N = {hs.n_cells})")

    def read():
        env = make_gymnasium(env_id, **make_kwargs)
        return FiniteMDP.from_gymnasium(env, 0.95)

    (mdp, r_star, _), t_read, _, c_read = timed(read, 1)
    sample, t_sample, _, c_sample = timed(lambda: sample_rewards(r_star, K, rng=0), 1)
    sets, t_solve, _, c_solve = timed(lambda: solve_optimal_sets(mdp, sample.rewards), 1)
    _, t_part, _, c_part = timed(lambda: HypothesisSpace.from_optimal_sets(sets, sample.prior), 1)
    print(f"  stages, wall (CPU): gymnasium.make + reading P {t_read:.2f} ({c_read:.2f}) s, reward sample "
          f"{t_sample:.2f} ({c_sample:.2f}) s, solve + optimal sets {t_solve:.2f} ({c_solve:.2f}) s, partition "
          f"{t_part:.2f} ({c_part:.2f}) s")

    n_base = min(n_baseline, K)
    R = sample.rewards[:n_base]
    if mdp.is_deterministic:
        one = lambda k: value_iteration_one(mdp.next_state, R[k], mdp.gamma)  # noqa: E731
    else:
        stacked = sp.vstack(mdp.P, format="csr")
        one = lambda k: value_iteration_stochastic(stacked, R[k], mdp.gamma)  # noqa: E731
    c, t = time.process_time(), time.perf_counter()
    solved = [one(k) for k in range(n_base)]
    base_sets = optimal_action_sets(np.stack([q for q, _ in solved]))
    t_vi, c_vi = time.perf_counter() - t, time.process_time() - c
    _, t_base_part, _, c_base_part = timed(
        lambda: HypothesisSpace.from_optimal_sets(np.concatenate([base_sets, sets[n_base:]]), sample.prior), 1)
    scale = K / n_base
    baseline, baseline_cpu = t_vi * scale + t_base_part, c_vi * scale + c_base_part
    sweeps = [s for _, s in solved]
    agree = float((base_sets == sets[:n_base]).all(axis=2).mean())
    print(f"  baseline, per-reward numpy value iteration to 1e-8: {t_vi:.2f} s (CPU {c_vi:.2f} s) for {n_base} "
          f"rewards ({min(sweeps)}-{max(sweeps)} sweeps each), extrapolated to {K} and with the partition: "
          f"{baseline:.2f} s (CPU {baseline_cpu:.2f} s); its optimal sets agree with the exact ones on "
          f"{100 * agree:.3f}% of (reward, state) pairs")
    print(f"  speed-up over the baseline: {baseline / best:.1f}x wall (best), {baseline / median:.1f}x wall "
          f"(median), {baseline_cpu / cpu:.1f}x CPU time")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--baseline-rewards", type=int, default=100)
    args = parser.parse_args(argv)

    gymnasium_env("Taxi-v4", n_rewards=4, rng=0)  # import gymnasium, compile (or load) the kernels
    gymnasium_env("FrozenLake-v1", n_rewards=4, rng=0)

    print(f"load average before: {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs")
    compare('gymnasium_env("Taxi-v4", rng=0)', "Taxi-v4", {}, args.repeats, args.baseline_rewards)
    compare('gymnasium_env("FrozenLake-v1", rng=0, map_name="8x8")', "FrozenLake-v1", {"map_name": "8x8"},
            args.repeats, args.baseline_rewards)
    print(f"load average after: {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
