"""The paper's coherence c* against Nowak's (2011), for two actions (claim 11).

For ``|A| = 2`` under Assumption 1, ``h(x, 0) = -h(x, 1)`` makes every hypothesis binary
and Nowak's coherence is ``c_N = min_mu max_h |sum_i h([x]_i, 1) mu_i|``. Since
``c_a = min_mu max_h sum_i h([x]_i, a) mu_i`` drops the absolute value, ``c_a <= c_N``
for both actions, so ``c* <= c_N``. Both are certified here in rationals
(:func:`~proofs_check.exact.game_value`) on random spaces, and compared with the
library's :func:`gbs_theory.coherence.coherence` and ``nowak_coherence``.
"""

from gbs_theory._rng import as_generator

from . import library
from .exact import coherence_exact, nowak_exact
from .instances import random_signs, to_space
from .result import CheckResult, verdict_of
from .search import Clock
from .witness import evaluator, make_witness

__all__ = ["check", "STATEMENT"]

STATEMENT = ("For |A| = 2 (Assumption 1), the paper's c* = max_a min_mu max_h sum_i h([x]_i, a) mu(X_i) is at most "
             "Nowak's coherence min_mu max_h |sum_i h([x]_i) mu(X_i)|, sometimes strictly, and can be negative.")


def _signs(data):
    return tuple(tuple(tuple(r) for r in h) for h in data["signs"])


@evaluator("coherence_vs_nowak")
def _evaluate(data):
    """Certified upper bound of c* against the certified lower bound of Nowak's coherence."""
    signs = _signs(data)
    return coherence_exact(signs)[1][1], nowak_exact(signs).lower, data["relation"]


@evaluator("coherence_sign")
def _evaluate_sign(data):
    """Certified upper bound of c* against 0."""
    return coherence_exact(_signs(data))[1][1], 0, "<"


def check(rng=None, budget=4.0, atol=1e-7):
    """Certify c* and c_N on random two-action spaces; count c* > c_N (none expected) and strict cases."""
    rng = as_generator(rng)
    coherence = library.module("coherence")
    clock = Clock(budget)
    tried = undecided = above = strict = negative = 0
    worst, lib_dev = float("inf"), 0.0
    strict_w = negative_w = above_w = None
    first = _chain_signs()  # a known small instance first, then random ones
    while tried < 10 or not clock.expired():
        signs, first = (first, None) if first is not None else \
            (random_signs(rng, K=(2, 6), N=(1, 5), A=(2, 2), assumption1=True), None)
        (lo, hi), nowak = coherence_exact(signs)[1], nowak_exact(signs)
        if lo != hi or not nowak.exact:
            undecided += 1
            continue
        tried += 1
        data = {"signs": [[list(r) for r in h] for h in signs]}
        worst = min(worst, float(nowak.lower - hi))
        size = len(signs) * len(signs[0])
        if hi > nowak.lower:
            above += 1
            above_w = above_w or make_witness("coherence_vs_nowak", "c* exceeds Nowak's coherence",
                                              {**data, "relation": "<="})
        if hi < nowak.lower:
            strict += 1
            if strict_w is None or size < _size(strict_w):
                strict_w = make_witness("coherence_vs_nowak", "c* is strictly below Nowak's coherence",
                                        {**data, "relation": "<"})
        if hi < 0:
            negative += 1
            if negative_w is None or size < _size(negative_w):
                negative_w = make_witness("coherence_sign", "With two actions c* is negative", data)
        if coherence is not None:
            hs = to_space(signs)
            lib_dev = max(lib_dev, abs(coherence.coherence(hs).c_star - float(hi)),
                          abs(coherence.nowak_coherence(hs).value - float(nowak.lower)))
    lib_note = (f"The library's coherence and nowak_coherence agree with the certified values within {lib_dev:.2g}."
                if coherence is not None else library.missing_note("coherence"))
    evidence = (f"The 3-state chain world and {tried - 1} random two-action spaces with Assumption 1 (|H| = 2..6, N = 1..5; {undecided} with a "
                f"certificate that was not tight skipped), both values certified exactly: c* > c_N in {above}, "
                f"c* < c_N strictly in {strict}, c* < 0 in {negative}; smallest c_N - c* = {worst:.3g}. " + lib_note)
    witnesses = tuple(w for w in (above_w, strict_w, negative_w) if w is not None)
    ok = above == 0 and (coherence is None or lib_dev <= atol)
    return CheckResult(id="coherence_vs_nowak", title="c* against Nowak's coherence", statement=STATEMENT,
                       repaired=None, verdict=verdict_of(ok), instances=tried, worst_margin=worst,
                       repaired_margin=None, evidence=evidence, witnesses=witnesses,
                       details={"above": above, "strict": strict, "negative": negative, "library_max_deviation":
                                lib_dev, "library_checked": coherence is not None})


def _chain_signs():
    """The chain world with 3 states (two thresholds, three cells): c* = -1, Nowak's coherence 0."""
    from gbs_theory.domains.chain import chain_world

    return tuple(tuple(tuple(int(v) for v in r) for r in h) for h in chain_world(3, true_boundary=1).hypotheses.signs)


def _size(w):
    return len(w.instance["signs"]) * len(w.instance["signs"][0])

