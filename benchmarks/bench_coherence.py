"""Benchmark: the certified coherence c* against the unreduced LP and against the previous method.

Run: ``python benchmarks/bench_coherence.py [--repeats 3] [--baseline-cells 0 | N1 N2 ...] [--synthetic]``,
or ``python benchmarks/bench_coherence.py --sweep 20 [--driver-seeds 3]`` for the fallback statistics.

Space: the driver domain (N = 16,875 cells, K = 500, 5 actions), and with ``--synthetic``
also the look-alike synthetic space of ``bench_neighborhood.py``. Timed in one process,
each over ``--repeats`` runs (median and spread, wall and process CPU time, see
``_timing.py``):

* c* with the defaults (reduction, double oracle, HiGHS's dual simplex warm-started
  across rounds first in the chain), with two threads and with one;
* the previous method: ``solver="CLARABEL", batch=50`` (Clarabel through cvxpy re-solving
  every restricted game from scratch, 50 rows and columns per round), two threads;
* the naive baseline, once: the unreduced LP of every action solved directly by Clarabel
  through cvxpy, one action after the other. ``--baseline-cells 0`` (the default) solves it
  on all cells; ``--baseline-cells N1 N2 ...`` on that many cells drawn at random instead,
  and extrapolates to all cells by a power law fitted to those sizes (printed as such).

Absolute times depend on the machine's load, printed before and after; the CPU time
depends much less on it.

``--sweep S`` instead computes c* on every domain of :mod:`gbs_theory.domains` for rng
0..S-1 (the puddle world also at sizes 5, 10 and 30; the driver domain on
``--driver-seeds`` seeds) and counts, over all games that needed an LP, which attempt of
the fallback chain was accepted and how many were accepted on the first solver's
certificate although it reported a status other than ``optimal`` on some LP.
"""

import argparse
import collections
import time

import numpy as np
from _timing import load_line, ratio_line, timed
from bench_neighborhood import spaces

from gbs_theory.coherence import coherence, solve_game
from gbs_theory.domains import DOMAINS
from gbs_theory.errors import SolverError


def describe(res):
    per_action = ", ".join(f"{c:+.8f}" for c in res.per_action)
    solves = [g.n_solves for g in res.games]
    solvers = sorted({g.solver for g in res.games})
    return (f"c* = {res.c_star:+.10f} (certified in [{res.c_star_bounds[0]:+.10f}, {res.c_star_bounds[1]:+.10f}], "
            f"gap {res.gap:.1e}); c_a = [{per_action}]; LP solves per action {solves}; accepted {solvers}; "
            f"reduced shapes {res.reduced_shapes.tolist()}")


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


def naive_values(hs, cells):
    """Each action's game on ``cells``, unreduced, solved directly by Clarabel through cvxpy."""
    return np.array([solve_game(hs.signs[:, cells, a], solver="CLARABEL", reduce=False, method="direct").value
                     for a in range(hs.n_actions)])


def naive_baseline(hs, sizes):
    """The naive baseline on all cells (``sizes == [0]``), or on each size with a power-law extrapolation.

    Returns ``(timing, scale, note, values)``: ``scale`` multiplies the timing to estimate all
    cells, ``values`` are the c_a on all cells (None when extrapolated).
    """
    if sizes == [0]:
        t = timed("naive: unreduced direct Clarabel LP of every action, all cells", lambda: naive_values(
            hs, np.arange(hs.n_cells)), repeats=1)
        print(t.line())
        return t, 1.0, "measured at full size", t.result
    timings = []
    for n in sizes:
        cells = np.sort(np.random.default_rng(0).choice(hs.n_cells, size=n, replace=False))
        timings.append(timed(f"naive: unreduced direct Clarabel LP of every action, {n} random cells",
                             lambda cells=cells: naive_values(hs, cells), repeats=1))
        print(timings[-1].line())
    if len(sizes) < 2:
        raise SystemExit("--baseline-cells: give 0 (all cells) or at least two sizes to fit the extrapolation")
    slope, _ = np.polyfit(np.log(sizes), np.log([t.median_wall for t in timings]), 1)
    scale = (hs.n_cells / sizes[-1]) ** slope
    note = (f"EXTRAPOLATED to {hs.n_cells} cells from {sizes} cells by wall ~ cells^{slope:.2f} fitted to these "
            f"sizes (x{scale:.1f} on the largest)")
    print(f"naive at {hs.n_cells} cells: about {scale * timings[-1].median_wall:.0f} s wall ({note})")
    return timings[-1], scale, note, None


def bench_space(name, hs, repeats, sizes):
    print(f"\n== {name}: N = {hs.n_cells} cells, K = {hs.n_hypotheses} hypotheses, A = {hs.n_actions}")
    new = timed("c* default, 2 threads", lambda: coherence(hs, n_jobs=2), repeats)
    print(new.line(describe(new.result)))
    one = timed("c* default, 1 thread", lambda: coherence(hs, n_jobs=1), repeats)
    print(one.line())
    previous = timed("previous method (solver='CLARABEL', batch=50), 2 threads",
                     lambda: coherence(hs, solver="CLARABEL", batch=50, n_jobs=2), repeats)
    print(previous.line(describe(previous.result)))
    print(ratio_line(new, previous))
    diff = np.abs(previous.result.per_action - new.result.per_action).max()
    print(f"largest |c_a(previous) - c_a(default)| = {diff:.1e}")
    naive, scale, note, values = naive_baseline(hs, sizes)
    print(ratio_line(new, naive, scale) + f" [{note}]")
    if values is not None:
        print(f"largest |c_a(naive) - c_a(default)| = {np.abs(values - new.result.per_action).max():.1e}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="repeats of each c* timing (median and spread)")
    parser.add_argument("--baseline-cells", type=int, nargs="+", default=[0],
                        help="0: naive baseline on all cells; else two or more sizes to extrapolate from")
    parser.add_argument("--synthetic", action="store_true", help="also the look-alike synthetic space")
    parser.add_argument("--sweep", type=int, default=0, metavar="S", help="fallback statistics over rng 0..S-1")
    parser.add_argument("--driver-seeds", type=int, default=3, help="driver seeds of the sweep")
    args = parser.parse_args()
    if args.repeats < 1:
        parser.error(f"--repeats must be at least 1; got {args.repeats}")
    if args.baseline_cells != [0] and (len(args.baseline_cells) < 2 or min(args.baseline_cells) < 2):
        parser.error(f"--baseline-cells must be 0 or two or more sizes >= 2; got {args.baseline_cells}")
    print(load_line())
    if args.sweep:
        sweep(args.sweep, args.driver_seeds)
    else:
        solve_game(np.array([[1, -1, 1], [1, 1, -1], [-1, 1, 1]]))  # compile the kernels outside the timings
        for name, hs in spaces().items():
            if name == "driver" or args.synthetic:
                bench_space(name, hs, args.repeats, args.baseline_cells)
    print(load_line())


if __name__ == "__main__":
    main()
