"""Corollary 1: ``P[h_t = h*] > 1 - delta`` once ``t >= lambda^-1 log(|H|/delta)``.

It follows from Theorem 2's bound, so it is evaluated on the same exact error curves
(the ``theorem2`` search): at ``t = ceil(log(|H|/delta)/lambda)`` for ``delta`` in
{1/2, 1/4, 1/10}, as printed, and at ``t = ceil(log(C_0/delta)/lambda)`` (the form the
proof gives, claim 5). A derived check: it runs nothing itself.

Unit: one (curve, delta, form) case whose sample size falls within the computed curve.
At least :data:`MIN_INSTANCES` cases are needed for a verdict, and a ``theorem2`` result
that is not settled leaves this one not settled too.
"""

from .result import NOT_SETTLED, conclude, shortfall

__all__ = ["derive", "STATEMENT", "REPAIRED", "MIN_INSTANCES"]

#: Corollary 1 as printed (docs/theory/statements.md).
STATEMENT = ("Corollary 1: under the conditions of Theorem 2, for any delta > 0, P[h_t = h*] > 1 - delta as long as "
             "t >= (1/lambda) log(|H|/delta).")
#: Corollary 1 as repaired: the constant ``C_0`` for ``|H|`` and the pair test ``W > c*``.
REPAIRED = ("P[h_t = h*] > 1 - delta as long as t >= (1/lambda) log(C_0/delta), C_0 = (1 - p_0(h*))/p_0(h*), for "
            "Algorithm 1 with the pair test W > c*.")
MIN_INSTANCES = 100
"""Sample-size cases below which the verdict is not settled."""


def derive(results):
    """Corollary 1's verdict from the Theorem 2 check's curves (``results["theorem2"]``)."""
    t2 = results["theorem2"]
    keyed = dict(zip(t2.details["witness_keys"], t2.witnesses))
    mine = {k: w for k, w in keyed.items() if k.startswith("corollary1|")}
    printed_ok = not any(k.startswith("corollary1|alg1_printed|printed") for k in mine)
    repaired_ok = not any(k.startswith("corollary1|alg1_repaired|proved") for k in mine)
    table = t2.details["corollary1"]
    cases = sum(v["tried"] for v in table.values())
    rows = "; ".join(f"{k}: {v['float_violations']}/{v['tried']} (worst delta - P = {v['worst_margin']:.3g})"
                     for k, v in table.items())
    evidence = (f"On the exact error curves of the Theorem 2 check ({t2.instances} instances), at the sample sizes of "
                f"Corollary 1 (violations/cases): {rows or 'no case'}. Witnesses: {', '.join(mine) or 'none'}.")
    reason = shortfall(cases, MIN_INSTANCES, cut_by_clock=t2.cut_by_clock,
                       unsettled=("theorem2",) if t2.verdict == NOT_SETTLED else ())
    printed = [v["worst_margin"] for k, v in table.items() if k.startswith("alg1_printed|printed")]
    proved = [v["worst_margin"] for k, v in table.items() if k.startswith("alg1_repaired|proved")]
    return conclude(id="corollary1", title="Corollary 1", statement=STATEMENT, repaired=REPAIRED,
                    printed_ok=printed_ok, repaired_ok=repaired_ok, reason=reason, instances=cases,
                    worst_margin=min(printed, default=None), repaired_margin=min(proved, default=None),
                    evidence=evidence, witnesses=tuple(mine.values()), details={"sample_sizes": table},
                    search_kind="derived", min_instances=MIN_INSTANCES, cut_by_clock=t2.cut_by_clock)
