"""Benchmark: the neighborliness, and k-neighbour graphs (k = 1, 2), against all-pairs scans.

Run: ``python benchmarks/bench_neighborhood.py [--part neighborliness|graphs|all] [--repeats 3]
[--sample 300] [--packed-sample 4000]``.

Spaces: the driver domain (``gbs_theory.domains.driver.driver(rng=0)``, N = 16,875 cells,
K = 500) and a synthetic space of the same number of states whose neighbouring cells look
alike (threshold hypotheses on a 5 x 15 x 15 x 15 grid).

Neighborliness (the default part): ``neighborliness`` beside the quadratic path it
replaced, kept below as the baseline (``old_neighborliness``: the 1-neighbour graph by
hashing, with the library's kernels, then Prim's algorithm over all pairs with a per-word
early exit and the bit-trick popcount), in this process, each repeated, with the median and
the range of the wall and the CPU times. The load average is printed before and after: on a
shared machine the wall time measures the other processes as much as the code, so the CPU
time is the figure to compare.

Graphs (``--part graphs``): the baseline is the all-pairs scan of the definition (numpy,
one row of cells against all others at a time), run on a subsample of rows and
extrapolated to the N (N - 1) / 2 pairs; a stronger baseline is our compiled all-pairs scan
on bit-packed rows (``method="all_pairs"``), run on a subsample of cells and extrapolated
quadratically. The script also counts the candidate pairs that plain block hashing with
k + 1 blocks would verify, the blow-up the cost model avoids.
"""

import argparse
import os
import resource
import time
import tracemalloc

import numba as nb
import numpy as np

from gbs_theory.hypotheses import HypothesisSpace
from gbs_theory.neighborhood import (
    _coordinate_hashes,
    _is_connected,
    _neighbor_edges,
    _packed_rows,
    neighbor_graph,
    neighborliness,
)

# ---------------------------------------------------------------------------------------
# The baseline: the neighborliness as computed before the threshold scan


@nb.njit(cache=True, inline="always")
def _popcount_bits(x):
    x = x - ((x >> np.uint64(1)) & np.uint64(0x5555555555555555))
    x = (x & np.uint64(0x3333333333333333)) + ((x >> np.uint64(2)) & np.uint64(0x3333333333333333))
    x = (x + (x >> np.uint64(4))) & np.uint64(0x0F0F0F0F0F0F0F0F)
    return (x * np.uint64(0x0101010101010101)) >> np.uint64(56)


@nb.njit(cache=True)
def _distance_upto(rows, i, j, limit):
    """``d(i, j)`` if it is at most ``limit``, else some value above ``limit``."""
    A, W = rows.shape[1], rows.shape[2]
    d = 0
    for w in range(W):
        acc = np.uint64(0)
        for a in range(A):
            acc |= rows[i, a, w] ^ rows[j, a, w]
        d += np.int64(_popcount_bits(acc))
        if d > limit:
            return d
    return d


@nb.njit(cache=True)
def _prim_bottleneck(rows):
    """The largest edge of a minimum spanning tree of the complete distance graph (Prim)."""
    N = rows.shape[0]
    limit = rows.shape[1] * rows.shape[2] * 64
    best = np.full(N, limit + 1, dtype=np.int64)
    done = np.zeros(N, dtype=np.bool_)
    current = 0
    done[0] = True
    bottleneck = 0
    for _ in range(N - 1):
        nxt = -1
        for v in range(N):
            if not done[v]:
                best[v] = min(best[v], _distance_upto(rows, current, v, best[v] - 1))
                if nxt < 0 or best[v] < best[nxt]:
                    nxt = v
        bottleneck = max(bottleneck, best[nxt])
        done[nxt] = True
        current = nxt
    return bottleneck


def old_neighborliness(hs):
    """The neighborliness by the former path: 1 if the 1-neighbour graph is connected, else Prim on all pairs."""
    if hs.n_cells == 1:
        return 0
    if _is_connected(hs.n_cells, *_neighbor_edges(hs, 1)[:2]):
        return 1
    return int(_prim_bottleneck(_packed_rows(hs)))


# ---------------------------------------------------------------------------------------
# Spaces and timing


def lookalike_space(rng=0, n_hypotheses=500, n_lanes=5, n_slots=15):
    """Threshold hypotheses on the driver's state grid: cells near each other look alike.

    State ``(lane, d_1, d_2, d_3)``. Hypothesis ``k`` prefers action ``a1_k`` when the agent
    is in lane ``l_k`` and ``d_{c_k} < theta_k``, and ``a2_k`` otherwise; one optimal action
    everywhere (Assumption 1). Moving one car by one slot changes few hypotheses.
    """
    rng = np.random.default_rng(rng)
    grid = np.stack(np.unravel_index(np.arange(n_lanes * n_slots ** 3), (n_lanes,) + (n_slots,) * 3), axis=1)
    coord = rng.integers(1, 4, size=n_hypotheses)
    theta = rng.integers(1, n_slots, size=n_hypotheses)
    lane = rng.integers(0, n_lanes, size=n_hypotheses)
    a1 = rng.integers(0, n_lanes, size=n_hypotheses)
    a2 = (a1 + rng.integers(1, n_lanes, size=n_hypotheses)) % n_lanes
    inside = (grid[None, :, 0] == lane[:, None]) & (grid[:, coord].T < theta[:, None])
    best = np.where(inside, a1[:, None], a2[:, None])
    sets = np.zeros((n_hypotheses, grid.shape[0], n_lanes), dtype=bool)
    np.put_along_axis(sets, best[:, :, None], True, axis=2)
    return HypothesisSpace.from_optimal_sets(sets)


def spaces():
    out = {}
    try:
        from gbs_theory.domains.driver import driver
    except ImportError as err:
        print(f"driver domain not available ({err}); synthetic space only")
    else:
        t = time.perf_counter()
        out["driver"] = driver(rng=0).hypotheses
        print(f"driver built in {time.perf_counter() - t:.1f} s")
    out["look-alike synthetic"] = lookalike_space()
    return out


def all_pairs_scan(hs, k, rows):
    """The definition, for the given rows against every cell: pairs (i, j > i) within distance k.

    Each cell's optimal sets are coded as one small integer per hypothesis (uint8 for up to
    8 actions), so a row of the scan is one vectorised comparison of N x K bytes.
    """
    sets = hs.optimal_sets()
    dtype = np.uint8 if sets.shape[2] <= 8 else np.int64
    codes = np.ascontiguousarray((sets * (1 << np.arange(sets.shape[2]))).sum(axis=2).T.astype(dtype))  # (N, K)
    found = 0
    for i in rows:
        d = (codes[i + 1:] != codes[i]).sum(axis=1)
        found += int((d <= k).sum())
    return found


def block_candidates(hs, k):
    """Candidate pairs of plain pigeonhole hashing with k + 1 contiguous blocks (with repeats)."""
    coord = _coordinate_hashes(hs)
    starts = np.linspace(0, hs.n_hypotheses, k + 2).astype(np.int64)[:-1]
    blocks = np.add.reduceat(coord, starts, axis=1)
    total = 0
    for b in range(k + 1):
        counts = np.unique(blocks[:, b], return_counts=True)[1].astype(np.float64)
        total += (counts * (counts - 1) / 2).sum()
    return total


def cpu_time():
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def timed(fn, trace=True):
    """``(result, wall seconds, CPU seconds, peak traced bytes or None)`` of ``fn()``."""
    if trace:
        tracemalloc.start()
    t, c = time.perf_counter(), cpu_time()
    out = fn()
    elapsed, cpu = time.perf_counter() - t, cpu_time() - c
    peak = tracemalloc.get_traced_memory()[1] if trace else None
    if trace:
        tracemalloc.stop()
    return out, elapsed, cpu, peak


def load():
    one, five, _ = os.getloadavg()
    return f"load average {one:.1f} (1 min), {five:.1f} (5 min) on {os.cpu_count()} cores"


def repeated(fn, repeats):
    """``(results, wall seconds, CPU seconds)`` of ``repeats`` calls of ``fn()``."""
    runs = [timed(fn, trace=False) for _ in range(repeats)]
    return [r[0] for r in runs], np.array([r[1] for r in runs]), np.array([r[2] for r in runs])


def spread(times):
    return f"{np.median(times):6.2f} s [{times.min():.2f}, {times.max():.2f}]"


def bench_neighborliness(hs, repeats):
    warm = lookalike_space(n_hypotheses=40, n_slots=4)
    old_neighborliness(warm), neighborliness(warm)  # compile the kernels outside the timings
    print(f"neighborliness, {repeats} repeats, median [min, max]; {load()}")
    old, old_wall, old_cpu = repeated(lambda: old_neighborliness(hs), repeats)
    new, new_wall, new_cpu = repeated(lambda: neighborliness(hs), repeats)
    if len(set(old + new)) != 1:
        raise SystemExit(f"the two paths disagree: {old} against {new}")
    print(f"  value {new[0]} by both paths")
    print(f"  old (hashing at k = 1, then Prim on all pairs): wall {spread(old_wall)}, CPU {spread(old_cpu)}")
    print(f"  new (threshold scan from a sampled bound):      wall {spread(new_wall)}, CPU {spread(new_cpu)}")
    print(f"  old / new: CPU {np.median(old_cpu) / np.median(new_cpu):.1f}x, "
          f"wall {np.median(old_wall) / np.median(new_wall):.1f}x (the CPU ratio is the one to trust under load)")
    print(f"  {load()}")


def bench_graphs(name, hs, args, rng):
    N = hs.n_cells
    rows = np.sort(rng.choice(N, size=min(args.sample, N), replace=False))
    cells = np.sort(rng.choice(N, size=min(args.packed_sample, N), replace=False))
    subspace = HypothesisSpace.from_optimal_sets(hs.optimal_sets()[:, cells, :])
    for k in (1, 2):
        graph, t_fast, c_fast, peak = timed(lambda k=k: neighbor_graph(hs, k))
        _, t_scan, c_scan, _ = timed(lambda k=k: all_pairs_scan(hs, k, rows))
        # Row i of the scan compares N - 1 - i pairs; scale by the pairs actually compared.
        scale = (N * (N - 1) / 2) / float(np.sum(N - 1 - rows))
        _, t_packed, c_packed, _ = timed(lambda k=k: neighbor_graph(subspace, k, method="all_pairs"))
        packed_scale = (N / subspace.n_cells) ** 2
        print(f"k = {k}: hashing wall {t_fast:5.2f} s, CPU {c_fast:5.2f} s (peak {peak / 2**20:4.0f} MiB "
              f"traced), {graph.number_of_edges()} edges; plain {k + 1}-block hashing would verify "
              f"{block_candidates(hs, k):.3g} candidate pairs")
        print(f"       numpy all-pairs scan wall {t_scan * scale:6.1f} s, CPU {c_scan * scale:6.1f} s "
              f"(from {rows.size} rows): {t_scan * scale / t_fast:5.1f}x wall, {c_scan * scale / c_fast:5.1f}x CPU")
        print(f"       compiled bit-packed all-pairs wall {t_packed * packed_scale:6.1f} s, CPU "
              f"{c_packed * packed_scale:6.1f} s (from {subspace.n_cells} cells): "
              f"{t_packed * packed_scale / t_fast:5.1f}x wall, {c_packed * packed_scale / c_fast:5.1f}x CPU")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--part", choices=["neighborliness", "graphs", "all"], default="neighborliness")
    parser.add_argument("--repeats", type=int, default=3, help="timed runs of each neighborliness path")
    parser.add_argument("--sample", type=int, default=300, help="rows of the numpy all-pairs scan actually run")
    parser.add_argument("--packed-sample", type=int, default=4000, help="cells of the compiled all-pairs scan")
    args = parser.parse_args()
    print(load())
    warm = lookalike_space(n_hypotheses=40, n_slots=4)
    neighbor_graph(warm, 1), neighbor_graph(warm, 2)  # compile the kernels outside the timings
    rng = np.random.default_rng(0)
    for name, hs in spaces().items():
        print(f"\n== {name}: N = {hs.n_cells} cells, K = {hs.n_hypotheses} hypotheses, A = {hs.n_actions}")
        if args.part in ("neighborliness", "all"):
            bench_neighborliness(hs, args.repeats)
        if args.part in ("graphs", "all"):
            bench_graphs(name, hs, args, rng)


if __name__ == "__main__":
    main()
