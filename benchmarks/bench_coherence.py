"""Benchmark: the certified coherence c* (reduction + double oracle) against the unreduced LP.

Run: ``python benchmarks/bench_coherence.py [--baseline-cells 3000] [--full-baseline]``.

Spaces: the driver domain (N = 16,875 cells, K = 500, 5 actions) when it is available, and
the look-alike synthetic space of ``bench_neighborhood.py``. For each: the whole c* with the
defaults (Clarabel, reduction, double oracle, one thread per core) and with one thread;
then the naive method, the unreduced LP of one action solved directly by Clarabel, against
the default method on the same matrix: on ``--baseline-cells`` cells drawn at random by
default, on all cells with ``--full-baseline`` (minutes). Absolute times depend on the machine's
load, printed first; the process CPU time (all threads) is printed beside the wall time,
as it depends much less on the load.
"""

import argparse
import os
import resource
import time

import numpy as np

from bench_neighborhood import spaces
from gbs_theory.coherence import coherence, solve_game


def describe(res):
    per_action = ", ".join(f"{c:+.6f}" for c in res.per_action)
    solves = [g.n_solves for g in res.games]
    methods = sorted({g.method for g in res.games})
    return (f"c* = {res.c_star:+.8f} (certified in [{res.c_star_bounds[0]:+.8f}, {res.c_star_bounds[1]:+.8f}], "
            f"gap {res.gap:.1e}); c_a = [{per_action}]; LP solves per action {solves}; methods {methods}; "
            f"reduced shapes {res.reduced_shapes.tolist()}")


def cpu_time():
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline-cells", type=int, default=3000, help="cells of the unreduced-LP comparison")
    parser.add_argument("--full-baseline", action="store_true", help="solve the unreduced LP on all cells")
    args = parser.parse_args()
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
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
              f"{naive.value:+.8f}, {naive.method}); reduction + double oracle wall {t_fast:6.2f} s, CPU "
              f"{c_fast:6.2f} s (value {fast.value:+.8f}, {fast.method}, reduced {fast.reduced_shape}, "
              f"{fast.n_solves} LPs); ratio {t_naive / t_fast:5.1f}x wall, {c_naive / c_fast:5.1f}x CPU")


if __name__ == "__main__":
    main()
