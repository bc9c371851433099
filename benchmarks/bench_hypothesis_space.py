"""Benchmark: the driver domain's and the puddle world's hypothesis spaces, against a plain per-reward loop.

Run: ``python benchmarks/bench_hypothesis_space.py [--repeats 3]``.

Measured, in one process, after a warm-up that compiles the kernels:

* ``driver(rng=0)`` end to end (reward sample, solve + optimal sets, partition, Problem;
  |X| = 16,875, 5 actions, deterministic, K = 500 rewards);
* on its 500 rewards, ``solve_optimal_sets`` + the partition against the baseline of
  ``_baselines.py``: numpy value iteration one reward at a time, to ``max |V_new - V| < 1e-8``,
  then ``optimal_action_sets`` and the same partition, on ALL 500 rewards (nothing is
  extrapolated);
* the same for ``puddle_world(rng=0)`` (400 states, stochastic, 500 rewards).

Every timing is the median [min, max] over ``--repeats`` runs, wall and process CPU time
(all threads), with the load average before and after; the ratio is of the medians. On a
shared machine the CPU ratio is the figure that counts.
"""

import argparse

from _baselines import compare_with_per_reward_loop
from _timing import load_line, timed

from gbs_theory.domains import driver, puddle_world


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)

    driver(rng=0, n_slots=4, n_rewards=4)  # compile (or load) the kernels
    puddle_world(rng=0, n=5, n_rewards=4)

    print(load_line())
    for label, build in (("driver(rng=0)", lambda: driver(rng=0)), ("puddle_world(rng=0)", lambda: puddle_world(rng=0))):
        end_to_end = timed(f"{label} end to end", build, args.repeats)
        problem = end_to_end.result
        hs = problem.hypotheses
        print(f"\n== {label}: |X| = {problem.mdp.n_states}, |A| = {problem.mdp.n_actions}, "
              f"{'deterministic' if problem.mdp.is_deterministic else 'stochastic'}, K = {problem.rewards.shape[0]}, "
              f"|H| = {hs.n_hypotheses}, N = {hs.n_cells}")
        print(f"  {end_to_end.line()}")
        compare_with_per_reward_loop(problem.mdp, problem.rewards, problem.prior, args.repeats)
    print(f"\n{load_line()}")


if __name__ == "__main__":
    main()
