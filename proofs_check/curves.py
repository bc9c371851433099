"""Exact error curves of the algorithms, and the bounds of Theorem 2 and Corollaries 1-3 they are set against.

The checks of Theorems 1-2 and Corollaries 2-3 all compute ``P[event at t]`` by exact
dynamic programming over answer sequences (:func:`~proofs_check.exact.run_distribution`)
and compare it with ``|H| (1 - lambda)^t`` (as printed) or ``C_0 (1 - lambda)^t`` (the
constant the proof gives, claim 5). The rate, the bounds, the curves and the
search-and-record loop over the corollaries' readings live here, once.
"""

import math
from fractions import Fraction

from .exact import epsilon_closed_form, error_probability, run_distribution

__all__ = ["MAX_HORIZON", "rate", "bounds_at", "bound_gaps", "horizon", "error_curve", "two_readings",
           "search_readings"]

#: The cap of :func:`horizon`, the number of steps of an exact error curve.
MAX_HORIZON = 40


def rate(inst, c_star, statement="theorem2"):
    """``(eps, lambda)`` exactly: Theorem 2's ``eps min((1 - c*)/2, 1/4)`` or Corollaries 2-3's ``eps (1 - c*)/2``."""
    eps = epsilon_closed_form(inst.beta_star, inst.beta_hat, inst.gamma_hat)
    half_gap = (1 - c_star) / 2
    return eps, eps * (min(half_gap, Fraction(1, 4)) if statement == "theorem2" else half_gap)


def bounds_at(inst, lam, t):
    """``(|H| (1 - lambda)^t, C_0 (1 - lambda)^t)``.

    Examples
    --------
    >>> from fractions import Fraction as F
    >>> from proofs_check.exact import Instance
    >>> L, R = (1, -1), (-1, 1)
    >>> inst = Instance(signs=((R, L, L), (R, R, L)), prior=(F(1, 4), F(3, 4)), true=0,
    ...                 gamma_star=F(9, 10), beta_star=F(1, 10), gamma_hat=F(4, 5), beta_hat=F(1, 5))
    >>> bounds_at(inst, F(1, 2), 1)  # (|H| / 2, C_0 / 2) with C_0 = 3
    (Fraction(1, 1), Fraction(3, 2))
    """
    decay = (1 - lam) ** t
    p0 = inst.prior[inst.true]
    return inst.K * decay, (1 - p0) / p0 * decay


def bound_gaps(inst, lam, P, proved, tol):
    """``bound(t) - P[t]`` for t = 0, ..., len(P) - 1 (the C_0 form when ``proved``), and the
    first ``t`` where it is below ``-tol`` (``None`` when the bound holds throughout).

    Examples
    --------
    >>> from fractions import Fraction as F
    >>> from proofs_check.exact import Instance
    >>> L, R = (1, -1), (-1, 1)
    >>> inst = Instance(signs=((R, L, L), (R, R, L)), prior=(F(1, 2), F(1, 2)), true=0,
    ...                 gamma_star=F(9, 10), beta_star=F(1, 10), gamma_hat=F(4, 5), beta_hat=F(1, 5))
    >>> bound_gaps(inst, F(1, 2), [F(1, 2), F(1, 4)], True, 0)  # bound C_0 (1/2)^t with C_0 = 1
    ([Fraction(1, 2), Fraction(1, 4)], None)
    """
    gaps = [bounds_at(inst, lam, t)[proved] - P[t] for t in range(len(P))]
    return gaps, next((t for t, g in enumerate(gaps) if g < -tol), None)


def horizon(inst, lam):
    """Steps needed for the larger bound to fall below 1/4 (capped at :data:`MAX_HORIZON`)."""
    p0 = float(inst.prior[inst.true])
    big = max(inst.K, (1 - p0) / p0)
    return min(MAX_HORIZON, math.ceil(math.log(4 * big) / -math.log1p(-float(lam))) + 1)


def error_curve(inst, rule, c_star, T, *, c_hat=None, event=None, track=None):
    """``[P[event at t] for t = 0..T]`` (default event: ``h_t != h*``), exact DP."""
    return [error_probability(inst, dist, event)
            for dist in run_distribution(inst, rule, T, c_star=c_star, c_hat=c_hat, track=track)]


def two_readings(inst, rule, c_star, c_hat, T, wrong, low):
    """P[wrong(p_t) and low(p_t)] ("at t") and P[wrong(p_t) and low(p_tau) for all tau < t] ("every step")."""
    out = {"at t": [], "every step": []}
    for dist in run_distribution(inst, rule, T, c_star=c_star, c_hat=c_hat, track=low):
        out["at t"].append(error_probability(inst, dist, lambda p, s, ok: wrong(p) and low(p)))
        out["every step"].append(error_probability(inst, dist, lambda p, s, ok: wrong(p) and ok))
    return out


def search_readings(cases, readings, curves, witness_of, *, tol=1e-9):
    """Worst margin of every reading of a corollary over ``cases``, and a witness of each violated one.

    Parameters
    ----------
    cases : iterable of (Instance, lambda, key)
        Exact instances, their exact rate, and whatever else ``curves`` needs (``key``).
    readings : tuple of str
        ``"<event>, <constant>"``: an event of ``curves`` (``"at t"``, ``"every step"``) and
        ``"|H|"`` or ``"C_0"``.
    curves : callable
        ``curves(float_instance, key, lam) -> {event: [P[event at t] for t]}``.
    witness_of : callable
        ``witness_of(reading, inst, key, t) -> Witness``, exact, for the earliest violation.

    Returns
    -------
    tried : int
    worst : dict
        ``{reading: smallest bound - P}`` (``inf`` when no case was evaluated).
    witnesses : dict
        ``{reading: Witness}`` for the readings whose earliest float violation is confirmed exactly.
    """
    worst, found, tried = {r: math.inf for r in readings}, {}, 0
    for inst, lam, key in cases:
        tried += 1
        f = inst.as_float()
        P = curves(f, key, float(lam))
        for reading in readings:
            event, const = reading.split(", ")
            gaps, bad = bound_gaps(f, float(lam), P[event], const == "C_0", tol)
            worst[reading] = min(worst[reading], min(gaps))
            if bad is not None and (reading not in found or bad < found[reading][2]):
                found[reading] = (inst, key, bad)
    witnesses = {reading: witness_of(reading, inst, key, t) for reading, (inst, key, t) in found.items()}
    return tried, worst, {r: w for r, w in witnesses.items() if not w.holds}
