"""Search for counterexamples within a time budget, then shrink them with hypothesis.

A check supplies ``sample(rng)`` (a random instance) and ``margin(instance)`` (a float:
negative when the statement fails on it, computed fast in floats). :func:`search` keeps
the worst instance and the count. :func:`shrink` asks :func:`hypothesis.find` for a
minimal instance whose *exact* margin is negative; the exact predicate is the one that
decides, so a float rounding can never produce a witness.
"""

import random
import time
from dataclasses import dataclass

from hypothesis import HealthCheck, Phase, find, settings
from hypothesis.errors import NoSuchExample, Unsatisfiable

__all__ = ["SearchOutcome", "search", "shrink", "Clock"]


class Clock:
    """A deadline ``seconds`` from now."""

    def __init__(self, seconds):
        self.end = time.monotonic() + seconds

    def left(self):
        return self.end - time.monotonic()

    def expired(self):
        return self.left() <= 0


@dataclass(frozen=True)
class SearchOutcome:
    """What a random search found.

    Attributes
    ----------
    tried : int
        Instances evaluated.
    worst_margin : float
        Smallest margin seen (``inf`` if none was evaluated).
    worst : object
        The instance with the smallest margin.
    candidates : int
        Instances whose float margin is below ``-tol``.
    confirmed : int
        Candidates that the exact ``confirm`` predicate confirmed (at most ``max_confirm``
        are checked; without ``confirm`` every candidate counts).
    counterexample : object or None
        The first confirmed counterexample.
    """

    tried: int
    worst_margin: float
    worst: object
    candidates: int
    confirmed: int
    counterexample: object
    max_confirm: int = 20

    @property
    def violated(self):
        return self.confirmed > 0

    def summary(self):
        """One phrase: candidates, exact confirmations, worst float margin."""
        checked = min(self.candidates, self.max_confirm)
        return (f"{self.candidates}/{self.tried} float candidates, {self.confirmed} of the first {checked} confirmed "
                f"exactly in rationals, worst margin {self.worst_margin:.3g}")


def search(sample, margin, seconds, rng, *, confirm=None, tol=1e-9, max_confirm=20, min_tries=1):
    """Evaluate random instances until ``seconds`` run out (at least ``min_tries``).

    ``margin(inst)`` is a fast float margin; ``confirm(inst) -> bool`` decides exactly
    whether a candidate (float margin below ``-tol``) is a counterexample.
    """
    clock = Clock(seconds)
    tried, candidates, confirmed, worst_margin, worst, first = 0, 0, 0, float("inf"), None, None
    while tried < min_tries or not clock.expired():
        inst = sample(rng)
        m = margin(inst)
        if m is None:
            continue
        tried += 1
        if m < worst_margin:
            worst_margin, worst = m, inst
        if m < -tol:
            candidates += 1
            if confirm is None or (candidates <= max_confirm and confirm(inst)):
                confirmed += 1
                first = inst if first is None else first
    return SearchOutcome(tried, worst_margin, worst, candidates, confirmed, first, max_confirm)


def shrink(strategy, is_counterexample, seed, *, max_examples=300):
    """A minimal example of ``strategy`` satisfying ``is_counterexample``, or None if none is found.

    ``is_counterexample`` must decide exactly (rational arithmetic).
    """
    config = settings(max_examples=max_examples, database=None, deadline=None, derandomize=False,
                      phases=(Phase.generate, Phase.shrink), suppress_health_check=list(HealthCheck))
    try:
        return find(strategy, is_counterexample, settings=config, random=random.Random(seed))
    except (NoSuchExample, Unsatisfiable):
        return None
