"""Benchmark: the cost per step of EMG's query choice, against the previous implementation.

Run: ``python benchmarks/bench_emg.py [--trials 200] [--steps 50] [--repeats 3] [--blas-threads 1]``.

The paper's protocol for EMG: a random MDP with 10 states and 5 actions, 200 trials of
50 action queries (Section 4.1). Both implementations run in this process, on the same
beliefs of ALL the trials (nothing is extrapolated): the trials are simulated with the
current :class:`~gbs_theory.strategies.EMG` (select, expert answer, Bayes update), and at
every step the baseline chooses on the same batch with copies of the same generators, so
the two must pick the same queries (checked and printed).

The baseline is the previous implementation, ``PreviousEMG`` of ``tests/test_emg.py`` (the
tests' reference too): one full :func:`~gbs_theory.solve.q_values` solve per (row, cell,
answer), each started from value iteration, plus :func:`~gbs_theory.solve.policy_values`
on the same rewards.

Timing: for each of ``--repeats`` runs (seeds 0, 1, ...), the sum over the steps of
``select_batch``, wall and process CPU time (all threads); printed as the median [min, max]
over the runs, with the load average before and after, and the ratio of the medians. On a
shared machine the CPU time is the figure that counts. BLAS runs single-threaded
(``--blas-threads``): on a loaded machine its idle threads spin and inflate the CPU time of
both sides several-fold.
"""

import argparse
import copy
import os
import sys
from pathlib import Path

from _blas import limit_blas

if __name__ == "__main__":
    # before numpy's BLAS starts its threads
    limit_blas(sys.argv)

import numpy as np  # noqa: E402
from _timing import Timing, load_line, ratio_line, timed  # noqa: E402

from gbs_theory.belief import Beliefs  # noqa: E402
from gbs_theory.domains import random_mdp  # noqa: E402
from gbs_theory.expert import NoisyExpert  # noqa: E402
from gbs_theory.strategies import EMG  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository root, for the tests package
from tests.test_emg import PreviousEMG  # noqa: E402


def one_run(problem, n_trials, n_steps, seed):
    """Simulate the trials; the (wall, CPU) seconds of both sides summed over the steps, and the differing queries."""
    hs, noise = problem.hypotheses, problem.noise
    new = EMG().bind(problem, noise)
    old = PreviousEMG(new.mdp, new.rewards, new.noise, new.tie, new.atol)
    expert = NoisyExpert.from_problem(problem)
    rngs = [np.random.default_rng([seed, i]) for i in range(n_trials)]
    beliefs = Beliefs.from_prior(hs, n_trials)
    totals = np.zeros((2, 2))  # (new, old) x (wall, cpu)
    differ = 0
    for _ in range(n_steps):
        old_step = timed("old", lambda: old.select_batch(beliefs, copy.deepcopy(rngs)), 1)
        new_step = timed("new", lambda: new.select_batch(beliefs, rngs), 1)
        for row, step in enumerate((new_step, old_step)):
            totals[row] += step.wall[0], step.cpu[0]
        q = new_step.result
        differ += int((q.index != old_step.result.index).sum())
        actions = expert.answer_actions(q.index, np.array(rngs, dtype=object))
        beliefs = beliefs.update(q.index, actions, noise)
    return totals, differ


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=200)
    parser.add_argument("--steps", type=int, default=50)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--blas-threads", type=int, default=1, help="set before numpy starts (default 1)")
    args = parser.parse_args(argv)
    problem = random_mdp(10, 5, rng=0)
    print(f"random_mdp(10, 5, rng=0): {problem.hypotheses.n_hypotheses} hypotheses, {problem.hypotheses.n_cells} "
          f"cells; {args.trials} trials x {args.steps} steps for both sides, "
          f"BLAS threads {os.environ.get('OPENBLAS_NUM_THREADS', 'default')}")
    print(load_line())
    runs, differ = [], 0
    for r in range(args.repeats):
        totals, d = one_run(problem, args.trials, args.steps, seed=r)
        runs.append(totals)
        differ += d
    runs = np.array(runs)  # (repeats, side, wall/cpu)
    new, old = (Timing(label, None, runs[:, side, 0], runs[:, side, 1]) for side, label in
                ((0, "EMG.select_batch"), (1, "PreviousEMG.select_batch (tests' reference)")))
    print(f"queries that differ: {differ} of {args.repeats * args.trials * args.steps}")
    for t in (new, old):
        print(t.line(f"sum over {args.steps} steps of {args.trials} trials; "
                     f"{1000 * t.median_cpu / args.steps:.1f} ms CPU per step"))
    print(ratio_line(new, old))
    print(load_line())


if __name__ == "__main__":
    main()
