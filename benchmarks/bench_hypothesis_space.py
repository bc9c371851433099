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

Wall times depend on what else runs on the machine, so the load average is printed and
CPU times (summed over threads, by :func:`time.process_time`) are given beside them.

The speed-up reported is baseline (extrapolated) / ours, both for the full space.
"""

import argparse
import os
import time

import numpy as np

from gbs_theory.domains import driver, puddle_world
from gbs_theory.domains._rewards import sample_rewards
from gbs_theory.domains.driver import driver_mdp, driver_reward
from gbs_theory.hypotheses import HypothesisSpace
from gbs_theory.solve import optimal_action_sets, solve_optimal_sets


def value_iteration_one(next_state, r, gamma, tol=1e-8):
    """Plain value iteration for one state-action reward ``r`` (X, A); returns (Q, sweeps).

    Arrays are laid out action-major, (A, X), so that the max over actions runs over the
    leading axis: the fast way to write this loop in numpy (with the (X, A) layout the
    reduction over the short last axis makes it about 4x slower still).
    """
    r_t, next_t = np.ascontiguousarray(r.T), np.ascontiguousarray(next_state.T)
    V = np.zeros(r.shape[0])
    sweeps = 0
    while True:
        V_new = (r_t + gamma * V[next_t]).max(axis=0)
        sweeps += 1
        if np.abs(V_new - V).max() < tol:
            return r + gamma * V_new[next_state], sweeps
        V = V_new


def timed(f, repeats):
    """Run ``f`` ``repeats`` times; return its last result and the best and median wall
    times, and the CPU time (all threads) of the best run."""
    walls, cpus, out = [], [], None
    for _ in range(repeats):
        c, t = time.process_time(), time.perf_counter()
        out = f()
        walls.append(time.perf_counter() - t)
        cpus.append(time.process_time() - c)
    best = int(np.argmin(walls))
    return out, walls[best], float(np.median(walls)), cpus[best]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--baseline-rewards", type=int, default=50)
    args = parser.parse_args(argv)

    driver(rng=0, n_slots=4, n_rewards=4)  # compile (or load) the kernels
    puddle_world(rng=0, n=5, n_rewards=4)

    print(f"load average before: {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs")
    problem, best, median, cpu = timed(lambda: driver(rng=0), args.repeats)
    K = problem.rewards.shape[0]
    print(f"driver(rng=0) end to end: best {best:.2f} s (CPU {cpu:.2f} s), median {median:.2f} s over "
          f"{args.repeats} runs (|X| = {problem.mdp.n_states}, |A| = {problem.mdp.n_actions}, K = {K}, "
          f"|H| = {problem.hypotheses.n_hypotheses}, N = {problem.hypotheses.n_cells})")

    mdp = driver_mdp()
    sample, t_sample, _, c_sample = timed(lambda: sample_rewards(driver_reward(), 500, rng=0), 1)
    sets, t_solve, _, c_solve = timed(lambda: solve_optimal_sets(mdp, sample.rewards), 1)
    _, t_part, _, c_part = timed(lambda: HypothesisSpace.from_optimal_sets(sets, sample.prior), 1)
    print(f"  stages, wall (CPU): reward sample {t_sample:.2f} ({c_sample:.2f}) s, solve + optimal sets "
          f"{t_solve:.2f} ({c_solve:.2f}) s, partition {t_part:.2f} ({c_part:.2f}) s; the rest is make_problem "
          f"(copy and validation of the rewards)")

    n_base = min(args.baseline_rewards, K)
    R = sample.rewards[:n_base]
    c, t = time.process_time(), time.perf_counter()
    solved = [value_iteration_one(mdp.next_state, R[k], mdp.gamma) for k in range(n_base)]
    base_sets = optimal_action_sets(np.stack([q for q, _ in solved]))
    t_vi, c_vi = time.perf_counter() - t, time.process_time() - c
    _, t_base_part, _, c_base_part = timed(
        lambda: HypothesisSpace.from_optimal_sets(np.concatenate([base_sets, sets[n_base:]]), sample.prior), 1)
    scale = K / n_base
    baseline, baseline_cpu = t_vi * scale + t_base_part, c_vi * scale + c_base_part
    sweeps = [s for _, s in solved]
    agree = float((base_sets == sets[:n_base]).all(axis=2).mean())
    print(f"baseline, per-reward numpy value iteration to 1e-8: {t_vi:.2f} s (CPU {c_vi:.2f} s) for {n_base} "
          f"rewards ({min(sweeps)}-{max(sweeps)} sweeps each), extrapolated to {K} and with the partition: "
          f"{baseline:.1f} s (CPU {baseline_cpu:.1f} s)")
    print(f"  its optimal sets agree with the exact ones on {100 * agree:.3f}% of (reward, state) pairs")
    print(f"speed-up of driver(rng=0) over the baseline: {baseline / best:.1f}x wall (best), "
          f"{baseline / median:.1f}x wall (median), {baseline_cpu / cpu:.1f}x CPU time")

    puddle, best_p, median_p, cpu_p = timed(lambda: puddle_world(rng=0), args.repeats)
    print(f"puddle_world(rng=0) end to end: best {best_p:.2f} s (CPU {cpu_p:.2f} s), median {median_p:.2f} s "
          f"(|X| = {puddle.mdp.n_states}, stochastic, K = {puddle.rewards.shape[0]}, "
          f"|H| = {puddle.hypotheses.n_hypotheses})")
    print(f"load average after: {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
