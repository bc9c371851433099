"""Theorem 1 (consistency of Algorithm 1), and the two points of claim 4 about its proof.

``P[h_t != h*]`` of Algorithm 1 (pair test as printed) is computed by exact DP over
answer sequences on random tiny spaces with Assumption 1, in three noise regions of
condition (7): ``betahat > 1/m`` (allowed by (7)), ``betahat = 1/m`` (allowed by (7);
then ``gammahat = betahat`` and the update does nothing), and ``beta* <= betahat < 1/m``.

Two witnesses are rigorous for every t, not only up to the horizon: with ``betahat =
1/m`` the posterior never moves, so ``P[h_t != h*] = P[h_0 != h*]`` for all t; with one
cell, two hypotheses and ``betahat > 1/m``, the log posterior odds of the wrong
hypothesis are a random walk with drift ``(gamma* - beta*) log(betahat/gammahat) > 0``,
so ``P[h_t != h*] -> 1``.

Claim 4 is measured here too: with an exact noise model (``betahat = beta*``),
``E[C_{t+1} | F_t, x] = C_t`` exactly (a martingale, epsilon = 0); and the proof's last
step needs ``sup E[C_t / C_{t-1} | F_{t-1}] < 1`` uniformly, whereas along beliefs
approaching a vertex the one-step ratio of Algorithm 1 tends to 1 even with epsilon > 0.
"""

import math
from fractions import Fraction

from gbs_theory._rng import as_generator

from .exact import Instance, epsilon_closed_form, expected_next, neighborliness, odds, one_step_ratio, query_options
from .instances import noise_values, random_betas, random_instance, random_signs
from .result import CheckResult, verdict_of
from .search import Clock
from .theorem2 import error_curve
from .witness import evaluator, make_witness

__all__ = ["check", "STATEMENT", "REPAIRED", "frozen_witness", "drift"]

STATEMENT = ("Theorem 1: if betahat and gammahat satisfy (7) in update (6), Algorithm 1 is consistent: "
             "lim_t P[h_t != h*] = 0.")
REPAIRED = ("Theorem 1 with beta* <= betahat < 1/m (strict, so that the update is informative), under Assumption 1 "
            "(evidence up to a finite horizon: the exact error decreases on every instance).")
HORIZON = 20


def drift(inst):
    """``(gamma* - beta*) log(betahat / gammahat)``: the drift of the wrong hypothesis's log odds per query (m = 2)."""
    return (float(inst.gamma_star) - float(inst.beta_star)) * math.log(float(inst.beta_hat) / float(inst.gamma_hat))


@evaluator("error_at_t")
def _evaluate_error(data):
    """Exact ``P[h_t != h*]`` of Algorithm 1 at ``t`` against its value at ``t0``; the theorem says it tends to 0."""
    inst = Instance.from_json(data)
    P = error_curve(inst, "alg1_printed", None, data["t"])
    return P[data["t"]], P[data["t0"]], data["relation"]


def frozen_witness():
    """``betahat = 1/m``: the exact error at t equals the error at 0 (the posterior never moves)."""
    inst = Instance((((1, -1),), ((-1, 1),)), (Fraction(1, 3), Fraction(2, 3)), 0, Fraction(9, 10), Fraction(1, 10),
                    Fraction(1, 2), Fraction(1, 2))
    data = {**inst.to_json(), "t": 6, "t0": 0, "relation": "<"}
    return make_witness("error_at_t", "With betahat = 1/m (allowed by (7)) gammahat = betahat, the update leaves the "
                        "prior unchanged, and P[h_t != h*] = P[h_0 != h*] > 0 for every t", data)


def above_witness():
    """``betahat > 1/m`` on one cell and two hypotheses: the error rises toward 1."""
    inst = Instance((((1, -1),), ((-1, 1),)), (Fraction(1, 2), Fraction(1, 2)), 0, Fraction(9, 10), Fraction(1, 10),
                    Fraction(3, 10), Fraction(7, 10))
    data = {**inst.to_json(), "t": 15, "t0": 1, "relation": "<"}
    return make_witness("error_at_t", f"betahat = 7/10 > 1/2 (allowed by (7)): the exact error rises from t = 1 to "
                        f"t = 15, and the wrong hypothesis's log odds drift upward by {drift(inst):.3g} per query, so "
                        "P[h_t != h*] -> 1", data)


def _trend(P, floor=1e-9):
    """``"down"`` (last value below the peak, or ~0), ``"flat"`` (never moved from a positive value) or ``"rising"``.

    A flat positive curve is a learner that never learns; a rising one is undecided at a
    finite horizon (an error that starts near 0 rises before it falls).
    """
    if P[-1] < max(P) - floor or P[-1] < floor:
        return "down"
    return "flat" if max(P) - min(P) < floor else "rising"


def _consistency_search(rng, seconds):
    """Random instances of the informative region, classified by the trend of their exact error."""
    clock = Clock(seconds)
    trends = {"down": 0, "flat": 0, "rising": 0}
    worst = None
    while sum(trends.values()) < 2 or not clock.expired():
        tried = sum(trends.values())
        inst = random_instance(rng, region=("informative", "exact")[tried % 2], K=(2, 3), N=(1, 3), A=(2, 3))
        P = error_curve(inst.as_float(), "alg1_printed", None, HORIZON, clock=clock)
        if len(P) <= HORIZON:
            break
        if _trend(P) != "down":  # slow instances get a second, three times longer look
            P = error_curve(inst.as_float(), "alg1_printed", None, 3 * HORIZON, clock=clock)
        trends[_trend(P)] += 1
        if worst is None or P[-1] > worst[1]:
            worst = (inst, P[-1])
    return trends, worst


def _martingale(rng, n):
    """Exact noise: ``max |E[C_{t+1} | F_t, x] - C_t|`` over n random instances and all cells (0 if a martingale)."""
    dev = Fraction(0)
    for _ in range(n):
        inst = random_instance(rng, region="exact", K=(2, 5), N=(1, 4), A=(2, 4))
        c = odds(inst.prior, inst.true)
        dev = max([dev] + [abs(expected_next(inst, inst.prior, i) - c) for i in range(inst.N)])
    return dev


def _relative_gap(inst, p):
    """``(1 - max_option E[C_1 | F_0]/C_0) / epsilon``: the proof needs it bounded below, uniformly."""
    ratio = max(one_step_ratio(inst, p, o) for o in query_options(inst, p, "alg1_printed"))
    return (1 - ratio) / epsilon_closed_form(inst.beta_star, inst.beta_hat, inst.gamma_hat)


@evaluator("ratio_near_vertex")
def _evaluate_ratio(data):
    """``(1 - E[C_1 | F_0]/C_0) / epsilon`` at the belief, against ``s`` (the mass off the vertex)."""
    inst = Instance.from_json(data)
    return _relative_gap(inst, inst.prior), Fraction(data["s"]), "<="


def _uniform_gap(rng, seconds):
    """Beliefs ``(1 - s) e_w + s u`` near a wrong vertex: the smallest ``(1 - ratio)/epsilon`` found."""
    clock = Clock(seconds)
    best, tried = None, 0
    while tried < 5 or not clock.expired():
        signs = random_signs(rng, K=(3, 4), N=(2, 4), A=(2, 3), assumption1=True)
        if neighborliness(signs) < 2:
            continue
        m = len(signs[0][0])
        inst = Instance(signs, (), int(rng.integers(len(signs))), *noise_values(*random_betas(rng, "strict", m), m))
        tried += 1
        w = (inst.true + 1 + int(rng.integers(len(signs) - 1))) % len(signs)
        s = Fraction(1, 10**4)
        u = [Fraction(int(v)) for v in rng.integers(1, 5, size=len(signs))]
        p = tuple((1 - s) * (k == w) + s * u[k] / sum(u) for k in range(len(signs)))
        b = inst.with_prior(p)
        gap = _relative_gap(b, p)
        if best is None or gap < best[0]:
            best = (gap, b, s)
    gap, b, s = best
    w = make_witness("ratio_near_vertex", "Near a wrong vertex (mass s elsewhere), Algorithm 1's one-step ratio "
                     "E[C_1 | F_0]/C_0 is within s epsilon of 1: no uniform bound below 1 (Theorem 1's last step)",
                     {**b.to_json(), "s": str(s)})
    return tried, gap, w


def check(rng=None, budget=20.0):
    """Exact error curves in the three regions of (7); claim 4's martingale and uniform-bound measurements."""
    rng = as_generator(rng)
    witnesses = [frozen_witness(), above_witness()]
    trends, worst = _consistency_search(rng, 0.6 * budget)
    tried = sum(trends.values())
    mart = _martingale(rng, 200)
    gap_tried, gap, gap_witness = _uniform_gap(rng, 0.2 * budget)
    printed_ok = all(w.holds for w in witnesses)
    repaired_ok = trends["flat"] == 0
    evidence = (
        f"Exact DP over answer sequences, Algorithm 1 as printed. Within (7): betahat = 1/m freezes the posterior "
        f"(witness: P[h_t != h*] = {witnesses[0].lhs} at every t), and betahat > 1/m makes the error rise "
        f"(witness: from {float(Fraction(witnesses[1].rhs)):.4f} at t = 1 to {float(Fraction(witnesses[1].lhs)):.4f} "
        f"at t = 15, tending to 1). With beta* <= betahat < 1/m (half of them exact, betahat = beta*): "
        f"of {tried} instances, the exact error was below its peak by t = {HORIZON} (or {3 * HORIZON} for slow ones) "
        f"on {trends['down']}, flat (a learner that never learns) on {trends['flat']}, and still rising from near 0 "
        f"at t = {3 * HORIZON} (slow noise, undecided) on {trends['rising']}; largest final error {worst[1]:.3g}. Claim 4: with betahat = beta*, max |E[C_(t+1) | F_t, x] - C_t| = {mart} over 200 random "
        f"instances and all cells (exact: a martingale, epsilon = lambda = 0); at a belief with mass 1e-4 off a wrong "
        f"vertex, 1 - E[C_1 | F_0]/C_0 = {float(gap):.3g} epsilon ({gap_tried} spaces that are not 1-neighborly, "
        f"epsilon > 0), so the one-step ratio has no uniform bound below 1 and the proof's last step is a gap.")
    return CheckResult(id="theorem1", title="Theorem 1", statement=STATEMENT, repaired=REPAIRED,
                       verdict=verdict_of(printed_ok, repaired_ok), instances=tried + 2,
                       worst_margin=-float(Fraction(witnesses[1].lhs)), repaired_margin=-float(worst[1]),
                       evidence=evidence, witnesses=tuple(witnesses) + (gap_witness,),
                       details={"informative_tried": tried, "trends": trends, "worst_final_error": worst[1],
                                "martingale_max_deviation": str(mart), "uniform_gap": float(gap),
                                "uniform_gap_spaces": gap_tried})
