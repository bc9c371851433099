"""Benchmark: the exact worst one-step rate (``gbs_theory.worst_step``) on the chain world and random spaces.

Run: ``python benchmarks/bench_worst_step.py [--chain 8 16 32] [--cap 60] [--skip-scaling]``.

Three tables:

* the rates of Algorithm 2, Algorithm 1 (pair test ``W > c_t`` as printed and ``W > c*``)
  and IQBC (literal committee) on the chain world (``chain_world(n, rng=0)``, beta* = 0.1,
  betahat = 0.2), beside Theorem 2's lambda;
* the same on small random MDPs (``random_mdp``, aggregated noise gamma* = 0.9,
  gammahat = 0.8, two actions so that every rule applies);
* scaling: for each rule, random Assumption-1 spaces with N = K cells and hypotheses and m
  actions, grown until one solve takes longer than ``--cap`` seconds; the largest size
  that finished is reported.

There is no baseline: these are the exact rates, and the times are those of one solve
each (wall clock, on whatever else the machine runs; the load average is printed before
and after).
"""

import argparse
import warnings

import numpy as np
from _timing import load_line, timed

from gbs_theory import GBS, IQBC, HypothesisSpace, NoiseModel
from gbs_theory.bounds import epsilon, rate_lambda
from gbs_theory.coherence import coherence
from gbs_theory.domains import chain_world, random_mdp
from gbs_theory.errors import GBSWarning, InvalidInputError
from gbs_theory.worst_step import worst_step

RULES = {"GBS v2": GBS(version=2), "GBS v1 (c_t)": GBS(version=1), "GBS v1 (c*)": GBS(version=1, threshold="c_star"),
         "IQBC literal": IQBC(committee="literal")}


def row(name, hs, noise, true):
    c_star = float(coherence(hs).c_star)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GBSWarning)
        lam = rate_lambda(epsilon(noise), c_star)
    cells = []
    for label, strategy in RULES.items():
        try:
            res = worst_step(hs, noise, true, strategy)
        except InvalidInputError as err:
            cells.append(f"{label}: n/a ({str(err)[:40]})")
            continue
        cells.append(f"{label}: rate {float(res.rate):.4g} (lower {res.lower:.4g}, {res.seconds:.1f} s)")
    print(f"{name} K={hs.n_hypotheses} N={hs.n_cells} m={hs.n_actions} c*={c_star:.3g} lambda={lam:.4g}\n    "
          + "\n    ".join(cells), flush=True)


def random_space(N, K, m, rng):
    gen = np.random.default_rng(rng)
    while True:
        best = gen.integers(0, m, size=(K, N))
        signs = np.where(best[:, :, None] == np.arange(m), 1, -1).astype(np.int8)
        hs = HypothesisSpace.from_signs(signs)
        if hs.n_hypotheses == K and hs.n_cells == N:
            return hs


def scaling(cap, m):
    noise = NoiseModel.per_action(0.1, n_actions=m, beta_hat=0.2)
    for label, strategy in RULES.items():
        best = None
        for n in (4, 6, 8, 12, 16, 24, 32, 48, 64):
            hs = random_space(n, n, m, rng=n)
            try:
                run = timed(f"{label}, m={m}: N=K={n}", lambda: worst_step(hs, noise, 0, strategy, time_limit=cap), 1)
            except InvalidInputError:
                break
            took = run.median_wall
            print(f"    {run.line()}", flush=True)
            if took > cap:
                break
            best = n
        print(f"  {label}, m={m}: largest N = K finishing within {cap:.0f} s: {best}", flush=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--chain", type=int, nargs="*", default=[8, 16, 32])
    parser.add_argument("--cap", type=float, default=60.0)
    parser.add_argument("--skip-scaling", action="store_true")
    args = parser.parse_args()
    print(load_line())
    print("Chain world (beta* = 0.1, betahat = 0.2):")
    for n in args.chain:
        pr = chain_world(n, rng=0, beta_star=0.1, beta_hat=0.2)
        row(f"  chain {n}", pr.hypotheses, pr.noise, pr.true_hypothesis)
    print("Random MDPs (two actions, aggregated noise gamma* = 0.9, gammahat = 0.8):")
    noise = NoiseModel.aggregated(0.9, gamma_hat=0.8)
    for X, n_rewards in ((5, 6), (6, 8), (8, 10)):
        pr = random_mdp(X, 2, rng=0, n_rewards=n_rewards)
        row(f"  random_mdp({X}, 2, n_rewards={n_rewards})", pr.hypotheses, noise, pr.true_hypothesis)
    if not args.skip_scaling:
        print("Scaling (random Assumption-1 spaces, N = K):")
        for m in (2, 3):
            scaling(args.cap, m)
    print(load_line())


if __name__ == "__main__":
    main()
