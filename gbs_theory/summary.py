"""Summaries of Monte-Carlo runs: error rates with Wilson intervals, mean curves."""

import numbers
from dataclasses import dataclass
from statistics import NormalDist

import numpy as np

from ._validation import check_array, check_finite, check_scalar, fail

__all__ = ["wilson_interval", "Summary", "summarize"]


def wilson_interval(successes, n, confidence=0.95):
    """Wilson score interval for a binomial proportion.

    With ``phat = s / n`` and ``z`` the ``(1 + confidence) / 2`` normal quantile,

    .. math:: \\frac{\\hat p + z^2/(2n) \\pm z \\sqrt{\\hat p (1 - \\hat p)/n + z^2/(4n^2)}}{1 + z^2/n}.

    Unlike the normal (Wald) interval it stays inside [0, 1] and does not collapse to a
    point when ``s = 0`` or ``s = n``, the common case for ``P[h_t != h*]`` late in a run.

    Parameters
    ----------
    successes : array_like of int
    n : int
        Number of trials, ``n >= 1``.
    confidence : float, default 0.95

    Returns
    -------
    low, high : ndarray of float64, shaped like ``successes``

    References
    ----------
    E. B. Wilson (1927). Probable inference, the law of succession, and statistical
    inference. JASA 22, 209-212.

    Examples
    --------
    >>> low, high = wilson_interval(0, 10)
    >>> float(low), round(float(high), 4)
    (0.0, 0.2775)
    """
    owner = "wilson_interval"
    n = check_scalar(n, "n", owner, kind=numbers.Integral, low=1)
    confidence = check_scalar(confidence, "confidence", owner, low=0.0, high=1.0, low_inclusive=False,
                              high_inclusive=False)
    s = check_array(successes, "successes", owner)
    check_finite(s, "successes", owner)
    if ((s < 0) | (s > n)).any():
        fail("successes", owner, f"lie in [0, n = {n}]", repr(float(s[(s < 0) | (s > n)][0])))
    z = NormalDist().inv_cdf(0.5 + confidence / 2.0)
    phat = s / n
    centre = phat + z**2 / (2 * n)
    half = z * np.sqrt(phat * (1 - phat) / n + z**2 / (4 * n**2))
    denom = 1 + z**2 / n
    # exact end points at s = 0 and s = n (the formula gives them up to rounding)
    low = np.where(s == 0, 0.0, np.clip((centre - half) / denom, 0.0, 1.0))
    high = np.where(s == n, 1.0, np.clip((centre + half) / denom, 0.0, 1.0))
    return low, high


@dataclass(frozen=True)
class Summary:
    """Per-step summary of one strategy's trials.

    Attributes
    ----------
    n_trials : int
    steps : ndarray of int, shape (S + 1,)
        ``0 .. S``; step 0 is the prior.
    error_rate : ndarray of shape (S + 1,)
        Empirical ``P[h_t != h*]``: the fraction of trials whose MAP is not ``h*`` (a tie
        at the top counts as an error).
    error_low, error_high : ndarray of shape (S + 1,)
        Its Wilson interval at ``confidence``.
    accuracy : ndarray of shape (S + 1,)
        Mean policy accuracy (number of states where the learner's policy is optimal).
    value_loss : ndarray of shape (S + 1,)
        Mean value loss.
    confidence : float
    """

    n_trials: int
    steps: np.ndarray
    error_rate: np.ndarray
    error_low: np.ndarray
    error_high: np.ndarray
    accuracy: np.ndarray
    value_loss: np.ndarray
    confidence: float


def summarize(map_correct, accuracy, value_loss, confidence=0.95):
    """Summarise per-trial curves into a :class:`Summary`.

    Parameters
    ----------
    map_correct : array_like of bool, shape (n_trials, S + 1)
        Whether each trial's MAP hypothesis is ``h*`` at each step; ``n_trials >= 1``.
    accuracy, value_loss : array_like of float, shape (n_trials, S + 1)
        Each trial's policy accuracy and value loss at each step, finite.
    confidence : float, default 0.95
        Of the Wilson intervals.

    Returns
    -------
    Summary
    """
    owner = "summarize"
    map_correct = check_array(map_correct, "map_correct", owner, ndim=2, dtype=bool)
    if map_correct.shape[0] == 0:
        fail("map_correct", owner, "hold at least one trial (a row)", f"shape {map_correct.shape}")
    accuracy, value_loss = (check_finite(check_array(a, name, owner, shape=map_correct.shape), name, owner)
                            for a, name in ((accuracy, "accuracy"), (value_loss, "value_loss")))
    n = map_correct.shape[0]
    errors = (~map_correct).sum(axis=0)
    low, high = wilson_interval(errors, n, confidence)
    return Summary(n_trials=n, steps=np.arange(map_correct.shape[1]), error_rate=errors / n, error_low=low,
                   error_high=high, accuracy=accuracy.mean(axis=0), value_loss=value_loss.mean(axis=0),
                   confidence=float(confidence))
