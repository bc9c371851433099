"""Benchmark: k-neighbour graphs (k = 1, 2) by multi-index hashing against an all-pairs scan.

Run: ``python benchmarks/bench_neighborhood.py [--sample 300]``.

Spaces: the driver domain (``gbs_theory.domains.driver.driver(rng=0)``, N = 16,875 cells,
K = 500) and a synthetic space of the same number of states whose neighbouring cells look
alike (threshold hypotheses on a 5 x 15 x 15 x 15 grid). The baseline is the all-pairs
scan of the definition (numpy, one row of cells against all others at a time), run on a
subsample of rows and extrapolated to the N (N - 1) / 2 pairs. The script also counts the
candidate pairs that plain block hashing with k + 1 blocks would verify, the blow-up the
cost model avoids. Absolute times depend on the machine's load, printed first.
"""

import argparse
import os
import time
import tracemalloc

import numpy as np

from gbs_theory.hypotheses import HypothesisSpace
from gbs_theory.neighborhood import _coordinate_hashes, neighbor_graph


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


def timed(fn):
    tracemalloc.start()
    t = time.perf_counter()
    out = fn()
    elapsed = time.perf_counter() - t
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return out, elapsed, peak


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sample", type=int, default=300, help="rows of the all-pairs scan actually run")
    args = parser.parse_args()
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    warm = lookalike_space(n_hypotheses=40, n_slots=4)
    neighbor_graph(warm, 1), neighbor_graph(warm, 2)  # compile the kernels outside the timings
    rng = np.random.default_rng(0)
    for name, hs in spaces().items():
        N, K = hs.n_cells, hs.n_hypotheses
        print(f"\n== {name}: N = {N} cells, K = {K} hypotheses, A = {hs.n_actions}")
        rows = np.sort(rng.choice(N, size=min(args.sample, N), replace=False))
        for k in (1, 2):
            graph, t_fast, peak = timed(lambda: neighbor_graph(hs, k))
            _, t_scan, _ = timed(lambda: all_pairs_scan(hs, k, rows))
            # Row i of the scan compares N - 1 - i pairs; scale by the pairs actually compared.
            compared = float(np.sum(N - 1 - rows))
            t_all = t_scan * (N * (N - 1) / 2) / compared
            print(f"k = {k}: hashing {t_fast:6.2f} s (peak {peak / 2**20:6.0f} MiB traced), "
                  f"{graph.number_of_edges()} edges; all-pairs scan {t_all:7.1f} s (extrapolated from "
                  f"{rows.size} rows, {t_scan:.2f} s); ratio {t_all / t_fast:6.1f}x; "
                  f"plain {k + 1}-block hashing would verify {block_candidates(hs, k):.3g} candidate pairs")


if __name__ == "__main__":
    main()
