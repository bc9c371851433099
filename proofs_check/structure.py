"""Structural facts of claim 9: when c* = 1, and how large a 1-neighborly space with c* < 1 can be.

(a) ``c_a = 1`` exactly when some hypothesis has ``a`` optimal in every cell: then every
``mu`` gives that row the value 1; otherwise every row has a -1 somewhere and the uniform
``mu`` gives at most ``1 - 2/N``. Checked against the certified LP value on random
spaces, and against the library's coherence. With c* = 1, lambda = 0.

(b) A 1-neighborly space with c* < 1 has ``|H| <= N - 1``: a spanning tree of the
1-neighbour graph has N - 1 edges, each changed by at most one hypothesis, and by (a)
no hypothesis is constant, so each changes on some tree edge. Checked exhaustively over
every set of hypotheses on 3 cells with 2 or 3 actions and on 4 cells with 2 actions
(sizes N and N + 1, after merging identical cells), and on random spaces against the
library's ``is_k_neighborly``.
"""

import warnings
from itertools import combinations, product

from gbs_theory._rng import as_generator
from gbs_theory.errors import AssumptionWarning

from . import library
from .exact import coherence_exact, neighborliness
from .instances import random_signs, to_space
from .result import CheckResult, verdict_of
from .search import Clock
from .witness import evaluator, make_witness

__all__ = ["check", "has_constant_action", "STATEMENT"]

STATEMENT = ("c* = 1 exactly when some hypothesis has one action optimal in every cell (then lambda = 0); and a "
             "1-neighborly (X, H) with c* < 1 has |H| <= N - 1, so Theorem 2 cannot apply to |X| = 10, |H| = 500.")


def has_constant_action(signs):
    """Whether some hypothesis has some action optimal in every cell."""
    return any(all(row[a] > 0 for row in h) for h in signs for a in range(len(signs[0][0])))


@evaluator("coherence_one")
def _evaluate_one(data):
    """Certified c* bounds against 1, with the relation the constant-action rule predicts."""
    signs = tuple(tuple(tuple(r) for r in h) for h in data["signs"])
    lo, hi = coherence_exact(signs)[1]
    return (lo, 1, "==") if has_constant_action(signs) else (hi, 1, "<")


def _exhaustive(N, m, seconds):
    """Every set of N - 1, N or N + 1 Assumption-1 hypotheses on N cells (merged cells give fewer).

    Returns ``(examined, meeting, counterexamples, complete)``: the sets examined, how many of
    each size (after merging) are 1-neighborly with c* < 1, how many of those have
    ``|H| > N' - 1`` (N' the cells after merging), and whether the budget sufficed.
    """
    clock = Clock(seconds)
    rows = [tuple(tuple(int(a == b) * 2 - 1 for b in range(m)) for a in choice) for choice in product(range(m), repeat=N)]
    examined, meeting, counter = 0, {}, 0
    for size in (N - 1, N, N + 1):
        for subset in combinations(rows, size):
            if clock.expired():
                return examined, meeting, counter, False
            examined += 1
            if has_constant_action(subset):
                continue
            if neighborliness(subset) != 1:  # merging identical cells (distance 0) keeps connectivity
                continue
            cells = len({tuple(h[i] for h in subset) for i in range(N)})
            key = f"|H| = {size}, N = {cells}"
            meeting[key] = meeting.get(key, 0) + 1
            counter += size > cells - 1
    return examined, meeting, counter, True


def check(rng=None, budget=10.0, atol=1e-7):
    """Random spaces for (a); exhaustive tiny spaces and random ones for (b)."""
    rng = as_generator(rng)
    coherence, neighborhood = library.module("coherence"), library.module("neighborhood")
    clock = Clock(0.4 * budget)
    tried = mismatch = lib_mismatch = 0
    one_w = below_w = None
    while tried < 10 or not clock.expired():
        signs = random_signs(rng, K=(2, 4), N=(1, 4), A=(2, 3), assumption1=bool(rng.integers(2)))
        tried += 1
        constant = has_constant_action(signs)
        lo, hi = coherence_exact(signs)[1]
        mismatch += (lo != 1) if constant else (hi >= 1)
        data = {"signs": [[list(r) for r in h] for h in signs]}
        if constant and one_w is None:
            one_w = make_witness("coherence_one", "A hypothesis with one action optimal in every cell: c* = 1", data)
        if not constant and below_w is None:
            below_w = make_witness("coherence_one", "No hypothesis has an action optimal everywhere: c* < 1", data)
        hs = to_space(signs)
        if coherence is not None:
            lib_mismatch += (abs(coherence.coherence(hs).c_star - 1) <= atol) != constant
        if neighborhood is not None:
            lib_mismatch += neighborhood.is_k_neighborly(hs, 1) != (neighborliness(signs) <= 1)
    lam_zero = None
    bounds = library.module("bounds")
    if bounds is not None:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", AssumptionWarning)  # lambda = 0 is what is being checked
            lam_zero = bounds.rate_lambda(0.375, 1.0) == 0
    exhaustive = {f"N = {N}, m = {m}": _exhaustive(N, m, 0.15 * budget) for N, m in ((3, 2), (4, 2), (3, 3), (5, 2))}

    counters = sum(v[2] for v in exhaustive.values())
    ok = mismatch == 0 and counters == 0 and lib_mismatch == 0 and lam_zero is not False
    rows = "; ".join(f"{k}: {v[0]} sets examined{'' if v[3] else ' (budget ran out first)'}, 1-neighborly with "
                     f"c* < 1: {v[1] or 'none'}, of which {v[2]} have |H| > N - 1" for k, v in exhaustive.items())
    lib = (f"Library: coherence and is_k_neighborly disagreed {lib_mismatch} times; rate_lambda(eps, c* = 1) = 0: "
           f"{lam_zero}." if coherence is not None and neighborhood is not None and bounds is not None
           else "Some library modules are missing: " + ", ".join(n for n, m in (("coherence", coherence),
                                                                          ("neighborhood", neighborhood),
                                                                          ("bounds", bounds)) if m is None) + ".")
    evidence = (f"(a) {tried} random spaces (with and without Assumption 1), c* certified: the rule 'c* = 1 iff a "
                f"hypothesis has one action optimal in every cell' failed {mismatch} times. (b) Exhaustively, every set "
                f"of N - 1, N or N + 1 hypotheses with Assumption 1 on N cells: {rows}. Since N <= |X|, a "
                f"space with |X| = 10 and |H| = 500 cannot be 1-neighborly with c* < 1. " + lib)
    witnesses = tuple(w for w in (one_w, below_w) if w is not None)
    return CheckResult(id="structure", title="Structure of (X, H) (claim 9)", statement=STATEMENT, repaired=None,
                       verdict=verdict_of(ok), instances=tried + sum(v[0] for v in exhaustive.values()),
                       worst_margin=-float(mismatch + counters), repaired_margin=None, evidence=evidence,
                       witnesses=witnesses,
                       details={"constant_rule_failures": mismatch, "exhaustive": {k: {"examined": v[0], "meeting": v[1],
                                                                 "counterexamples": v[2], "complete": v[3]}
                                                             for k, v in exhaustive.items()},
                                "library_mismatches": lib_mismatch, "lambda_zero_at_c_star_1": lam_zero})
