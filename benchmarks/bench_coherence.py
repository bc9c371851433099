"""Benchmark: the certified coherence c* (reduction + double oracle) against the unreduced LP.

Run: ``python benchmarks/bench_coherence.py [--baseline-cells 3000] [--full-baseline]``, or
``python benchmarks/bench_coherence.py --sweep 20 [--driver-seeds 3]`` for the fallback statistics.

Spaces: the driver domain (N = 16,875 cells, K = 500, 5 actions) when it is available, and
the look-alike synthetic space of ``bench_neighborhood.py``. For each: the whole c* with the
defaults (Clarabel, reduction, double oracle, one thread per core) and with one thread;
then the naive method, the unreduced LP of one action solved directly by Clarabel, against
the default method on the same matrix: on ``--baseline-cells`` cells drawn at random by
default, on all cells with ``--full-baseline`` (minutes). Absolute times depend on the machine's
load, printed first; the process CPU time (all threads) is printed beside the wall time,
as it depends much less on the load.

``--sweep S`` instead computes c* on every domain of :mod:`gbs_theory.domains` for rng
0..S-1 (the puddle world also at sizes 5, 10 and 30; the driver domain on
``--driver-seeds`` seeds) and counts, over all games that needed an LP, which attempt of
the fallback chain was accepted and how many were accepted on the first solver's
certificate although it reported a status other than ``optimal`` on some LP.
"""

import argparse
import collections
import os
import resource
import time

import numpy as np
from bench_neighborhood import spaces

from gbs_theory.coherence import coherence, solve_game
from gbs_theory.domains import DOMAINS
from gbs_theory.errors import SolverError


def describe(res):
    per_action = ", ".join(f"{c:+.6f}" for c in res.per_action)
    solves = [g.n_solves for g in res.games]
    methods = sorted({g.method for g in res.games})
    solvers = sorted({g.solver for g in res.games})
    return (f"c* = {res.c_star:+.8f} (certified in [{res.c_star_bounds[0]:+.8f}, {res.c_star_bounds[1]:+.8f}], "
            f"gap {res.gap:.1e}); c_a = [{per_action}]; LP solves per action {solves}; methods {methods}; "
            f"accepted solvers {solvers}; "
            f"reduced shapes {res.reduced_shapes.tolist()}")


def cpu_time():
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def sweep_spaces(n_seeds, driver_seeds):
    """``(label, constructor kwargs)`` of the sweep, domain by domain."""
    for name in ("chain", "random", "puddle", "trap", "grid"):
        for seed in range(n_seeds):
            yield f"{name} rng={seed}", name, {"rng": seed}
    for n in (5, 10, 30):
        for seed in range(n_seeds):
            yield f"puddle n={n} rng={seed}", "puddle", {"rng": seed, "n": n}
    for seed in range(driver_seeds):
        yield f"driver rng={seed}", "driver", {"rng": seed}


def game_outcome(game):
    """How one game was settled: by a shortcut, or by which attempt, with which statuses."""
    if not game.attempts:
        return "exact shortcut"
    accepted = game.attempts[-1]
    if len(game.attempts) > 1:
        return f"accepted on attempt {len(game.attempts)} ({accepted.solver})"
    if accepted.status != "optimal":
        return "accepted on the first certificate, final status not optimal"
    if accepted.n_not_optimal:
        return "accepted on the first certificate, some restricted LP not optimal"
    return "accepted on the first certificate, every LP optimal"


def sweep(n_seeds, driver_seeds):
    counts = collections.Counter()
    by_domain = collections.defaultdict(collections.Counter)
    worst_gap, failures, start = 0.0, [], time.perf_counter()
    for label, name, kwargs in sweep_spaces(n_seeds, driver_seeds):
        hs = DOMAINS[name](**kwargs).hypotheses
        try:
            res = coherence(hs)
        except SolverError as err:
            failures.append(f"{label}: {err}")
            continue
        worst_gap = max(worst_gap, res.gap)
        for g in res.games:
            outcome = game_outcome(g)
            counts[outcome] += 1
            by_domain[name][outcome] += 1
    print(f"{sum(counts.values())} games in {time.perf_counter() - start:.0f} s; worst certificate gap "
          f"{worst_gap:.2e}; {len(failures)} spaces failed")
    for outcome, n in sorted(counts.items()):
        print(f"  {n:5d}  {outcome}")
    for name, c in by_domain.items():
        print(f"{name}: " + ", ".join(f"{n} {outcome}" for outcome, n in sorted(c.items())))
    for failure in failures:
        print("FAILED", failure)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline-cells", type=int, default=3000, help="cells of the unreduced-LP comparison")
    parser.add_argument("--full-baseline", action="store_true", help="solve the unreduced LP on all cells")
    parser.add_argument("--sweep", type=int, default=0, metavar="S", help="fallback statistics over rng 0..S-1")
    parser.add_argument("--driver-seeds", type=int, default=3, help="driver seeds of the sweep")
    args = parser.parse_args()
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    if args.sweep:
        sweep(args.sweep, args.driver_seeds)
        return
    solve_game(np.array([[1, -1, 1], [1, 1, -1], [-1, 1, 1]]))  # compile the kernels outside the timings
    for name, hs in spaces().items():
        print(f"\n== {name}: N = {hs.n_cells} cells, K = {hs.n_hypotheses} hypotheses, A = {hs.n_actions}")
        for n_jobs in (None, 1):
            t, c = time.perf_counter(), cpu_time()
            res = coherence(hs, n_jobs=n_jobs)
            label = "threads = cores" if n_jobs is None else "1 thread"
            print(f"coherence ({label}): wall {time.perf_counter() - t:6.2f} s, CPU {cpu_time() - c:6.2f} s; "
                  f"{describe(res)}")
        a = int(np.argmax(res.per_action))
        n = hs.n_cells if args.full_baseline else min(args.baseline_cells, hs.n_cells)
        cells = np.sort(np.random.default_rng(0).choice(hs.n_cells, size=n, replace=False))
        M = hs.signs[:, cells, a]
        t, c = time.perf_counter(), cpu_time()
        fast = solve_game(M)
        t_fast, c_fast = time.perf_counter() - t, cpu_time() - c
        t, c = time.perf_counter(), cpu_time()
        naive = solve_game(M, reduce=False, method="direct")
        t_naive, c_naive = time.perf_counter() - t, cpu_time() - c
        print(f"action {a}, {n} cells: unreduced direct LP wall {t_naive:7.2f} s, CPU {c_naive:7.2f} s (value "
              f"{naive.value:+.8f}, {naive.method}, {naive.solver}); reduction + double oracle wall {t_fast:6.2f} s, CPU "
              f"{c_fast:6.2f} s (value {fast.value:+.8f}, {fast.method}, {fast.solver}, reduced {fast.reduced_shape}, "
              f"{fast.n_solves} LPs); ratio {t_naive / t_fast:5.1f}x wall, {c_naive / c_fast:5.1f}x CPU")


if __name__ == "__main__":
    main()
