"""Benchmark: the neighborliness, and k-neighbour graphs (k = 1, 2), against all-pairs scans.

Run: ``python benchmarks/bench_neighborhood.py [--part neighborliness|graphs|all] [--repeats 3]
[--scan-rows 200 400 [--scan-check 800]]``.

Spaces: the driver domain (``gbs_theory.domains.driver.driver(rng=0)``, N = 16,875 cells,
K = 500, 5 actions) and a synthetic space of the same number of states whose neighbouring
cells look alike (threshold hypotheses on a 5 x 15 x 15 x 15 grid).

Every timing is the median [min, max] over ``--repeats`` runs of wall and process CPU time
(all threads), code and baseline in this process, with the load average before and after;
ratios are of the medians. On a shared machine the CPU ratio is the figure that counts.

Neighborliness (the default part): ``neighborliness`` (target on the driver: under 2 s)
beside the quadratic path it replaced, kept below as the baseline (``old_neighborliness``:
the 1-neighbour graph by hashing, with the library's kernels, then Prim's algorithm over
all pairs with a per-word early exit and the bit-trick popcount), both at full size; the
two values must agree.

Graphs (``--part graphs``): ``neighbor_graph(hs, k)`` (hashing) against two baselines.
(1) Our compiled all-pairs scan on bit-packed rows (``method="all_pairs"``), at full size;
the edge counts must agree. (2) The all-pairs scan of the definition in numpy (one row of
cells against all later cells at a time; one scan gives the distances, hence the edges for
every k, and its time is compared with each k's) runs at full size too, once (about a
minute of CPU per space; its edge counts are checked). With ``--scan-rows`` it is
EXTRAPOLATED instead: run on that many rows drawn at random (``--repeats`` runs each), its
time fitted as ``a + b x`` in x = the pairs compared (row i compares N - 1 - i pairs),
predicted at x = N (N - 1) / 2 and checked against a run on ``--scan-check`` rows not
fitted to. The script also counts the candidate pairs that plain block hashing with k + 1
blocks would verify, the blow-up the cost model avoids.
"""

import argparse
import time
import tracemalloc

import numba as nb
import numpy as np
from _timing import extrapolate, load_line, ratio_line, timed

from gbs_theory.hypotheses import HypothesisSpace
from gbs_theory.neighborhood import (
    _coordinate_hashes,
    _is_connected,
    _neighbor_edges,
    _packed_rows,
    neighbor_graph,
    neighborliness,
)

TARGETS = {"driver": 2.0}  # seconds, for neighborliness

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
    """The benchmark's hypothesis spaces by name: the driver domain (when available) and the look-alike one."""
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


def all_pairs_scan(hs, ks, rows):
    """The definition, for the given rows against every later cell: ``{k: pairs (i, j > i) within distance k}``.

    Each cell's optimal sets are coded as one small integer per hypothesis (uint8 for up to
    8 actions), so a row of the scan is one vectorised comparison of N x K bytes.
    """
    sets = hs.optimal_sets()
    dtype = np.uint8 if sets.shape[2] <= 8 else np.int64
    codes = np.ascontiguousarray((sets * (1 << np.arange(sets.shape[2]))).sum(axis=2).T.astype(dtype))  # (N, K)
    found = dict.fromkeys(ks, 0)
    for i in rows:
        d = (codes[i + 1:] != codes[i]).sum(axis=1)
        for k in ks:
            found[k] += int((d <= k).sum())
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


def bench_neighborliness(name, hs, repeats):
    print(f"neighborliness; {load_line()}")
    old = timed("old path (hashing at k = 1, then Prim on all pairs)", lambda: old_neighborliness(hs), repeats)
    new = timed("neighborliness (threshold scan from a sampled bound)", lambda: neighborliness(hs), repeats)
    if old.result != new.result:
        raise SystemExit(f"the two paths disagree: {old.result} against {new.result}")
    target = TARGETS.get(name)
    note = "" if target is None else f"target {target:g} s: {'met' if new.median_cpu < target else 'NOT met'} (CPU)"
    print(f"  value {new.result} by both paths, full size")
    print(f"  {new.line(note)}")
    print(f"  {old.line()}")
    print(f"  {ratio_line(new, old)}")
    print(f"  {load_line()}")


def traced_peak(fn):
    """Peak bytes traced by tracemalloc during ``fn()`` (numpy allocations; not numba's)."""
    tracemalloc.start()
    fn()
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return peak


def numpy_scan(hs, args, rng):
    """The numpy all-pairs scan: a Timing at full size, or an Extrapolated from row samples; and its counts."""
    N, ks = hs.n_cells, (1, 2)
    if args.scan_rows is None:
        scan = timed("numpy all-pairs scan (all rows)", lambda: all_pairs_scan(hs, ks, range(N)), 1)
        return scan, scan.result

    def sample(n_rows):
        rows = np.sort(rng.choice(N, size=min(n_rows, N), replace=False))
        t = timed(f"numpy scan on {rows.size} rows", lambda: all_pairs_scan(hs, ks, rows), args.repeats)
        return float(np.sum(N - 1 - rows)), t

    fitted = [sample(n) for n in args.scan_rows]
    check = sample(args.scan_check)
    scan = extrapolate(f"numpy all-pairs scan (rows {', '.join(map(str, args.scan_rows))}; check {args.scan_check})",
                       fitted, N * (N - 1) / 2, "pairs compared", "linear", check)
    return scan, None


def bench_graphs(hs, args, rng):
    print(f"graphs; {load_line()}")
    scan, scan_counts = numpy_scan(hs, args, rng)
    print(f"  {scan.line('one scan gives the edges of every k')}")
    for k in (1, 2):
        fast = timed(f"neighbor_graph(hs, {k}) (hashing)", lambda k=k: neighbor_graph(hs, k), args.repeats)
        packed = timed(f"neighbor_graph(hs, {k}, method='all_pairs') (compiled, bit-packed)",
                       lambda k=k: neighbor_graph(hs, k, method="all_pairs"), args.repeats)
        edges = fast.result.number_of_edges()
        if packed.result.number_of_edges() != edges or (scan_counts is not None and scan_counts[k] != edges):
            raise SystemExit(f"k = {k}: the edge counts disagree: hashing {edges}, all pairs "
                             f"{packed.result.number_of_edges()}, numpy scan {scan_counts and scan_counts[k]}")
        peak = traced_peak(lambda k=k: neighbor_graph(hs, k))
        print(f"  k = {k}: {edges} edges (the same by every full-size method); hashing's peak traced memory "
              f"{peak / 2**20:.0f} MiB; plain {k + 1}-block hashing would verify {block_candidates(hs, k):.3g} "
              f"candidate pairs")
        print(f"    {fast.line()}")
        print(f"    {packed.line('full size')}")
        print(f"    {ratio_line(fast, packed)}")
        print(f"    {ratio_line(fast, scan)}")
    print(f"  {load_line()}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--part", choices=["neighborliness", "graphs", "all"], default="neighborliness")
    parser.add_argument("--repeats", type=int, default=3, help="timed runs of each path")
    parser.add_argument("--scan-rows", type=int, nargs="+", default=None,
                        help="extrapolate the numpy scan from these row samples (at least two sizes)")
    parser.add_argument("--scan-check", type=int, default=800, help="rows of the run that checks the fit")
    args = parser.parse_args()
    if args.scan_rows is not None and len(set(args.scan_rows)) < 2:
        parser.error(f"--scan-rows needs at least two distinct sizes; got {args.scan_rows}")
    print(load_line())
    warm = lookalike_space(n_hypotheses=40, n_slots=4)  # compile the kernels outside the timings
    old_neighborliness(warm), neighborliness(warm)
    for k in (1, 2):
        neighbor_graph(warm, k), neighbor_graph(warm, k, method="all_pairs")
    rng = np.random.default_rng(0)
    for name, hs in spaces().items():
        print(f"\n== {name}: N = {hs.n_cells} cells, K = {hs.n_hypotheses} hypotheses, A = {hs.n_actions}")
        if args.part in ("neighborliness", "all"):
            bench_neighborliness(name, hs, args.repeats)
        if args.part in ("graphs", "all"):
            bench_graphs(hs, args, rng)
    print(f"\n{load_line()}")


if __name__ == "__main__":
    main()
