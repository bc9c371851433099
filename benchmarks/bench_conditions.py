"""Benchmark: the audit of the paper's conditions on the driver domain, given its structure or computing it.

Run: ``python benchmarks/bench_conditions.py [--repeats 3]``.

On ``driver(rng=0)`` (N = 16,875 cells, K = 500, 5 actions, its own noise model and true
hypothesis), in one process, after a warm-up that compiles the kernels:

* the two expensive inputs of :func:`gbs_theory.conditions.conditions` on their own:
  :func:`~gbs_theory.coherence.coherence` (c*, an LP per action) and
  :func:`~gbs_theory.neighborhood.neighborliness`;
* ``conditions(hs, noise, h*, coherence=..., neighborliness=...)`` given both
  (target: under 5 s);
* the baseline, the naive call ``conditions(hs, noise, h*)``, which computes both itself.
  Both reports must print the same text.

Everything runs at full size; nothing is extrapolated. Every timing is the median
[min, max] over ``--repeats`` runs of wall and process CPU time (all threads), with the
load average before and after; ratios are of the medians. On a shared machine the CPU
ratio is the figure that counts.
"""

import argparse

from _timing import load_line, ratio_line, timed

from gbs_theory.coherence import coherence
from gbs_theory.conditions import conditions
from gbs_theory.domains import chain_world, driver
from gbs_theory.neighborhood import neighborliness

TARGET = 5.0  # seconds, for the audit given the structure


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)

    small = chain_world(4, true_boundary=2, beta_star=0.1, beta_hat=0.2)  # compile the kernels outside the timings
    conditions(small.hypotheses, small.noise, small.true_hypothesis)
    problem = driver(rng=0)
    hs, noise, h_true = problem.hypotheses, problem.noise, problem.true_hypothesis
    print(f"{load_line()}\n\n== driver(rng=0): N = {hs.n_cells} cells, K = {hs.n_hypotheses} hypotheses, "
          f"A = {hs.n_actions}, noise {noise.model}, h* = {h_true}")

    c = timed("coherence(hs)", lambda: coherence(hs), args.repeats)
    k = timed("neighborliness(hs)", lambda: neighborliness(hs), args.repeats)
    given = timed("conditions(hs, noise, h*, coherence=, neighborliness=)",
                  lambda: conditions(hs, noise, h_true, coherence=c.result, neighborliness=k.result), args.repeats)
    naive = timed("conditions(hs, noise, h*) computing both", lambda: conditions(hs, noise, h_true), args.repeats)
    if given.result.to_text() != naive.result.to_text():
        raise SystemExit("the two reports differ")
    report = given.result
    applies = [s.name for s in report.statements if s.applies]
    print(f"  c* = {report.c_star:.6g}, neighborliness {report.neighborliness}; statements that apply: "
          f"{', '.join(applies) or 'none'} (the same report both ways)")
    print(f"  {c.line()}")
    print(f"  {k.line()}")
    met = "met" if given.median_cpu < TARGET else "NOT met"
    print(f"  {given.line(f'target {TARGET:g} s: {met} (CPU)')}")
    print(f"  {naive.line()}")
    print(f"  {ratio_line(given, naive)}")
    print(f"\n{load_line()}")


if __name__ == "__main__":
    main()
