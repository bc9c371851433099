"""Benchmark: Monte-Carlo runs batched over trials, against a straightforward per-trial loop.

Run: ``python benchmarks/bench_experiment.py [--trials 200] [--baseline-trials 2] [--n-jobs 1]``.

Measured, in one process, on the issue's two targets:

* the paper's Fig. 8 driver experiment: GBS and IQBC, ``--trials`` x 100 steps, with
  :func:`~gbs_theory.experiment.run_experiment` (target: under 30 s);
* EMG on a 10-state, 5-action random MDP, ``--trials`` x 50 steps (target: under 60 s).

The baseline is the loop a user would write with the one-trial objects: for each trial,
``Belief(hs)``, then ``strategy.select(belief, rng)``, ``expert.answer_action`` and
``belief.update`` at every step. It is run on ``--baseline-trials`` trials and its time
per trial extrapolated linearly to ``--trials`` (every trial does the same work). The
loop uses the same exact, pruned product per belief (:func:`~gbs_theory.belief.action_mass`),
so the ratio measures the batching alone. Both sides exclude building the domain;
``run_experiment`` includes its metrics (policy evaluations of the MAP hypotheses), which
the loop does not compute.
"""

import argparse
import time

import numpy as np

from gbs_theory.belief import Belief
from gbs_theory.domains import driver, random_mdp
from gbs_theory.experiment import run_experiment
from gbs_theory.expert import NoisyExpert
from gbs_theory.strategies import EMG, GBS, IQBC


def per_trial_loop(problem, strategy, n_trials, n_steps, seed=0):
    """The straightforward baseline: one Belief at a time; returns seconds."""
    hs, noise = problem.hypotheses, problem.noise
    expert = NoisyExpert.from_problem(problem)
    bound = strategy.bind(problem, noise)
    tic = time.perf_counter()
    for i in range(n_trials):
        rng = np.random.default_rng([seed, i])
        belief = Belief(hs)
        for _ in range(n_steps):
            cell = bound.select(belief, rng).index
            belief = belief.update(cell, expert.answer_action(cell, rng), noise)
    return time.perf_counter() - tic


def batched(problem, strategies, n_trials, n_steps, n_jobs):
    tic = time.perf_counter()
    result = run_experiment(problem, strategies, n_trials=n_trials, n_steps=n_steps, seed=0,
                            batch_size=max(1, n_trials // n_jobs), n_jobs=n_jobs)
    return time.perf_counter() - tic, result


def report(label, ours, baseline_per_trial, n_trials, target):
    base = baseline_per_trial * n_trials
    print(f"{label}: batched {ours:7.1f} s (target {target} s: {'met' if ours < target else 'NOT met'}); "
          f"per-trial loop {base:7.1f} s (extrapolated from {baseline_per_trial:.2f} s/trial); "
          f"speed-up x{base / ours:.1f}")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=200)
    parser.add_argument("--baseline-trials", type=int, default=2)
    parser.add_argument("--n-jobs", type=int, default=1)
    args = parser.parse_args(argv)

    tic = time.perf_counter()
    drv = driver(rng=0)
    print(f"{drv}: built in {time.perf_counter() - tic:.1f} s")
    strategies = [GBS(), IQBC()]
    ours, result = batched(drv, strategies, args.trials, 100, args.n_jobs)
    for name, rec in result.records.items():
        s = rec.summary()
        print(f"  {name}: {rec.time.sum() / args.trials:.3f} s per trial; P[h_t != h*] at t = 0, 10, 20, 100: "
              f"{s.error_rate[[0, 10, 20, 100]].round(3)}; accuracy at 100: {s.accuracy[-1]:.0f}")
    per_trial = sum(per_trial_loop(drv, s, args.baseline_trials, 100) for s in strategies) / args.baseline_trials
    report("driver, GBS + IQBC, 100 steps", ours, per_trial, args.trials, 30)

    small = random_mdp(10, 5, rng=0)
    print(f"{small}")
    ours, result = batched(small, [EMG()], args.trials, 50, args.n_jobs)
    s = result.records["EMG"].summary()
    print(f"  EMG: P[h_t != h*] at t = 0, 10, 50: {s.error_rate[[0, 10, 50]].round(3)}; "
          f"accuracy at 50: {s.accuracy[-1]:.1f} of 10")
    per_trial = per_trial_loop(small, EMG(), args.baseline_trials, 50) / args.baseline_trials
    report("random 10x5, EMG, 50 steps", ours, per_trial, args.trials, 60)


if __name__ == "__main__":
    main()
