"""Benchmark: Gymnasium domains' hypothesis spaces end to end, against a plain per-reward loop.

Run: ``python benchmarks/bench_gymnasium.py [--repeats 3]`` (needs the ``gym`` extra).

Measured, in one process, after a warm-up that imports gymnasium and compiles the kernels:

* ``gymnasium_env("Taxi-v4", rng=0)`` end to end (``gymnasium.make``, reading ``P``, the
  reward sample of 500 rewards, solve + optimal sets, partition, Problem). Target: under 3 s.
* on its 500 rewards, ``solve_optimal_sets`` + the partition against the baseline of
  ``_baselines.py`` (numpy value iteration one reward at a time, to ``max |V_new - V| < 1e-8``,
  then ``optimal_action_sets`` and the same partition), on ALL 500 rewards: nothing is
  extrapolated;
* the same for ``FrozenLake-v1`` 8 x 8, slippery (stochastic), the baseline's value
  iteration being one sparse matrix product per sweep.

Every timing is the median [min, max] over ``--repeats`` runs, wall and process CPU time
(all threads), with the load average before and after; the ratio is of the medians. On a
shared machine the CPU ratio is the figure that counts.
"""

import argparse

from _baselines import compare_with_per_reward_loop
from _timing import load_line, timed

from gbs_theory.domains import gymnasium_env

TARGETS = {"Taxi-v4": 3.0}


def compare(env_id, make_kwargs, repeats):
    label = f"gymnasium_env({env_id!r}, rng=0{''.join(f', {k}={v!r}' for k, v in make_kwargs.items())})"
    end_to_end = timed(f"{label} end to end", lambda: gymnasium_env(env_id, rng=0, **make_kwargs), repeats)
    problem = end_to_end.result
    hs = problem.hypotheses
    print(f"\n== {label}: |X| = {problem.mdp.n_states}, |A| = {problem.mdp.n_actions}, "
          f"{'deterministic' if problem.mdp.is_deterministic else 'stochastic'}, K = {problem.rewards.shape[0]}, "
          f"|H| = {hs.n_hypotheses}, N = {hs.n_cells}")
    target = TARGETS.get(env_id)
    note = "" if target is None else (f"target {target:g} s: "
                                      f"{'met' if end_to_end.median_wall < target else 'NOT met'} (median wall)")
    print(f"  {end_to_end.line(note)}")
    compare_with_per_reward_loop(problem.mdp, problem.rewards, problem.prior, repeats)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)

    gymnasium_env("Taxi-v4", n_rewards=4, rng=0)  # import gymnasium, compile (or load) the kernels
    gymnasium_env("FrozenLake-v1", n_rewards=4, rng=0)

    print(load_line())
    compare("Taxi-v4", {}, args.repeats)
    compare("FrozenLake-v1", {"map_name": "8x8"}, args.repeats)
    print(f"\n{load_line()}")


if __name__ == "__main__":
    main()
