"""Corollary 2: the rate of Algorithm 2 while ``min_i W(p_t, [x]_i) <= c*``.

The printed condition "for all t such that W(p_t, [x]_i) <= c* for some X_i" is an
event on the trajectory. It is read two ways and each is checked by exact DP over answer
sequences (Algorithm 2, update (6), Assumption 1, ``beta* < betahat < 1/m``, c* < 1):

* at t only: ``P[h_t != h*, min_i W(p_t) <= c*] <= const (1 - lambda)^t``;
* at every step before t (claim 12): ``P[h_t != h*, min_i W(p_tau) <= c* for all tau < t]``,

with ``const = |H|`` as printed or ``C_0`` (claim 5) and ``lambda = eps (1 - c*)/2``.
The supermartingale argument proves the every-step reading with ``C_0``.
"""

import math
from fractions import Fraction

from gbs_theory._rng import as_generator

from .exact import Instance, coherence_exact, error_probability, map_is_wrong, run_distribution, scores, \
    weighted_prediction
from .instances import noise_values, random_betas, random_prior, random_signs
from .result import CheckResult, verdict_of
from .search import Clock
from .theorem2 import bound_gaps, bounds_at, rate
from .witness import evaluator, make_witness

__all__ = ["check", "STATEMENT", "REPAIRED", "readings", "two_readings"]

STATEMENT = ("Corollary 2: if betahat > alpha in update (6), Algorithm 2 has P[h_t != h*] <= |H| (1 - lambda)^t, "
             "lambda = eps (1 - c*)/2, for all t such that W(p_t, [x]_i) <= c* for some X_i.")
REPAIRED = ("P[h_t != h* and min_i W(p_tau, [x]_i) <= c* for every tau < t] <= C_0 (1 - lambda)^t, C_0 = "
            "(1 - p_0(h*))/p_0(h*) (Assumption 1, beta* < betahat < 1/m).")
HORIZON = 20
READINGS = ("at t, |H|", "at t, C_0", "every step, |H|", "every step, C_0")


def _low(inst, c_star):
    return lambda p: min(weighted_prediction(scores(inst, p))) <= c_star + inst.tol


def readings(inst, c_star, T, clock=None):
    """``{reading: [P[event_t] for t]}`` for the two events, from one exact DP (floats or Fractions per ``inst``)."""
    low = _low(inst, c_star)
    wrong = lambda p: map_is_wrong(p, inst.true, inst.tol)  # noqa: E731
    return two_readings(inst, "alg2", c_star, None, T, wrong, low, clock)


def two_readings(inst, rule, c_star, c_hat, T, wrong, low, clock=None):
    """P[wrong(p_t) and low(p_t)] ("at t") and P[wrong(p_t) and low(p_tau) for all tau < t] ("every step")."""
    out = {"at t": [], "every step": []}
    for dist in run_distribution(inst, rule, T, c_star=c_star, c_hat=c_hat, track=low):
        out["at t"].append(error_probability(inst, dist, lambda p, s, ok: wrong(p) and low(p)))
        out["every step"].append(error_probability(inst, dist, lambda p, s, ok: wrong(p) and ok))
        if clock is not None and clock.expired():
            break
    return out


@evaluator("corollary2")
def _evaluate(data):
    """Exact probability of the reading's event at ``t`` against its bound."""
    inst = Instance.from_json(data)
    c_star = Fraction(data["c_star"])
    _, lam = rate(inst, c_star, "corollary2")
    event, const = data["reading"].split(", ")
    P = readings(inst, c_star, data["t"])[event][data["t"]]
    printed, proved = bounds_at(inst, lam, data["t"])
    return P, printed if const == "|H|" else proved, "<="


def _sample(rng, kind):
    signs = random_signs(rng, K=(2, 4), N=(1, 4), A=(2, 3), assumption1=True)
    lo, hi = coherence_exact(signs)[1]
    m, true = len(signs[0][0]), int(rng.integers(len(signs)))
    if lo != hi or hi >= 1 or hi < Fraction(2, m) - 1:  # W >= 2/m - 1 under Assumption 1: else the event is empty
        return None
    return Instance(signs, random_prior(rng, len(signs), kind, at=true), true,
                    *noise_values(*random_betas(rng, "strict", m), m)), lo


def check(rng=None, budget=15.0):
    """Exact DP of Algorithm 2 on random instances; both readings, both constants."""
    rng = as_generator(rng)
    clock = Clock(budget)
    worst = {r: math.inf for r in READINGS}
    found = {}
    tried = 0
    while tried < 2 or not clock.expired():
        sampled = _sample(rng, ("uniform", "random", "skewed", "tied")[tried % 4])
        if sampled is None:
            continue
        inst, c_star = sampled
        _, lam = rate(inst, c_star, "corollary2")
        f = inst.as_float()
        curves = readings(f, float(c_star), HORIZON, clock=clock)
        tried += 1
        for reading in READINGS:
            event, const = reading.split(", ")
            P = curves[event]
            gaps, bad = bound_gaps(f, float(lam), P, const == "C_0", 1e-9)
            worst[reading] = min(worst[reading], min(gaps))
            if bad is not None and (reading not in found or bad < found[reading][2]):
                found[reading] = (inst, c_star, bad)
    witnesses = {}
    for reading, (inst, c_star, t) in found.items():
        w = make_witness("corollary2", f"Algorithm 2: the event of the reading '{reading}' has probability above the "
                         f"bound at t = {t}", {**inst.to_json(), "c_star": str(c_star), "t": t, "reading": reading})
        if not w.holds:
            witnesses[reading] = w
    printed_ok = "at t, |H|" not in witnesses
    repaired_ok = "every step, C_0" not in witnesses
    rows = "; ".join(f"{r}: worst margin {worst[r]:.3g}{' (violated, witness)' if r in witnesses else ''}"
                     for r in READINGS)
    evidence = (f"{tried} random instances (Assumption 1, 2/m - 1 <= c* < 1 certified, so that the condition can hold, beta* < betahat < 1/m, priors uniform, "
                f"random, tied and with a tiny p_0(h*)), exact DP of Algorithm 2 up to t = {HORIZON}; per reading "
                f"(condition at t or at every step before t; constant |H| or C_0): {rows}.")
    return CheckResult(id="corollary2", title="Corollary 2", statement=STATEMENT, repaired=REPAIRED,
                       verdict=verdict_of(printed_ok, repaired_ok), instances=tried, worst_margin=worst["at t, |H|"],
                       repaired_margin=worst["every step, C_0"], evidence=evidence,
                       witnesses=tuple(witnesses.values()),
                       details={"worst_margins": worst, "violated_readings": sorted(witnesses)})
