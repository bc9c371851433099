"""Benchmark: Monte-Carlo runs batched over trials, against a straightforward per-trial loop.

Run: ``python benchmarks/bench_experiment.py [--trials 200] [--repeats 3] [--driver-baseline-trials 2 4]
[--driver-check 8] [--full-driver-baseline] [--n-jobs 1] [--blas-threads 1]``.

Measured, in one process, on two targets:

* the paper's Fig. 8 driver experiment: GBS and IQBC, ``--trials`` x 100 steps, with
  :func:`~gbs_theory.experiment.run_experiment` (target: under 30 s);
* EMG on a 10-state, 5-action random MDP, ``--trials`` x 50 steps (target: under 60 s).

The baseline is the loop a user would write with the one-trial objects: for each trial,
``Belief(hs)``, then ``strategy.select(belief, rng)``, ``expert.answer_action`` and
``belief.update`` at every step. The loop uses the same exact, pruned product per belief
(:func:`~gbs_theory.belief.action_mass`), so the ratio measures the batching alone. Both
sides exclude building the domain and include binding the strategies; ``run_experiment``
includes its metrics (policy evaluations of the MAP hypotheses), which the loop does not
compute.

EMG's baseline runs on ALL the trials. The driver's takes about 3 s per trial (10 minutes
for 200), so by default it is EXTRAPOLATED: run on ``--driver-baseline-trials`` trials
(the first ones, ``--repeats`` runs each), its time fitted as ``a + b n`` in the number of
trials n (every trial does the same kind of work; a is the binding), predicted at
``--trials`` and checked against one run on ``--driver-check`` trials not fitted to.
``--full-driver-baseline`` runs it on all the trials instead (once).

Every timing is the median [min, max] over ``--repeats`` runs of wall and process CPU time
(all threads; with ``--n-jobs`` > 1 the workers' CPU time is not counted), with the load
average before and after; ratios are of the medians. On a shared machine the CPU ratio is
the figure that counts. BLAS runs single-threaded (``--blas-threads``, see ``_blas.py``):
with its default threads, on a loaded machine, the CPU times of both sides came out 15-30%
higher (its idle threads spin).
"""

import argparse
import os
import sys

from _blas import limit_blas

if __name__ == "__main__":
    # before numpy's BLAS starts its threads
    limit_blas(sys.argv)

import numpy as np  # noqa: E402
from _timing import extrapolate, load_line, ratio_line, timed  # noqa: E402

from gbs_theory.belief import Belief  # noqa: E402
from gbs_theory.domains import driver, random_mdp  # noqa: E402
from gbs_theory.experiment import run_experiment  # noqa: E402
from gbs_theory.expert import NoisyExpert  # noqa: E402
from gbs_theory.strategies import EMG, GBS, IQBC  # noqa: E402


def per_trial_loop(problem, strategies, n_trials, n_steps, seed=0):
    """The straightforward baseline: each strategy, one Belief at a time, for trials 0 .. n_trials - 1."""
    hs, noise = problem.hypotheses, problem.noise
    expert = NoisyExpert.from_problem(problem)
    for strategy in strategies:
        bound = strategy.bind(problem, noise)
        for i in range(n_trials):
            rng = np.random.default_rng([seed, i])
            belief = Belief(hs)
            for _ in range(n_steps):
                cell = bound.select(belief, rng).index
                belief = belief.update(cell, expert.answer_action(cell, rng), noise)


def baseline(problem, strategies, n_steps, args, sample_trials=None, check_trials=None):
    """The per-trial loop's timing at ``args.trials``: measured, or extrapolated from ``sample_trials``."""
    label = "per-trial loop"
    if sample_trials is None:
        return timed(f"{label} ({args.trials} trials)",
                     lambda: per_trial_loop(problem, strategies, args.trials, n_steps), args.repeats)
    samples = [(n, timed(f"{label} ({n} trials)", lambda n=n: per_trial_loop(problem, strategies, n, n_steps),
                         args.repeats)) for n in sample_trials]
    check = (check_trials, timed(f"{label} ({check_trials} trials)",
                                 lambda: per_trial_loop(problem, strategies, check_trials, n_steps), 1))
    return extrapolate(f"{label} ({args.trials} trials)", samples, args.trials, "trials", "linear", check)


def compare(label, problem, strategies, n_steps, target, args, sample_trials=None, check_trials=None):
    print(f"\n== {label}: {problem}, {args.trials} trials x {n_steps} steps; {load_line()}")
    ours = timed(f"run_experiment ({args.trials} trials)",
                 lambda: run_experiment(problem, strategies, n_trials=args.trials, n_steps=n_steps, seed=0,
                                        batch_size=max(1, args.trials // args.n_jobs), n_jobs=args.n_jobs,
                                        progress=False), args.repeats)
    for name, rec in ours.result.records.items():
        s = rec.summary()
        marks = sorted({0, 10, n_steps // 5, n_steps})
        print(f"  {name}: P[h_t != h*] at t = {', '.join(map(str, marks))}: {s.error_rate[marks].round(3)}")
    base = baseline(problem, strategies, n_steps, args, sample_trials, check_trials)
    met = "met" if ours.median_cpu < target else "NOT met"
    print(f"  {ours.line(f'target {target:g} s: {met} (CPU)')}")
    print(f"  {base.line()}")
    print(f"  {ratio_line(ours, base)}")
    print(f"  {load_line()}")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=200)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--driver-baseline-trials", type=int, nargs="+", default=[2, 4],
                        help="trial counts the driver's baseline is fitted to (at least two)")
    parser.add_argument("--driver-check", type=int, default=8, help="trials of the run that checks the fit")
    parser.add_argument("--full-driver-baseline", action="store_true",
                        help="run the driver's baseline on all --trials (about 10 minutes)")
    parser.add_argument("--n-jobs", type=int, default=1)
    parser.add_argument("--blas-threads", type=int, default=1, help="set before numpy starts (default 1)")
    args = parser.parse_args(argv)
    if not args.full_driver_baseline and len(set(args.driver_baseline_trials)) < 2:
        parser.error(f"--driver-baseline-trials needs at least two distinct counts; got {args.driver_baseline_trials}")

    drv, small = driver(rng=0), random_mdp(10, 5, rng=0)
    for problem, strategies in ((drv, [GBS(), IQBC()]), (small, [EMG()])):  # compile the kernels
        run_experiment(problem, strategies, n_trials=2, n_steps=2, progress=False)
        per_trial_loop(problem, strategies, 1, 2)
    print(f"{load_line()}; BLAS threads {os.environ.get('OPENBLAS_NUM_THREADS', 'default')}")
    sample, check = (None, None) if args.full_driver_baseline else (args.driver_baseline_trials, args.driver_check)
    compare("driver, GBS + IQBC", drv, [GBS(), IQBC()], 100, 30, args, sample, check)
    compare("random 10 x 5, EMG", small, [EMG()], 50, 60, args)
    print(f"\n{load_line()}")


if __name__ == "__main__":
    main()
