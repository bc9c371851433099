"""The expert's true noise and the learner's estimate of it.

Two noise models appear in the paper (``../shared/theory.md``, Sections 1 and 3):

* ``"per_action"``, the perturbed expert of eq. (2) with update (6): in state ``x`` each
  optimal action has probability ``gamma(x)`` and each other action ``beta(x)``. Under
  Assumption 1 this needs ``gamma + (m - 1) beta = 1``.
* ``"aggregated"``, update (10): the expert answers *some* optimal action with total
  probability ``gamma(x)`` and some non-optimal one with ``beta(x) = 1 - gamma(x)``.

For two actions the two coincide. The paper's experiments (``gamma* = .9``, ``beta* = .1``
with 4, 5 or 10 actions) only make sense as the aggregated model (claim 12).

Noise values are scalars or arrays indexed by cell (the unit a learner queries); the
paper's statements use constant noise, and so does every default here.
"""

from dataclasses import dataclass

import numpy as np

from ._validation import check_array, check_finite, fail

__all__ = ["NoiseModel"]

_MODELS = ("per_action", "aggregated")


def _as_probability(value, name, owner):
    a = check_array(value, name, owner, ndim=(0, 1))
    check_finite(a, name, owner)
    if ((a < 0) | (a > 1)).any():
        fail(name, owner, "lie in [0, 1]", repr(float(a.min() if (a < 0).any() else a.max())))
    if a.ndim == 0:
        return float(a)
    a = a.copy()
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class NoiseModel:
    """The expert's noise (``gamma_star``, ``beta_star``) and the learner's (``gamma_hat``, ``beta_hat``).

    Parameters
    ----------
    gamma_star, beta_star : float or array_like of shape (N,)
        True probabilities of eq. (2) (``"per_action"``) or of eq. (10) (``"aggregated"``).
    gamma_hat, beta_hat : float or array_like of shape (N,), optional
        The learner's estimates used in update (6) or (10); default to the true values
        (the exact noise model of the paper's experiments).
    n_actions : int, optional
        ``m = |A|``; required by the ``"per_action"`` model, whose normalisation
        ``gamma + (m - 1) beta = 1`` it checks.
    model : {"per_action", "aggregated"}
    atol : float
        Tolerance of the normalisation checks.

    Raises
    ------
    InvalidInputError
        If a value is not a probability or breaks its model's normalisation.

    Examples
    --------
    >>> NoiseModel.per_action(beta_star=0.1, n_actions=2).gamma_star
    0.9
    """

    gamma_star: object
    beta_star: object
    gamma_hat: object = None
    beta_hat: object = None
    n_actions: int = None
    model: str = "per_action"
    atol: float = 1e-9

    def __post_init__(self):
        owner = "NoiseModel"
        if self.model not in _MODELS:
            fail("model", owner, f"be one of {_MODELS}", repr(self.model))
        gs = _as_probability(self.gamma_star, "gamma_star", owner)
        bs = _as_probability(self.beta_star, "beta_star", owner)
        gh = gs if self.gamma_hat is None else _as_probability(self.gamma_hat, "gamma_hat", owner)
        bh = bs if self.beta_hat is None else _as_probability(self.beta_hat, "beta_hat", owner)
        object.__setattr__(self, "gamma_star", gs)
        object.__setattr__(self, "beta_star", bs)
        object.__setattr__(self, "gamma_hat", gh)
        object.__setattr__(self, "beta_hat", bh)
        if self.model == "per_action":
            if self.n_actions is None or isinstance(self.n_actions, bool) or int(self.n_actions) != self.n_actions \
                    or self.n_actions < 2:
                fail("n_actions", owner, "be an integer >= 2 for the per_action model", repr(self.n_actions))
            m = int(self.n_actions)
            object.__setattr__(self, "n_actions", m)
            for g, b, which in ((gs, bs, "star"), (gh, bh, "hat")):
                total = np.asarray(g) + (m - 1) * np.asarray(b)
                if np.any(np.abs(total - 1) > self.atol):
                    fail(f"gamma_{which}, beta_{which}", owner,
                         f"satisfy gamma + (m - 1) * beta = 1 with m = {m} (eq. 6); use "
                         f"NoiseModel.per_action(beta, n_actions) or model='aggregated' (eq. 10)",
                         f"gamma + (m - 1) * beta = {float(np.max(total))!r}")
        else:
            for g, b, which in ((gs, bs, "star"), (gh, bh, "hat")):
                total = np.asarray(g) + np.asarray(b)
                if np.any(np.abs(total - 1) > self.atol):
                    fail(f"gamma_{which}, beta_{which}", owner,
                         "satisfy gamma + beta = 1 in the aggregated model (eq. 10)",
                         f"gamma + beta = {float(np.max(total))!r}")

    @classmethod
    def per_action(cls, beta_star, n_actions, beta_hat=None):
        """The per-action model of eqs. (2) and (6), with ``gamma = 1 - (m - 1) beta``."""
        m = n_actions
        bs = np.asarray(beta_star, dtype=float)
        bh = bs if beta_hat is None else np.asarray(beta_hat, dtype=float)
        return cls(gamma_star=_scalar_or(1 - (m - 1) * bs), beta_star=_scalar_or(bs),
                   gamma_hat=_scalar_or(1 - (m - 1) * bh), beta_hat=_scalar_or(bh),
                   n_actions=m, model="per_action")

    @classmethod
    def aggregated(cls, gamma_star, gamma_hat=None, n_actions=None):
        """The aggregated model of eq. (10), with ``beta = 1 - gamma``."""
        gs = np.asarray(gamma_star, dtype=float)
        gh = gs if gamma_hat is None else np.asarray(gamma_hat, dtype=float)
        return cls(gamma_star=_scalar_or(gs), beta_star=_scalar_or(1 - gs), gamma_hat=_scalar_or(gh),
                   beta_hat=_scalar_or(1 - gh), n_actions=n_actions, model="aggregated")

    @property
    def alpha(self):
        """The noise level ``alpha = sup_x beta*(x)`` (Theorem 2)."""
        return float(np.max(self.beta_star))

    @property
    def is_exact(self):
        """Whether the learner's estimates equal the true values (``betahat = beta*``)."""
        return bool(np.array_equal(self.beta_hat, self.beta_star) and np.array_equal(self.gamma_hat, self.gamma_star))

    def at(self, cell):
        """The four values ``(gamma_star, beta_star, gamma_hat, beta_hat)`` at ``cell``, as floats."""
        return tuple(float(v if np.ndim(v) == 0 else v[cell])
                     for v in (self.gamma_star, self.beta_star, self.gamma_hat, self.beta_hat))


def _scalar_or(a):
    a = np.asarray(a, dtype=float)
    return float(a) if a.ndim == 0 else a
