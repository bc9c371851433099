"""Benchmark: the driver domain's hypothesis space end to end, against a plain per-reward loop.

Run: ``python benchmarks/bench_hypothesis_space.py [--repeats 3] [--baseline-rewards 50]``.

Measured, in one process:

* ``driver(rng=0)`` end to end (reward sample, solve + optimal sets, partition, Problem),
  best and median of ``--repeats`` runs after a warm-up that compiles the kernels, and
  its stages timed apart;
* the baseline: a straightforward numpy value iteration, one reward at a time, stopped
  when ``max |V_new - V| < 1e-8``, then :func:`~gbs_theory.optimal_action_sets` and the
  same partition. It takes tens of seconds for 500 rewards, so it is run on the first
  ``--baseline-rewards`` rewards and extrapolated linearly to 500 (the loop's cost is
  the same for every reward up to the number of sweeps, which the script reports);
* ``puddle_world(rng=0)`` end to end (400 states, stochastic, 500 rewards).

The speed-up reported is baseline (extrapolated) / ours, both for the full space.
"""

import argparse
import time

import numpy as np

from gbs_theory.domains import driver, puddle_world
from gbs_theory.domains._rewards import sample_rewards
from gbs_theory.domains.driver import driver_mdp, driver_reward
from gbs_theory.hypotheses import HypothesisSpace
from gbs_theory.solve import optimal_action_sets, solve_optimal_sets


def value_iteration_one(next_state, r, gamma, tol=1e-8):
    """Plain value iteration for one state-action reward ``r`` (X, A); returns (Q, sweeps)."""
    V = np.zeros(r.shape[0])
    sweeps = 0
    while True:
        Q = r + gamma * V[next_state]
        V_new = Q.max(axis=1)
        sweeps += 1
        if np.abs(V_new - V).max() < tol:
            return r + gamma * V_new[next_state], sweeps
        V = V_new


def timed(f, repeats):
    times, out = [], None
    for _ in range(repeats):
        t = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t)
    return out, min(times), float(np.median(times))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--baseline-rewards", type=int, default=50)
    args = parser.parse_args(argv)

    driver(rng=0, n_slots=4, n_rewards=4)  # compile (or load) the kernels
    puddle_world(rng=0, n=5, n_rewards=4)

    problem, best, median = timed(lambda: driver(rng=0), args.repeats)
    K = problem.rewards.shape[0]
    print(f"driver(rng=0) end to end: best {best:.2f} s, median {median:.2f} s over {args.repeats} runs "
          f"(|X| = {problem.mdp.n_states}, |A| = {problem.mdp.n_actions}, K = {K}, |H| = "
          f"{problem.hypotheses.n_hypotheses}, N = {problem.hypotheses.n_cells})")

    mdp = driver_mdp()
    sample, t_sample, _ = timed(lambda: sample_rewards(driver_reward(), 500, rng=0), 1)
    sets, t_solve, _ = timed(lambda: solve_optimal_sets(mdp, sample.rewards), 1)
    hs, t_part, _ = timed(lambda: HypothesisSpace.from_optimal_sets(sets, sample.prior), 1)
    print(f"  stages: reward sample {t_sample:.2f} s, solve + optimal sets {t_solve:.2f} s, "
          f"partition {t_part:.2f} s")

    n_base = min(args.baseline_rewards, K)
    R = sample.rewards[:n_base]
    t = time.perf_counter()
    solved = [value_iteration_one(mdp.next_state, R[k], mdp.gamma) for k in range(n_base)]
    base_sets = optimal_action_sets(np.stack([q for q, _ in solved]))
    t_vi = time.perf_counter() - t
    t = time.perf_counter()
    HypothesisSpace.from_optimal_sets(np.concatenate([base_sets, sets[n_base:]]), sample.prior)
    t_base_part = time.perf_counter() - t
    baseline = t_vi * K / n_base + t_base_part
    sweeps = [s for _, s in solved]
    agree = float((base_sets == sets[:n_base]).all(axis=2).mean())
    print(f"baseline, per-reward numpy value iteration to 1e-8: {t_vi:.2f} s for {n_base} rewards "
          f"({min(sweeps)}-{max(sweeps)} sweeps each), extrapolated to {K}: {t_vi * K / n_base:.1f} s, "
          f"+ partition {t_base_part:.2f} s = {baseline:.1f} s")
    print(f"  its optimal sets agree with the exact ones on {100 * agree:.3f}% of (reward, state) pairs")
    print(f"speed-up of driver(rng=0) over the baseline: {baseline / best:.1f}x (best), "
          f"{baseline / median:.1f}x (median)")

    puddle, best_p, median_p = timed(lambda: puddle_world(rng=0), args.repeats)
    print(f"puddle_world(rng=0) end to end: best {best_p:.2f} s, median {median_p:.2f} s "
          f"(|X| = {puddle.mdp.n_states}, stochastic, K = {puddle.rewards.shape[0]}, "
          f"|H| = {puddle.hypotheses.n_hypotheses})")


if __name__ == "__main__":
    main()
