"""The bounds of the paper as pure functions, and the report of which statements apply.

Everything here follows ``../shared/theory.md``: the noise constant of eq. (9) and the
one-step identity of Lemma 2 (Appendix A.3), the rate ``lambda`` of Theorem 2 and of
Corollaries 2-3, the bound (8) in its printed form ``|H| (1 - lambda)^t`` and in the form
its proof gives, ``C_0 (1 - lambda)^t`` (claim 5), the sample complexity of Corollary 1,
and :func:`conditions`, which checks every assumption of Theorems 1-3 and Corollaries 1-3
on a hypothesis space and a noise model and says which statements apply, and why not.

Two words are used with care. A statement's *printed hypotheses* are the conditions the
paper states. A statement *applies* when those hold, **and** so do the further conditions
the audit of ``theory.md`` (Section 4) shows its proof to need, e.g. ``betahat < 1/m``
(claim 3) or ``c* < 1`` (claim 9), **and** its proof is complete on that input: Theorem 3
and Corollary 3 never are (claim 8), Theorem 1 only where Theorem 2's rate supplies the
uniform bound its last step needs (claim 4). What a verdict is restricted to (Algorithm 1
testing ``W > c*``, claim 6; the run-time condition of Corollaries 2-3, claim 12) is stated
beside it, and other doubts about a proof are listed as caveats.
"""

import math
import numbers
import warnings
from dataclasses import dataclass, replace

import numpy as np

from ._validation import check_array, check_index, check_scalar, fail
from .errors import AssumptionViolationError, AssumptionWarning
from .hypotheses import HypothesisSpace
from .noise import NoiseModel

__all__ = [
    "epsilon",
    "epsilon_printed",
    "expected_eta",
    "rate_lambda",
    "initial_odds",
    "Theorem2Bound",
    "theorem2_bound",
    "SampleComplexity",
    "sample_complexity",
    "Condition",
    "StatementReport",
    "ConditionsReport",
    "conditions",
]

_STATEMENTS = ("theorem2", "corollary1", "corollary2", "corollary3")


def _noise_arrays(noise, owner):
    if not isinstance(noise, NoiseModel):
        fail("noise", owner, "be a NoiseModel", f"an object of type {type(noise).__name__}")
    return np.broadcast_arrays(*(np.asarray(v, dtype=np.float64)
                                 for v in (noise.gamma_star, noise.beta_star, noise.gamma_hat, noise.beta_hat)))


def _scalar_or_array(a):
    return float(a) if a.ndim == 0 else a


def epsilon(noise):
    """The noise constant ``eps(x)`` of eq. (9), in closed form.

    Eq. (9) reads ``eps(x) = gamma* (gammahat - betahat) / gammahat + beta* (betahat -
    gammahat) / betahat``. Under either normalisation of the noise (``gamma + (m - 1) beta
    = 1`` for update (6), ``gamma + beta = 1`` for update (10)) this is
    ``gamma* betahat - beta* gammahat = betahat - beta*`` over ``gammahat betahat``, times
    ``gammahat - betahat``, i.e. (``theory.md``, claim 2)::

        eps(x) = (gammahat - betahat) (betahat - beta*) / (gammahat betahat).

    So ``eps(x) > 0`` exactly when ``betahat`` lies strictly between ``beta*`` and the value
    where ``gammahat = betahat`` (``1/m`` for update (6), ``1/2`` for update (10)): for an
    expert who prefers the optimal action (``beta* < 1/m``), when ``beta* < betahat < 1/m``
    (claim 3; an expert with ``beta* > 1/m`` would need ``1/m < betahat < beta*``). The exact noise
    model ``betahat = beta*`` gives ``eps = 0`` (claim 4), except in the two exact models
    where an answer is impossible and the learner knows it: no noise (``beta* = betahat =
    0``, ``eps = 1``) and an expert who never answers optimally (``gamma* = gammahat = 0``,
    ``eps = beta*``). Under Assumption 1 and update (6)
    it is the factor in ``E[eta | F_t, x] = 1 - (1 - delta(a*)) eps(x)``
    (:func:`expected_eta`); ``eps(x) <= 1`` always.

    Where ``gammahat`` or ``betahat`` is zero the sum form is read with the convention that
    a term of zero weight (``gamma*`` or ``beta*``) vanishes and a term of positive weight
    over a zero estimate is ``-inf`` (an answer the learner deems impossible would remove
    ``h*``); so a noiseless learner facing a noiseless expert has ``eps = 1``.

    Parameters
    ----------
    noise : NoiseModel

    Returns
    -------
    float or ndarray of float64, shape (N,)
        ``eps(x)`` per cell, a float for constant noise. Theorem 2's ``eps`` is the minimum
        (:func:`rate_lambda` takes it).

    Examples
    --------
    >>> epsilon(NoiseModel.per_action(beta_star=0.1, n_actions=2, beta_hat=0.2))  # 0.6 * 0.1 / 0.16
    0.375
    """
    gs, bs, gh, bh = _noise_arrays(noise, "epsilon")
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        closed = (gh - bh) * (bh - bs) / (gh * bh)
        term_g = np.where(gs == 0, 0.0, np.where(gh == 0, -np.inf, gs * (1 - bh / gh)))
        term_b = np.where(bs == 0, 0.0, np.where(bh == 0, -np.inf, bs * (1 - gh / bh)))
    eps = np.where((gh > 0) & (bh > 0), closed, term_g + term_b)
    return _scalar_or_array(eps)


def epsilon_printed(noise):
    """The factorisation of eq. (9) printed at the end of Appendix A.3, for comparison.

    The paper writes ``(gamma* - beta*) (gamma*/gammahat - beta*/betahat)``. The right
    factor is ``(gammahat - betahat)`` (``theory.md``, claim 2): the printed form exceeds
    :func:`epsilon` by ``c (betahat - beta*)^2 / (gammahat betahat)`` with ``c = m`` for
    update (6) and ``c = 2`` for update (10), so the two agree exactly when ``betahat =
    beta*`` (both are then 0), and the printed form stays positive for ``betahat > 1/m``,
    where the true constant is negative (claim 3).

    Parameters
    ----------
    noise : NoiseModel

    Returns
    -------
    float or ndarray of float64, shape (N,)

    Raises
    ------
    AssumptionViolationError
        If some ``gammahat`` or ``betahat`` is zero (the printed form divides by both).
    """
    gs, bs, gh, bh = _noise_arrays(noise, "epsilon_printed")
    if (gh == 0).any() or (bh == 0).any():
        raise AssumptionViolationError(
            "The printed factorisation of eq. (9) divides by gammahat and betahat; got a zero estimate "
            f"(min gammahat = {gh.min()!r}, min betahat = {bh.min()!r}).")
    return _scalar_or_array((gs - bs) * (gs / gh - bs / bh))


def expected_eta(noise, delta, optimal, cell=None):
    """``E[eta_{t+1} | F_t, x_{t+1} = x]`` of Appendix A.3, by summing over the expert's answers.

    With ``delta(a) = p_t({h : a in A_h(x)})`` (eq. 14), the normaliser of the update after
    answer ``a`` is ``delta(a) gammahat + (1 - delta(a)) betahat`` and eq. (16) gives
    ``eta(a) = [delta(a) gammahat + (1 - delta(a)) betahat] / lhat*(a)``, where ``lhat*(a)``
    is ``gammahat`` if ``a`` is optimal for ``h*`` and ``betahat`` otherwise; then
    ``E[eta] = sum_a P[a] eta(a)`` with the expert's answer distribution
    :meth:`NoiseModel.answer_probabilities` (eq. 17). No identity is assumed, so this is the
    exact quantity to compare with the closed form: under Assumption 1 and the per-action
    model, ``E[eta] = 1 - (1 - delta(a*)) eps(x)`` (claim 2). Under the aggregated model with
    ``m > 2`` (our uniform spread of ``beta*``) the exact factor exceeds eq. (9) when
    ``gammahat >= betahat``, so eq. (9) is then conservative.

    Answers of probability zero contribute nothing.

    Parameters
    ----------
    noise : NoiseModel
    delta : array_like of float, shape (A,)
        ``delta(a)`` in [0, 1]; under Assumption 1 it sums to 1.
    optimal : array_like of bool, shape (A,)
        The expert's optimal set ``A*(x)`` (``h*(x, a) = 1``).
    cell : int, optional
        The cell ``x`` belongs to, required when the noise is given per cell.

    Returns
    -------
    float
        ``E[eta | F_t, x]``; ``inf`` when an answer of positive probability has zero
        likelihood under ``h*`` (it would remove ``h*``) but not under every hypothesis.

    Raises
    ------
    InvalidInputError
        If ``delta`` is not in [0, 1] with the shape of ``optimal``.
    AssumptionViolationError
        If an answer of positive probability has zero likelihood under every hypothesis
        (update (6) would divide by zero), or the per-action model meets several optimal
        actions.
    """
    owner = "expected_eta"
    if not isinstance(noise, NoiseModel):
        fail("noise", owner, "be a NoiseModel", f"an object of type {type(noise).__name__}")
    prob = noise.answer_probabilities(optimal, cell)
    d = check_array(delta, "delta", owner, ndim=1, shape=(prob.size,))
    if not np.isfinite(d).all() or (d < 0).any() or (d > 1).any():
        fail("delta", owner, "lie in [0, 1]", f"{d!r}")
    _, _, gh, bh = noise.at(cell)
    mask = np.asarray(optimal)
    z = d * gh + (1 - d) * bh
    lhat = np.where(mask, gh, bh)
    live = prob > 0
    if (live & (z == 0)).any():
        a = int(np.flatnonzero(live & (z == 0))[0])
        raise AssumptionViolationError(
            f"After answer {a} (probability {prob[a]!r}) every hypothesis has zero likelihood "
            f"(gammahat = {gh!r}, betahat = {bh!r}), so update (6) divides by zero.")
    if (live & (lhat == 0)).any():
        return math.inf
    return float(np.sum(prob[live] * z[live] / lhat[live]))


def rate_lambda(eps, c_star, statement="theorem2"):
    """The rate ``lambda`` of Theorem 2 (also Corollary 1) or of Corollaries 2-3.

    ``lambda = eps * min((1 - c*) / 2, 1/4)`` for Theorem 2 and Corollary 1, and
    ``lambda = eps * (1 - c*) / 2`` for Corollaries 2 and 3, with ``eps = min_x eps(x)``
    from eq. (9). Since ``eps <= 1`` and ``c* >= -1``, ``lambda <= 1/4`` for Theorem 2 and
    ``lambda <= 1`` for the corollaries. ``c* = 1`` gives ``lambda = 0`` whatever ``eps``.

    Parameters
    ----------
    eps : float or array_like of shape (N,)
        :func:`epsilon` (the minimum is taken); each value ``<= 1``, ``-inf`` allowed.
    c_star : float
        The coherence ``c*`` in [-1, 1] (:func:`gbs_theory.coherence.coherence`).
    statement : {"theorem2", "corollary1", "corollary2", "corollary3"}

    Returns
    -------
    float

    Warns
    -----
    AssumptionWarning
        When ``lambda <= 0``: the bound then says nothing (``eps <= 0`` when ``betahat <=
        beta*`` somewhere, claim 4, or ``betahat >= 1/m``, claim 3; ``c* = 1``, claim 9).
    """
    owner = "rate_lambda"
    if statement not in _STATEMENTS:
        fail("statement", owner, f"be one of {_STATEMENTS}", repr(statement))
    e = check_array(eps, "eps", owner, ndim=(0, 1))
    if e.size == 0 or np.isnan(e).any() or (e > 1).any():
        fail("eps", owner, "be non-empty, with values <= 1 (eq. 9 cannot exceed 1)", f"{e!r}")
    c = check_scalar(c_star, "c_star", owner, low=-1.0, high=1.0)
    lam = _lambda(float(e.min()), c, statement)
    if lam <= 0:
        warnings.warn(f"lambda = {lam!r} <= 0 (eps = {float(e.min())!r}, c* = {c!r}): the bound of "
                      f"{statement} says nothing. eps <= 0 when betahat <= beta* somewhere (claim 4: the exact "
                      f"noise model gives eps = 0) or betahat >= 1/m (claim 3); c* = 1 gives lambda = 0 (claim 9).",
                      AssumptionWarning, stacklevel=2)
    return lam


def _lambda(eps, c_star, statement):
    factor = (1 - c_star) / 2 if statement in ("corollary2", "corollary3") else min((1 - c_star) / 2, 0.25)
    return 0.0 if factor == 0 else eps * factor


def initial_odds(p0_true):
    """``C_0 = (1 - p_0(h*)) / p_0(h*)``, the constant the proof of Theorem 2 gives (claim 5).

    Under a uniform prior ``p_0(h*) = 1/|H|`` and ``C_0 = |H| - 1``; a non-uniform prior can
    make it exceed the printed ``|H|``.

    Parameters
    ----------
    p0_true : float
        ``p_0(h*)`` in (0, 1].
    """
    return _odds(check_scalar(p0_true, "p0_true", "initial_odds", low=0.0, high=1.0, low_inclusive=False))


def _odds(p):
    return (1 - p) / p


@dataclass(frozen=True)
class Theorem2Bound:
    """The bound (8) of Theorem 2 over a range of ``t``, as printed and as proved.

    Attributes
    ----------
    t : ndarray of int64, shape (T,) or ()
        The steps.
    lam : float
        ``lambda``.
    n_hypotheses : int
        ``|H|``.
    c0 : float
        ``C_0 = (1 - p_0(h*)) / p_0(h*)``.
    printed : ndarray of float64, shape of ``t``
        ``|H| (1 - lambda)^t``, eq. (8) as printed.
    proved : ndarray of float64, shape of ``t``
        ``C_0 (1 - lambda)^t``, what the proof gives (claim 5).
    """

    t: np.ndarray
    lam: float
    n_hypotheses: int
    c0: float
    printed: np.ndarray
    proved: np.ndarray

    @property
    def informative(self):
        """Whether ``lambda > 0``, i.e. the bound decays in ``t``."""
        return self.lam > 0


def _check_rate_arguments(lam, n_hypotheses, p0_true, owner):
    """``(lambda, |H|, C_0)``; ``lambda = -inf`` (from ``eps = -inf``) is allowed."""
    if not (isinstance(lam, numbers.Real) and lam == -math.inf):
        lam = check_scalar(lam, "lam", owner, high=1.0)
    k = check_scalar(n_hypotheses, "n_hypotheses", owner, kind=numbers.Integral, low=1)
    p = 1.0 / k if p0_true is None else check_scalar(p0_true, "p0_true", owner, low=0.0, high=1.0,
                                                       low_inclusive=False)
    return float(lam), k, _odds(p)


def _decay(constant, lam, t):
    return constant * (1.0 - lam) ** t


def theorem2_bound(t, lam, n_hypotheses, p0_true=None):
    """Theorem 2's bound on ``P[h_t != h*]``, as printed (eq. 8) and as its proof gives it.

    Returns ``|H| (1 - lambda)^t`` and ``C_0 (1 - lambda)^t`` with ``C_0 = (1 - p_0(h*)) /
    p_0(h*)`` (``theory.md``, claim 5; eq. 13). Both are valid only under the conditions of
    Theorem 2 (see :func:`conditions`), with ``lambda`` from :func:`rate_lambda`; the same
    bounds serve Corollaries 2-3 with their ``lambda``. With ``lambda <= 0`` they do not
    decay and say nothing (any probability is below them).

    Parameters
    ----------
    t : int or array_like of int, shape (T,)
        Steps ``t >= 0``.
    lam : float
        ``lambda <= 1`` (``-inf`` allowed).
    n_hypotheses : int
        ``|H| >= 1``.
    p0_true : float, optional
        ``p_0(h*)`` in (0, 1]; default ``1 / |H|`` (uniform prior, ``C_0 = |H| - 1``).

    Returns
    -------
    Theorem2Bound

    Examples
    --------
    >>> b = theorem2_bound([0, 1, 2], lam=0.5, n_hypotheses=4)
    >>> b.printed.tolist(), b.proved.tolist()
    ([4.0, 2.0, 1.0], [3.0, 1.5, 0.75])
    """
    owner = "theorem2_bound"
    lam, k, c0 = _check_rate_arguments(lam, n_hypotheses, p0_true, owner)
    steps = np.asarray(t)
    if steps.ndim > 1 or steps.dtype.kind not in "iu" or (steps < 0).any():
        fail("t", owner, "be a non-negative integer or a 1-D array of them",
             repr(t) if steps.ndim == 0 else f"an array of shape {steps.shape} and dtype {steps.dtype}")
    steps = steps.astype(np.int64)
    return Theorem2Bound(t=steps, lam=lam, n_hypotheses=k, c0=c0, printed=_decay(float(k), lam, steps),
                         proved=_decay(c0, lam, steps))


@dataclass(frozen=True)
class SampleComplexity:
    """Steps after which Theorem 2's bound guarantees ``P[h_t != h*] <= delta`` (Corollary 1).

    Each field is an ``int``, or ``math.inf`` when ``lambda <= 0`` (no ``t`` suffices).

    Attributes
    ----------
    delta, lam : float
    printed : int or float
        Corollary 1 as printed: the smallest integer ``t >= log(|H| / delta) / lambda``.
    proved : int or float
        The same with ``C_0`` for ``|H|`` (claim 5): smallest ``t >= log(C_0 / delta) / lambda``,
        at least 0.
    smallest_printed : int or float
        The smallest ``t`` with ``|H| (1 - lambda)^t <= delta``; at most ``printed``, since
        ``(1 - lambda)^t <= exp(-lambda t)``.
    smallest_proved : int or float
        The smallest ``t`` with ``C_0 (1 - lambda)^t <= delta``.
    """

    delta: float
    lam: float
    printed: object
    proved: object
    smallest_printed: object
    smallest_proved: object


def sample_complexity(delta, lam, n_hypotheses, p0_true=None):
    """Corollary 1: how many queries make Theorem 2's bound at most ``delta``.

    Corollary 1 states ``P[h_t = h*] > 1 - delta`` for ``t >= log(|H| / delta) / lambda``;
    the proof's constant is ``C_0`` rather than ``|H|`` (claim 5), and the exact smallest
    ``t`` meeting the bound itself is also returned (see :class:`SampleComplexity`). The
    numbers mean something only under the conditions of Theorem 2 (:func:`conditions`).

    Parameters
    ----------
    delta : float
        In (0, 1).
    lam : float
        ``lambda <= 1`` (:func:`rate_lambda`; ``-inf`` allowed).
    n_hypotheses : int
        ``|H| >= 1``.
    p0_true : float, optional
        ``p_0(h*)`` in (0, 1]; default ``1 / |H|``.

    Returns
    -------
    SampleComplexity

    Warns
    -----
    AssumptionWarning
        When ``lambda <= 0``: every field is then infinite.

    Examples
    --------
    >>> sample_complexity(0.05, 0.1, 100).printed  # ceil(log(2000) / 0.1) = ceil(76.0)
    77
    """
    owner = "sample_complexity"
    d = check_scalar(delta, "delta", owner, low=0.0, high=1.0, low_inclusive=False, high_inclusive=False)
    lam, k, c0 = _check_rate_arguments(lam, n_hypotheses, p0_true, owner)
    if lam <= 0:
        warnings.warn(f"lambda = {lam!r} <= 0: no number of queries meets the bound of Corollary 1 (with an exact "
                      f"noise model eps = lambda = 0, claim 4); the sample complexity is infinite.",
                      AssumptionWarning, stacklevel=2)
        return SampleComplexity(delta=d, lam=lam, printed=math.inf, proved=math.inf, smallest_printed=math.inf,
                                smallest_proved=math.inf)
    return SampleComplexity(delta=d, lam=lam, printed=_steps_exp(float(k), d, lam), proved=_steps_exp(c0, d, lam),
                            smallest_printed=_steps_exact(float(k), d, lam),
                            smallest_proved=_steps_exact(c0, d, lam))


def _steps_exp(constant, delta, lam):
    """The smallest integer ``t >= 0`` with ``t >= log(constant / delta) / lambda``."""
    if constant <= delta:
        return 0
    return max(0, math.ceil(math.log(constant / delta) / lam))


def _steps_exact(constant, delta, lam):
    """The smallest integer ``t >= 0`` with ``constant (1 - lambda)^t <= delta``, as :func:`_decay` computes it."""
    if constant <= delta:
        return 0
    if lam >= 1:
        return 1
    t = max(1, math.ceil(math.log(constant / delta) / -math.log1p(-lam)))
    while t > 1 and _decay(constant, lam, t - 1) <= delta:
        t -= 1
    while _decay(constant, lam, t) > delta:
        t += 1
    return t


@dataclass(frozen=True)
class Condition:
    """One assumption of the paper's statements, evaluated on a space and a noise model.

    Attributes
    ----------
    key : str
        A stable identifier, e.g. ``"one_neighborly"``.
    label : str
        The condition in words, with its source in the paper.
    value : object
        The number (or name) it was decided on, e.g. ``c*`` or the neighborliness.
    holds : bool
    detail : str
        The value explained, e.g. ``"c* = 1: hypothesis 3 has action 0 optimal in every cell"``.
    why : str
        Why the statements need it, citing ``theory.md``'s claims.
    used_by : tuple of str
        The statements (names of :class:`StatementReport`) that require it.
    """

    key: str
    label: str
    value: object
    holds: bool
    detail: str
    why: str
    used_by: tuple


@dataclass(frozen=True)
class StatementReport:
    """Whether one statement of the paper applies, and why not.

    A statement *applies* when (a) the conditions it needs hold: its printed hypotheses and
    the further conditions its proof needs (``theory.md``, Section 4), and (b) its proof is
    not known to fail whatever the input: Theorem 3 and Corollary 3 are (claim 8), and
    Theorem 1's proof is complete only where Theorem 2's rate supplies the uniform bound its
    last step needs (claim 4).

    Attributes
    ----------
    name : str
        ``"theorem1"``, ``"theorem2"``, ``"corollary1"``, ``"corollary2"``, ``"theorem3"`` or
        ``"corollary3"``.
    title : str
    printed_hypotheses : tuple of str
        Keys of the conditions the paper states.
    audit_requirements : tuple of str
        Keys of the further conditions its proof needs.
    printed_hypotheses_hold : bool
    conditions_hold : bool
        Every printed hypothesis and every audit requirement holds.
    applies : bool
        ``conditions_hold`` and the proof is complete on this input (see above).
    failing : tuple of str
        Keys of the conditions that fail, printed hypotheses first.
    reasons : tuple of str
        Why it does not apply: one sentence per failing condition, then the proof's gap.
    constant : str or None
        For the bounds: ``"|H|"`` when the printed constant follows from the proof's
        ``C_0`` (``C_0 <= |H|``), ``"C_0"`` when only the proof's form holds (claim 5);
        ``None`` for the consistency statements.
    scope : str or None
        What the verdict is restricted to, e.g. Theorem 2 to Algorithm 1 testing ``W > c*``
        (claim 6).
    caveats : tuple of str
        Further doubts about the proof, independent of the input.
    """

    name: str
    title: str
    printed_hypotheses: tuple
    audit_requirements: tuple
    printed_hypotheses_hold: bool
    conditions_hold: bool
    applies: bool
    failing: tuple
    reasons: tuple
    constant: object
    scope: object
    caveats: tuple

    @property
    def verdict(self):
        """A short sentence: whether it applies, in which form, or what fails."""
        if self.applies:
            form = " with C_0 in place of |H| (claim 5)" if self.constant == "C_0" else ""
            return "applies" + form + (f", {self.scope}" if self.scope else "")
        if self.conditions_hold:
            return "its conditions hold, but its proof does not establish it here"
        if self.printed_hypotheses_hold:
            return "does not apply: its printed hypotheses hold, but its proof needs more"
        return "does not apply: its printed hypotheses fail"


@dataclass(frozen=True)
class _Spec:
    name: str
    title: str
    printed: tuple
    audit: tuple
    bound: bool
    scope: object = None
    gap: object = None          # why the proof fails on every input (claim 8)
    rests_on: object = None     # (statement, why): the proof is complete only where that one applies
    caveats: tuple = ()         # (text, minimum number of actions for which it matters)


_SCOPE_CLAIM6 = "for Algorithm 1 testing W > c* rather than W > c_t (claim 6)"
_CLAIM7 = ("For m >= 3 the proof's step h([x]_i, a*_i) = -h([x]_j, a*_j) for h != h* is false (only their sum is "
           "<= 0); the per-step constants still hold under Assumption 1 (claim 7).", 3)
_CLAIM6_TEXT = ("The proof's per-step rate assumes c_t <= c* in Algorithm 1's else-branch, but Algorithm 1 tests "
                "W > c_t (strict), so that branch can be taken with c_t > c* and the rate 1 - lambda can fail; "
                "testing W > c* instead appears to repair it (claim 6).", 2)
_CLAIM8 = ("its proof fails whatever the input and the statement itself appears false: C_t = (eps - p_t(h*)) / "
           "p_t(h*) can be negative, so Markov's inequality does not apply, and Algorithm 3 stops and freezes its "
           "posterior, so an early wrong stop keeps a wrong action in A_chat for every t (claim 8)")
_SCOPE_CLAIM12 = "for t such that W(p_tau, [x]_i) <= c* for some cell at every step tau <= t (claim 12)"
_THEOREM1_GAP = ("its proof's last step needs a uniform bound below 1 on E[C_t / C_{t-1} | F_{t-1}], not a pointwise "
                 "one (claim 4); only Theorem 2's argument supplies it, and Theorem 2 does not apply here")
_THEOREM2_CONDITIONS = (("update6", "assumption1", "one_neighborly", "betahat_above_alpha"),
                        ("betahat_below_gammahat", "epsilon_positive", "c_star_below_one", "hypotheses_below_cells"))

_SPECS = (
    _Spec("theorem1", "Theorem 1 (consistency of Algorithm 1, update (6))",
          ("update6", "assumption1", "condition7"), ("betahat_below_gammahat", "epsilon_positive"), False,
          scope=_SCOPE_CLAIM6, rests_on=("theorem2", _THEOREM1_GAP)),
    _Spec("theorem2", "Theorem 2 (rate of Algorithm 1, eq. (8))", *_THEOREM2_CONDITIONS, True, scope=_SCOPE_CLAIM6,
          caveats=(_CLAIM6_TEXT, _CLAIM7)),
    _Spec("corollary1", "Corollary 1 (sample complexity of Algorithm 1)", *_THEOREM2_CONDITIONS, True,
          scope=_SCOPE_CLAIM6, caveats=(_CLAIM6_TEXT, _CLAIM7)),
    _Spec("corollary2", "Corollary 2 (rate of Algorithm 2)",
          ("update6", "assumption1", "betahat_above_alpha"),
          ("betahat_below_gammahat", "epsilon_positive", "c_star_below_one"), True, scope=_SCOPE_CLAIM12),
    _Spec("theorem3", "Theorem 3 (consistency of Algorithm 3, update (10))",
          ("update10", "condition7"), ("assumption1", "betahat_below_gammahat"), False, gap=_CLAIM8,
          caveats=(("The statement says 'in the update (6)' but Algorithm 3 uses update (10); it is read with "
                    "(10).", 2),)),
    _Spec("corollary3", "Corollary 3 (rate of Algorithm 3)",
          ("update10", "betahat_above_alpha"),
          ("assumption1", "betahat_below_gammahat", "epsilon_positive", "c_star_below_one"), True, scope=_SCOPE_CLAIM12, gap=_CLAIM8),
)


@dataclass(frozen=True)
class ConditionsReport:
    """Every assumption of Theorems 1-3 and Corollaries 1-3 on one space and noise, and what follows.

    Build it with :func:`conditions`; ``str(report)`` is a plain-text summary and
    :meth:`to_markdown` a Markdown one.

    Attributes
    ----------
    n_hypotheses, n_cells, n_actions : int
        ``|H|``, ``N``, ``m``.
    noise_model : str
        ``"per_action"`` or ``"aggregated"``.
    true_hypothesis : int or None
        ``h*`` when given; otherwise ``c0`` is the worst case over ``h*``.
    epsilon : float
        ``eps = min_x eps(x)`` (eq. 9).
    c_star : float
        The coherence ``c*``.
    neighborliness : int
        The smallest ``k`` for which (X, H) is k-neighborly.
    c0 : float
        ``C_0 = (1 - p_0(h*)) / p_0(h*)`` (claim 5).
    lambda_theorem2 : float
        ``lambda`` of Theorem 2 and Corollary 1.
    lambda_corollary2 : float
        ``lambda`` of Corollaries 2 and 3.
    conditions : tuple of Condition
    statements : tuple of StatementReport
    """

    n_hypotheses: int
    n_cells: int
    n_actions: int
    noise_model: str
    true_hypothesis: object
    epsilon: float
    c_star: float
    neighborliness: int
    c0: float
    lambda_theorem2: float
    lambda_corollary2: float
    conditions: tuple
    statements: tuple

    def condition(self, key):
        """The :class:`Condition` with this key."""
        for c in self.conditions:
            if c.key == key:
                return c
        fail("key", "ConditionsReport.condition", f"be one of {[c.key for c in self.conditions]}", repr(key))

    def statement(self, name):
        """The :class:`StatementReport` with this name."""
        for s in self.statements:
            if s.name == name:
                return s
        fail("name", "ConditionsReport.statement", f"be one of {[s.name for s in self.statements]}", repr(name))

    @property
    def applicable(self):
        """The names of the statements that apply."""
        return tuple(s.name for s in self.statements if s.applies)

    def _summary(self):
        h = "not given (C_0 is the worst case)" if self.true_hypothesis is None else str(self.true_hypothesis)
        return [f"|H| = {self.n_hypotheses}, N = {self.n_cells}, m = {self.n_actions}, noise model "
                f"{self.noise_model}, h* = {h}",
                f"eps = {self.epsilon:.6g}, c* = {self.c_star:.6g}, neighborliness = {self.neighborliness}, "
                f"C_0 = {self.c0:.6g}, lambda (Theorem 2, Corollary 1) = {self.lambda_theorem2:.6g}, "
                f"lambda (Corollaries 2-3) = {self.lambda_corollary2:.6g}"]

    def to_text(self):
        """A plain-text summary: the statements first, then the conditions, then the caveats."""
        lines = ["Which statements of GBS-IRL (Melo & Lopes) apply", *self._summary(), "", "Statements"]
        for s in self.statements:
            lines.append(f"  {s.title}: {s.verdict}")
            lines.extend(f"      - {r}" for r in s.reasons)
        lines += ["", "Conditions"]
        for c in self.conditions:
            lines.append(f"  {_mark(c)} {c.label}: {c.detail}")
            if not c.holds:
                needed = f"Needed by: {', '.join(c.used_by)}." if c.used_by else "Informative only."
                lines.append(f"      {c.why} {needed}")
        caveats = [f"  {s.title}: {c}" for s in self.statements for c in s.caveats]
        if caveats:
            lines += ["", "Caveats (independent of the input)", *caveats]
        return "\n".join(lines)

    def to_markdown(self):
        """A Markdown summary with a table of statements and a table of conditions."""
        esc = _markdown_cell
        lines = ["## Which statements of GBS-IRL apply", "", *(f"- {esc(s)}" for s in self._summary()), "",
                 "| statement | verdict | why not |", "|---|---|---|"]
        lines += [f"| {esc(s.title)} | {esc(s.verdict)} | {esc(' '.join(s.reasons)) or '-'} |"
                  for s in self.statements]
        lines += ["", "| condition | holds | value | needed by | why it matters |", "|---|---|---|---|---|"]
        lines += [f"| {esc(c.label)} | {'yes' if c.holds else '**no**'} | {esc(c.detail)} | "
                  f"{esc(', '.join(c.used_by)) or '-'} | {esc(c.why)} |" for c in self.conditions]
        caveats = [f"- {esc(s.title)}: {esc(c)}" for s in self.statements for c in s.caveats]
        if caveats:
            lines += ["", "Caveats (independent of the input):", "", *caveats]
        return "\n".join(lines)

    def __str__(self):
        return self.to_text()


def _mark(condition):
    if condition.used_by:
        return "[holds]" if condition.holds else "[FAILS]"
    return "[yes]  " if condition.holds else "[no]   "


def _markdown_cell(text):
    return str(text).replace("|", "\\|")


def conditions(hs, noise, true_hypothesis=None, *, c_star=None, neighborliness=None, atol=1e-9):
    """Check every assumption of Theorems 1-3 and Corollaries 1-3, and say which statements apply.

    The conditions (``theory.md``, Sections 1, 3 and 4):

    * ``assumption1``: one optimal action per hypothesis and cell (Assumption 1);
    * ``update6`` / ``update10``: the noise model has the normalisation of update (6),
      ``gammahat + (m - 1) betahat = 1``, or of update (10), ``gammahat + betahat = 1`` (for
      ``m = 2`` both);
    * ``one_neighborly``: (X, H) is 1-neighborly (Definition 2);
    * ``c_star_below_one``: ``c* < 1``, decided exactly: ``c* = 1`` iff some hypothesis has
      one action optimal in every cell (claim 9);
    * ``hypotheses_below_cells``: ``|H| <= N - 1``, forced by 1-neighborly and ``c* < 1``
      (claim 9);
    * ``condition7``: (7), ``betahat >= beta*`` and ``gammahat <= gamma*`` in every cell;
    * ``betahat_above_alpha``: ``betahat(x) > alpha = sup beta*`` (Theorem 2, Corollaries 2-3);
    * ``betahat_below_gammahat``: ``betahat < 1/m`` (``1/2`` for update (10)), i.e.
      ``gammahat > betahat`` (claim 3);
    * ``epsilon_positive``: ``eps > 0`` (eq. 9; 0 for the exact noise model, claim 4);
    * ``prior_uniform`` (informative) and ``printed_constant``: ``C_0 <= |H|``, under which
      the printed ``|H| (1 - lambda)^t`` follows from the proof's ``C_0 (1 - lambda)^t``
      (claim 5).

    A statement *applies* when its printed hypotheses and the further conditions its proof
    needs all hold and its proof is complete on this input; see :class:`StatementReport`
    and the module's docstring.

    Parameters
    ----------
    hs : HypothesisSpace
    noise : NoiseModel
        Constant, or given per cell with shape (N,).
    true_hypothesis : int, optional
        ``h*``, for ``C_0``; without it ``C_0`` is the worst case ``(1 - min p_0) / min p_0``.
    c_star : float, optional
        A precomputed ``c*``; by default :func:`gbs_theory.coherence.coherence` computes it.
    neighborliness : int, optional
        A precomputed neighborliness; by default
        :func:`gbs_theory.neighborhood.neighborliness` computes it.
    atol : float
        Tolerance for comparing the prior with the uniform one and a given ``c_star`` with 1.

    Returns
    -------
    ConditionsReport

    Raises
    ------
    InvalidInputError
        If the noise does not fit the space (number of cells or actions), or a given
        ``c_star`` contradicts the exact test for ``c* = 1``.
    """
    owner = "conditions"
    if not isinstance(hs, HypothesisSpace):
        fail("hs", owner, "be a HypothesisSpace", f"an object of type {type(hs).__name__}")
    gs, bs, gh, bh = _noise_arrays(noise, owner)
    K, N, m = hs.n_hypotheses, hs.n_cells, hs.n_actions
    if noise.n_cells is not None and noise.n_cells != N:
        fail("noise", owner, f"be given per cell with N = {N} cells, or be constant",
             f"noise over {noise.n_cells} cells")
    if noise.n_actions is not None and noise.n_actions != m:
        fail("noise", owner, f"have n_actions = {m} as the hypothesis space", f"n_actions = {noise.n_actions}")
    atol = check_scalar(atol, "atol", owner, low=0.0)
    h_true = None if true_hypothesis is None else check_index(true_hypothesis, "true_hypothesis", owner, K)
    full = (hs.signs > 0).all(axis=1)
    if c_star is None:
        from .coherence import coherence
        c_star = coherence(hs).c_star
    c = min(1.0, max(-1.0, check_scalar(c_star, "c_star", owner, low=-1 - atol, high=1 + atol)))
    if full.any() and c < 1 - atol:
        k, a = (int(i) for i in np.argwhere(full)[0])
        fail("c_star", owner, f"be 1, since hypothesis {k} has action {a} optimal in every cell (claim 9)", repr(c))
    if not full.any() and c >= 1:
        fail("c_star", owner, "be below 1, since no hypothesis has one action optimal in every cell (claim 9)",
             repr(c))
    c = 1.0 if full.any() else c
    if neighborliness is None:
        from .neighborhood import neighborliness as neighborliness_of
        neighborliness = neighborliness_of(hs)
    k_nb = check_scalar(neighborliness, "neighborliness", owner, kind=numbers.Integral, low=0)

    eps_cells = np.broadcast_to(epsilon(noise), gs.shape)
    eps = float(np.min(eps_cells))
    p0 = hs.prior[h_true] if h_true is not None else hs.prior.min()
    c0 = float(_odds(p0))
    evaluated = _evaluate(hs, noise, (gs, bs, gh, bh), eps_cells, c, full, k_nb, c0, h_true, atol)
    by_key = {x.key: x for x in evaluated}
    statements = {}
    for spec in sorted(_SPECS, key=lambda s: s.rests_on is not None):
        statements[spec.name] = _judge(spec, by_key, m, statements)
    bound_names = tuple(s.name for s in _SPECS if s.bound)
    conds = tuple(replace(x, used_by=bound_names if x.key == "printed_constant" else
                          tuple(s.name for s in _SPECS if x.key in s.printed + s.audit)) for x in evaluated)
    return ConditionsReport(n_hypotheses=K, n_cells=N, n_actions=m, noise_model=noise.model,
                            true_hypothesis=h_true, epsilon=eps, c_star=c, neighborliness=k_nb, c0=c0,
                            lambda_theorem2=_lambda(eps, c, "theorem2"),
                            lambda_corollary2=_lambda(eps, c, "corollary2"), conditions=conds,
                            statements=tuple(statements[s.name] for s in _SPECS))


def _evaluate(hs, noise, arrays, eps_cells, c, full, k_nb, c0, h_true, atol):
    """The conditions of :func:`conditions`, in the order of its docstring (``used_by`` left empty)."""
    gs, bs, gh, bh = arrays
    K, N, m = hs.n_hypotheses, hs.n_cells, hs.n_actions
    eps = float(np.min(eps_cells))
    sizes = (hs.signs > 0).sum(axis=2)
    n_multi = int((sizes > 1).sum())
    threshold, threshold_name = (0.5, "1/2") if noise.model == "aggregated" else (1 / m, "1/m")
    alpha = noise.alpha
    uniform = bool(np.allclose(hs.prior, 1 / K, rtol=0, atol=atol))
    if full.any():
        k, a = (int(i) for i in np.argwhere(full)[0])
        c_detail = f"c* = 1: hypothesis {k} has action {a} optimal in every cell"
    else:
        c_detail = f"c* = {c:.6g} < 1: no hypothesis has one action optimal in every cell"
    if noise.is_exact and eps == 0:
        eps_detail = "eps = 0: exact noise model (betahat = beta* > 0), so C_t is a martingale"
    else:
        worst = int(np.argmin(eps_cells)) if eps_cells.ndim else None
        eps_detail = f"eps = min_x eps(x) = {eps:.6g}" + ("" if worst is None else f" (at cell {worst})")
    h_text = f"for h* = {h_true}" if h_true is not None else "worst case over h*, which is not given"

    def cond(key, label, value, holds, detail, why):
        return Condition(key=key, label=label, value=value, holds=bool(holds), detail=detail, why=why, used_by=())

    return (
        cond("assumption1", "Assumption 1 (one optimal action per hypothesis and cell)", int(sizes.max()),
             n_multi == 0,
             "every hypothesis has one optimal action in every cell" if n_multi == 0 else
             f"{n_multi} (hypothesis, cell) pairs have several optimal actions (up to {int(sizes.max())})",
             "Update (6) and the proofs of Lemma 2 and Theorem 2 assume it; Lemma 2 fails for update (10) with "
             "several optimal actions (claim 8)."),
        cond("update6", "noise normalised for update (6): gammahat + (m - 1) betahat = 1", noise.model,
             noise.model == "per_action" or m == 2, f"{noise.model} noise model with m = {m}",
             "Theorems 1-2 and Corollaries 1-2 are stated for update (6)."),
        cond("update10", "noise normalised for update (10): gammahat + betahat = 1", noise.model,
             noise.model == "aggregated" or m == 2, f"{noise.model} noise model with m = {m}",
             "Theorem 3 and Corollary 3 are about Algorithm 3, which uses update (10)."),
        cond("one_neighborly", "(X, H) is 1-neighborly (Definition 2)", k_nb, k_nb <= 1,
             f"the smallest k for which (X, H) is k-neighborly is {k_nb}",
             "Theorem 2's proof and Algorithm 1's pair query rest on 1-neighbours (Lemma 1 with k = 1)."),
        cond("c_star_below_one", "c* < 1 (coherence)", c, not full.any(), c_detail,
             "c* = 1 makes lambda = 0: Theorem 2 and Corollaries 1-3 then say nothing (claim 9)."),
        cond("hypotheses_below_cells", "|H| <= N - 1", K, K <= N - 1, f"|H| = {K}, N = {N}",
             "1-neighborly with c* < 1 forces |H| <= N - 1 (spanning-tree argument, claim 9), so Theorem 2 "
             "cannot apply to more hypotheses."),
        cond("condition7", "(7): betahat >= beta* and gammahat <= gamma* in every cell", float(np.min(bh - bs)),
             (bh >= bs).all() and (gh <= gs).all(),
             f"min_x (betahat - beta*) = {np.min(bh - bs):.6g}, max_x (gammahat - gamma*) = {np.max(gh - gs):.6g}",
             "The learner over-estimates the noise: the hypothesis of Theorems 1 and 3."),
        cond("betahat_above_alpha", "betahat(x) > alpha = sup_x beta*(x) in every cell", float(np.min(bh)),
             np.min(bh) > alpha, f"min_x betahat = {np.min(bh):.6g}, alpha = {alpha:.6g}",
             "A hypothesis of Theorem 2 and Corollaries 2-3; it fails for the exact noise model."),
        cond("betahat_below_gammahat", f"betahat < {threshold_name} in every cell (gammahat > betahat)",
             float(np.max(bh)), (bh < gh).all(), f"max_x betahat = {np.max(bh):.6g}, {threshold_name} = "
             f"{threshold:.6g}",
             "Lemma 2 needs it: beyond it eps < 0 and C_t is no supermartingale, though (7) allows it (claim 3)."),
        cond("epsilon_positive", "eps > 0 (eq. (9))", eps, eps > 0, eps_detail,
             "For an expert with beta* < 1/m, eps > 0 exactly when beta* < betahat < 1/m in every cell (or there "
             "is no noise at all); with eps <= 0, lambda <= 0 and the bounds are vacuous (claims 3-4)."),
        cond("prior_uniform", "the prior p_0 is uniform", float(np.max(hs.prior) - np.min(hs.prior)), uniform,
             "uniform: C_0 = |H| - 1" if uniform else
             f"p_0 ranges from {np.min(hs.prior):.6g} to {np.max(hs.prior):.6g}",
             "Under a uniform prior C_0 = |H| - 1 and the printed constant |H| is right (claim 5)."),
        cond("printed_constant", "C_0 = (1 - p_0(h*)) / p_0(h*) <= |H|", c0, c0 <= K,
             f"C_0 = {c0:.6g} {'<=' if c0 <= K else '>'} |H| = {K} ({h_text})",
             "The proof gives C_0 (1 - lambda)^t; the printed |H| (1 - lambda)^t follows only when C_0 <= |H| "
             "(claim 5)."),
    )


def _judge(spec, by_key, m, earlier):
    """The verdict on one statement; ``earlier`` holds the verdicts on the statements before it."""
    failing = tuple(k for k in spec.printed + spec.audit if not by_key[k].holds)
    conditions_hold = not failing
    reasons = [f"{by_key[k].label} fails: {by_key[k].detail}." for k in failing]
    gap = spec.gap
    if spec.rests_on is not None and not earlier[spec.rests_on[0]].applies:
        gap = spec.rests_on[1]
    if conditions_hold and gap is not None:
        reasons.append(gap[0].upper() + gap[1:] + ".")
    constant = ("|H|" if by_key["printed_constant"].holds else "C_0") if spec.bound else None
    return StatementReport(name=spec.name, title=spec.title, printed_hypotheses=spec.printed,
                           audit_requirements=spec.audit,
                           printed_hypotheses_hold=all(by_key[k].holds for k in spec.printed),
                           conditions_hold=conditions_hold, applies=conditions_hold and gap is None,
                           failing=failing, reasons=tuple(reasons), constant=constant, scope=spec.scope,
                           caveats=tuple(text for text, m_min in spec.caveats if m >= m_min))
