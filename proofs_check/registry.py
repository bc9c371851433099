"""Every check by id, its share of the time budget, and the order of the report.

*Search* checks compute (they take ``rng`` and ``budget``); *derived* checks read the
results of the search checks they depend on. Running any set of ids runs exactly the
searches they need, each once, with the budget split by :data:`WEIGHTS` and an
independent random stream per search id (so a check's numbers do not depend on which
other checks run).
"""

import time
import traceback
from dataclasses import replace
from functools import partial

import numpy as np

from . import (claims, coherence_vs_nowak, corollary1, corollary2, corollary3, eq9, eq11, lemma1, lemma2, situations,
               structure, theorem1, theorem2, theorem3)

__all__ = ["SEARCHES", "DERIVED", "IDS", "WEIGHTS", "DEFAULT_BUDGET", "needed", "run_checks"]

SEARCHES = {"lemma1": lemma1.check, "lemma2": lemma2.check, "theorem1": theorem1.check, "theorem2": theorem2.check,
            "corollary2": corollary2.check, "corollary3": corollary3.check, "theorem3": theorem3.check,
            "eq9": eq9.check, "eq11": eq11.check, "coherence_vs_nowak": coherence_vs_nowak.check,
            "structure": structure.check, "claim7": situations.check}
WEIGHTS = {"lemma1": 12, "lemma2": 15, "theorem1": 20, "theorem2": 60, "corollary2": 20, "corollary3": 20,
           "theorem3": 12, "eq9": 5, "eq11": 1, "coherence_vs_nowak": 8, "structure": 12, "claim7": 8}
DERIVED = {"corollary1": (("theorem2",), corollary1.derive),
           **{cid: (deps, partial(claims.derive, cid)) for cid, deps in claims.DEPENDS.items()}}
IDS = ("lemma1", "lemma2", "theorem1", "theorem2", "corollary1", "corollary2", "corollary3", "theorem3", "eq9", "eq11",
       "coherence_vs_nowak", "structure") + tuple(f"claim{i}" for i in range(1, 13))
DEFAULT_BUDGET = 200.0


def needed(ids):
    """The search checks that ``ids`` need, in :data:`SEARCHES` order."""
    want = set()
    for cid in ids:
        want.update(DERIVED[cid][0] if cid in DERIVED else (cid,))
    return [s for s in SEARCHES if s in want]


def _rng(seed, sid):
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(list(SEARCHES).index(sid),)))


def run_checks(ids=IDS, budget=DEFAULT_BUDGET, seed=0, on_result=None):
    """Run ``ids`` within ``budget`` seconds (split by weight among the searches they need).

    Returns
    -------
    results : dict
        ``{id: CheckResult}`` for every id that ran, in the order of ``ids``.
    errors : dict
        ``{id: traceback text}`` for checks that could not run (and derived checks whose
        dependencies could not).
    """
    searches = needed(ids)
    total = sum(WEIGHTS[s] for s in searches)
    done, errors = {}, {}
    for sid in searches:
        start = time.monotonic()
        try:
            res = SEARCHES[sid](rng=_rng(seed, sid), budget=budget * WEIGHTS[sid] / total)
            done[sid] = replace(res, seconds=time.monotonic() - start)
        except Exception:  # a check that crashes is reported, and the others still run
            errors[sid] = traceback.format_exc()
    results = {}
    for cid in ids:
        if cid in DERIVED:
            deps, derive = DERIVED[cid]
            missing = [d for d in deps if d not in done]
            if missing:
                errors[cid] = f"depends on {', '.join(missing)}, which could not run"
                continue
            try:
                results[cid] = derive(done)
            except Exception:
                errors[cid] = traceback.format_exc()
                continue
        elif cid in done:
            results[cid] = done[cid]
        else:
            continue
        if on_result is not None:
            on_result(results[cid])
    return results, errors
