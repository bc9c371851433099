"""Benchmark: the cost per step of EMG's query choice, against the previous implementation.

Run: ``python benchmarks/bench_emg.py [--trials 200] [--baseline-trials N] [--steps 50] [--repeats 3]``.

The paper's protocol for EMG: a random MDP with 10 states and 5 actions, 200 trials of
50 action queries (Section 4.1). Both implementations run in this process, on the same
beliefs: the trials are simulated with the current :class:`~gbs_theory.strategies.EMG`
(select, expert answer, Bayes update), and at every step the baseline chooses on the same
batch with copies of the same generators, so the two must pick the same queries (checked
and printed). With ``--baseline-trials`` smaller than ``--trials`` the baseline runs on the
first rows only and its time is scaled by ``trials / baseline_trials`` (its cost is linear
in the rows once they are distinct, which they are after the first steps).

The baseline is the previous implementation, ``PreviousEMG`` of ``tests/test_emg.py`` (the tests'
reference too): one full
:func:`~gbs_theory.solve.q_values` solve per (row, cell, answer), each started from value
iteration, plus :func:`~gbs_theory.solve.policy_values` on the same rewards.

Timing: median and range over ``--repeats`` runs of the sum over steps of ``select_batch``,
CPU time (``time.process_time``, all threads of this process) and wall time. The machine
may be shared: the CPU time is the figure that counts, wall time is printed for reference
with the load average. BLAS runs single-threaded (``--blas-threads``): on a loaded
machine its idle threads spin and inflate the CPU time of both sides several-fold.
"""

import argparse
import copy
import os
import sys
import time
from pathlib import Path


def _limit_blas(argv):
    """Set the BLAS thread count of ``--blas-threads`` (default 1) in the environment, before numpy loads."""
    n = "1"
    for i, a in enumerate(argv):
        if a.startswith("--blas-threads="):
            n = a.split("=", 1)[1]
        elif a == "--blas-threads" and i + 1 < len(argv):
            n = argv[i + 1]
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[var] = n


if __name__ == "__main__":
    # before numpy's BLAS starts its threads
    _limit_blas(sys.argv)

import numpy as np  # noqa: E402

from gbs_theory.belief import Beliefs  # noqa: E402
from gbs_theory.domains import random_mdp  # noqa: E402
from gbs_theory.expert import NoisyExpert  # noqa: E402
from gbs_theory.strategies import EMG  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository root, for the tests package
from tests.test_emg import PreviousEMG  # noqa: E402


def _timed(f, *args):
    c, w = time.process_time(), time.perf_counter()
    out = f(*args)
    return out, time.process_time() - c, time.perf_counter() - w


def one_run(problem, n_trials, n_baseline, n_steps, seed):
    """Simulate the trials; returns per-run totals (cpu, wall) of both sides and the count of differing queries."""
    hs, noise = problem.hypotheses, problem.noise
    new = EMG().bind(problem, noise)
    old = PreviousEMG(new.mdp, new.rewards, new.noise, new.tie, new.atol)
    expert = NoisyExpert.from_problem(problem)
    rngs = [np.random.default_rng([seed, i]) for i in range(n_trials)]
    beliefs = Beliefs.from_prior(hs, n_trials)
    times = np.zeros((2, 2))
    differ = 0
    for _ in range(n_steps):
        first = Beliefs(hs, beliefs.log_probabilities[:n_baseline])
        q_old, c, w = _timed(old.select_batch, first, copy.deepcopy(rngs[:n_baseline]))
        times[1] += c, w
        q, c, w = _timed(new.select_batch, beliefs, rngs)
        times[0] += c, w
        differ += int((q.index[:n_baseline] != q_old.index).sum())
        actions = expert.answer_actions(q.index, np.array(rngs, dtype=object))
        beliefs = beliefs.update(q.index, actions, noise)
    return times, differ


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=200)
    parser.add_argument("--baseline-trials", type=int, default=None, help="default: --trials")
    parser.add_argument("--steps", type=int, default=50)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--blas-threads", type=int, default=1, help="set before numpy starts (default 1)")
    args = parser.parse_args(argv)
    args.baseline_trials = args.trials if args.baseline_trials is None else args.baseline_trials
    if not 1 <= args.baseline_trials <= args.trials:
        parser.error(f"--baseline-trials must lie in 1 .. --trials ({args.trials}); got {args.baseline_trials}")
    problem = random_mdp(10, 5, rng=0)
    print(f"random_mdp(10, 5, rng=0): {problem.hypotheses.n_hypotheses} hypotheses, {problem.hypotheses.n_cells} "
          f"cells; {args.trials} trials x {args.steps} steps (baseline on {args.baseline_trials} trials), "
          f"BLAS threads {os.environ.get('OPENBLAS_NUM_THREADS', 'default')}")
    runs = []
    for r in range(args.repeats):
        print(f"  load average before run {r}: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
        times, differ = one_run(problem, args.trials, args.baseline_trials, args.steps, seed=r)
        times[1] *= args.trials / args.baseline_trials
        runs.append(times)
        print(f"  run {r}: new {times[0, 0]:.2f} s CPU / {times[0, 1]:.2f} s wall; baseline {times[1, 0]:.2f} s CPU"
              f" / {times[1, 1]:.2f} s wall; queries that differ: {differ} of {args.baseline_trials * args.steps}")
    runs = np.array(runs)
    scale = 1000.0 / args.steps
    for j, label in enumerate(("CPU", "wall")):
        new, old = runs[:, 0, j], runs[:, 1, j]
        ratio = old / new
        print(f"{label:>4} per step ({args.trials} trials): new {np.median(new) * scale:.1f} ms "
              f"[{new.min() * scale:.1f}, {new.max() * scale:.1f}], baseline {np.median(old) * scale:.1f} ms "
              f"[{old.min() * scale:.1f}, {old.max() * scale:.1f}]"
              f"{' (extrapolated)' if args.baseline_trials < args.trials else ''}; ratio x{np.median(ratio):.1f} "
              f"[{ratio.min():.1f}, {ratio.max():.1f}]")
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())} (CPU time is the figure that counts)")


if __name__ == "__main__":
    main()
