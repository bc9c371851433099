"""Random tiny instances with rational data, for the random search and for hypothesis shrinking.

Sign tables go through :class:`gbs_theory.hypotheses.HypothesisSpace` so that every
instance is canonical (duplicate hypotheses merged, the coarsest partition into cells).
Priors and noise values are rationals with small denominators, so the float search and
the exact re-verification evaluate the same instance.

Noise regions (``m = |A|``, per-action model, ``gammahat = 1 - (m - 1) betahat``):

* ``"printed"``: condition (7) as printed, ``beta* <= betahat``, up to ``1/(m - 1)``;
* ``"repaired"``: ``beta* <= betahat <= 1/m`` (claim 3);
* ``"informative"``: ``beta* <= betahat < 1/m`` (the update moves the posterior);
* ``"strict"``: ``beta* < betahat < 1/m`` (Theorem 2 with a positive epsilon);
* ``"exact"``: ``betahat = beta*`` (claim 4);
* ``"below"``: ``betahat < beta*``;
* ``"above"``: ``1/m < betahat < 1/(m - 1)``;
* ``"flat"``: ``betahat = 1/m`` (``gammahat = betahat``: the update does nothing).

For the aggregated model (eq. 10) the same regions apply with ``m = 2`` (answers are
only "in A*" or not).
"""

from fractions import Fraction

import numpy as np
from hypothesis import assume
from hypothesis import strategies as st

from gbs_theory.hypotheses import HypothesisSpace
from gbs_theory.noise import NoiseModel

from .exact import Instance

__all__ = ["REGIONS", "DENOMINATOR", "C_HATS", "canonical_signs", "random_signs", "random_prior", "beta_ranges",
           "random_betas", "noise_values", "random_instance", "instances", "to_space", "to_noise"]

#: The noise regions an instance can be drawn from (see :func:`beta_ranges`).
REGIONS = ("printed", "repaired", "informative", "strict", "exact", "below", "above", "flat")
#: The noise levels ``beta*``, ``betahat`` drawn are multiples of ``1 / DENOMINATOR``.
DENOMINATOR = 60
C_HATS = (Fraction(0), Fraction(1, 5), Fraction(1, 2), Fraction(4, 5))
"""The thresholds ``chat`` of Algorithm 3 that Theorem 3 and Corollary 3 are checked with."""


def canonical_signs(signs):
    """The table merged as :meth:`HypothesisSpace.from_signs` merges it, as nested tuples (K, N, A).

    Identical hypotheses are merged, then identical cells, both in order of first
    appearance (the library's order; a test checks the two agree). Written out here
    because the search builds many thousands of tiny tables.
    """
    rows = list(dict.fromkeys(tuple(tuple(int(v) for v in row) for row in h) for h in np.asarray(signs)))
    cells = list(dict.fromkeys(tuple(h[x] for h in rows) for x in range(len(rows[0]))))
    return tuple(tuple(cell[k] for cell in cells) for k in range(len(rows)))


def random_signs(rng, *, K=(2, 5), N=(2, 4), A=(2, 3), assumption1=True):
    """A random canonical table with ``K`` hypotheses (>= 2 after merging), in the given ranges."""
    while True:
        k, n, m = (int(rng.integers(lo, hi + 1)) for lo, hi in (K, N, A))
        best = rng.integers(0, m, size=(k, n))
        sets = np.zeros((k, n, m), dtype=bool)
        np.put_along_axis(sets, best[:, :, None], True, axis=2)
        if not assumption1:
            sets |= rng.random((k, n, m)) < 0.3
        signs = canonical_signs(np.where(sets, 1, -1))
        if len(signs) >= 2:
            return signs


def random_prior(rng, K, kind="random", at=None):
    """A rational prior.

    ``"uniform"``; ``"random"`` (weights 1..9); ``"tied"`` (weights 1..4, so that ties in W
    and A* are frequent); ``"skewed"`` (weights 1..9 and a tiny mass at index ``at``, or at
    a random index).
    """
    if kind == "uniform":
        return tuple(Fraction(1, K) for _ in range(K))
    w = [Fraction(int(v)) for v in rng.integers(1, 5 if kind == "tied" else 10, size=K)]
    if kind == "skewed":
        w[int(rng.integers(K)) if at is None else at] = Fraction(1, 10 ** int(rng.integers(2, 7)))
    s = sum(w)
    return tuple(v / s for v in w)


def noise_values(bs, bh, m, model="per_action"):
    """``(gamma*, beta*, gammahat, betahat)`` from the two betas."""
    mm = m if model == "per_action" else 2
    return (1 - (mm - 1) * bs, bs, 1 - (mm - 1) * bh, bh)


def beta_ranges(region, m):
    """The integer ranges of ``(beta*, betahat)`` in units of 1/DENOMINATOR for ``region``.

    Returns ``(bs_range, bh_range)``: ``bs_range = (lo, hi)`` inclusive, and
    ``bh_range(bs) = (lo, hi)`` inclusive, which depends on the drawn ``beta*``.

    Examples
    --------
    >>> bs_range, bh_range = beta_ranges("strict", 2)  # in 60ths: beta* < betahat < 1/2
    >>> bs_range, bh_range(6)
    ((0, 28), (7, 29))
    """
    D = DENOMINATOR
    top = D // m                       # betahat = 1/m
    cap = D // (m - 1)                 # betahat = 1/(m-1), gammahat = 0
    if region == "below":
        return (2, top - 1), lambda bs: (1, bs - 1)
    if region == "exact":
        return (0, top - 2), lambda bs: (max(bs, 1), max(bs, 1))
    lo_hi = {"printed": lambda bs: (bs, cap - 1), "repaired": lambda bs: (bs, top),
             "informative": lambda bs: (bs, top - 1), "strict": lambda bs: (bs + 1, top - 1),
             "above": lambda bs: (top + 1, cap - 1), "flat": lambda bs: (top, top)}[region]
    return (0, top - 2), lambda bs: (max(lo_hi(bs)[0], 1), lo_hi(bs)[1])


def _betas(draw_int, region, m):
    """``(beta*, betahat)`` with ``draw_int(lo, hi)`` choosing each integer (exact region: beta* = betahat)."""
    bs_range, bh_range = beta_ranges(region, m)
    bs = draw_int(*bs_range)
    bh = draw_int(*bh_range(bs))
    if region == "exact":
        bs = bh
    return Fraction(bs, DENOMINATOR), Fraction(bh, DENOMINATOR)


def random_betas(rng, region, m):
    """Draw ``(beta*, betahat)`` as multiples of 1/DENOMINATOR in ``region``."""
    return _betas(lambda lo, hi: int(rng.integers(lo, hi + 1)), region, m)


def random_instance(rng, *, region="repaired", prior="random", model="per_action", **sign_kwargs):
    """A random :class:`Instance` with rational prior and noise in ``region``.

    Examples
    --------
    >>> import numpy as np
    >>> inst = random_instance(np.random.default_rng(0), region="repaired")
    >>> inst.K >= 2, inst.beta_star <= inst.beta_hat <= Fraction(1, inst.A)
    (True, True)
    """
    signs = random_signs(rng, **sign_kwargs)
    K, m = len(signs), len(signs[0][0])
    bs, bh = random_betas(rng, region, m if model == "per_action" else 2)
    return Instance(signs=signs, prior=random_prior(rng, K, prior), true=int(rng.integers(K)),
                    **dict(zip(("gamma_star", "beta_star", "gamma_hat", "beta_hat"),
                               noise_values(bs, bh, m, model))), model=model)


@st.composite
def instances(draw, *, region="repaired", model="per_action", assumption1=True, max_K=4, max_N=4,
              max_A=3, min_A=2, prior="random"):
    """Hypothesis strategy of instances (shrinks toward few hypotheses, cells and actions, and small betas).

    Every choice is drawn from hypothesis itself (no numpy seed inside), so shrinking works
    on every part of the instance.
    """
    K = draw(st.integers(2, max_K))
    N = draw(st.integers(1, max_N))
    A = draw(st.integers(min_A, max_A))
    best = draw(st.lists(st.lists(st.integers(0, A - 1), min_size=N, max_size=N), min_size=K, max_size=K))
    sets = np.zeros((K, N, A), dtype=bool)
    np.put_along_axis(sets, np.array(best)[:, :, None], True, axis=2)
    if not assumption1:
        extra = draw(st.lists(st.booleans(), min_size=K * N * A, max_size=K * N * A))
        sets |= np.array(extra).reshape(K, N, A)
    signs = canonical_signs(np.where(sets, 1, -1))
    assume(len(signs) >= 2)
    k = len(signs)
    if prior == "uniform":
        p = tuple(Fraction(1, k) for _ in range(k))
    else:
        w = draw(st.lists(st.integers(1, 9), min_size=k, max_size=k))
        p = tuple(Fraction(v, sum(w)) for v in w)
    bs, bh = _betas(lambda lo, hi: draw(st.integers(lo, hi)), region, A if model == "per_action" else 2)
    return Instance(signs=signs, prior=p, true=draw(st.integers(0, k - 1)),
                    **dict(zip(("gamma_star", "beta_star", "gamma_hat", "beta_hat"), noise_values(bs, bh, A, model))),
                    model=model)


def to_space(signs, prior=None):
    """The library's :class:`HypothesisSpace` of a canonical table (one state per cell)."""
    return HypothesisSpace.from_signs(np.array(signs, dtype=np.int8),
                                      None if prior is None else [float(v) for v in prior])


def to_noise(inst):
    """The library's :class:`NoiseModel` of an instance."""
    if inst.model == "per_action":
        return NoiseModel.per_action(beta_star=float(inst.beta_star), n_actions=inst.A, beta_hat=float(inst.beta_hat))
    return NoiseModel.aggregated(gamma_star=float(inst.gamma_star), gamma_hat=float(inst.gamma_hat),
                                 n_actions=inst.A)
