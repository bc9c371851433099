"""The reward sample ``R_rho`` and its sparsity prior, shared by the paper's domains.

The paper (Section 4.1) says only: "GBS-IRL is initialized with a set R_rho of 500
independently generated random rewards. This set always includes the correct reward, r*,
and the remaining rewards are built to have similar range and sparsity as that of r*.
The prior probabilities, p_0(r), are proportional to the level of sparsity of each reward
r." (docs/theory/setting.md: ``p_0(r_k) = rho(r_k) / sum_i rho(r_i)``.)

How :func:`sample_rewards` reads it, for a true reward with ``n`` entries (``n = X`` for a
state reward ``r(x)``, ``n = X * A`` for a state-action reward ``r(x, a)``) of which
``n*`` are non-zero:

1. **Sparsity.** Each of the other rewards gets ``n_k`` non-zero entries, ``n_k`` an
   integer drawn uniformly from ``[ceil(n* / f), min(n, floor(f * n*))]`` with
   ``f = sparsity_factor`` (default 2): its number of non-zero entries is within a
   factor ``f`` of r*'s.
2. **Support.** The ``n_k`` entries are chosen uniformly without replacement among the
   ``n`` entries (no structure: a state-action reward may pay one action and not another).
3. **Range.** Their values are drawn with replacement from r*'s own non-zero values, so
   every reward has r*'s range, signs and value distribution. (A one-hot r*, like the
   trap world's, gives one- or two-hot rewards of the same value.)
4. **r* itself** is put at a uniformly random row, so that nothing may rely on its place.
5. **Prior.** ``rho(r) = (z(r) + 1) / (n + 1)``, with ``z(r)`` the number of zero entries:
   the fraction of zero entries with one pseudo-count, so that a dense reward keeps a
   positive (if small) mass. Sparser rewards get more prior, and some sampled rewards
   get more than r* (as the paper remarks).

All randomness comes from the ``rng`` passed in.
"""

import math
import numbers
from dataclasses import dataclass

import numpy as np

from .._rng import as_generator
from .._validation import check_array, check_finite, check_scalar, fail

__all__ = ["RewardSample", "sample_rewards", "sparsity_level"]


@dataclass(frozen=True, eq=False)
class RewardSample:
    """A reward sample containing the true reward, with its sparsity prior.

    Attributes
    ----------
    rewards : ndarray of float64, shape (K, X) or (K, X, A)
        The sample ``R_rho``; ``rewards[true_index]`` is r*.
    prior : ndarray of float64, shape (K,)
        ``p_0(r_k)``, proportional to :func:`sparsity_level`; sums to 1.
    true_index : int
        Row of r* in ``rewards``.

    Examples
    --------
    >>> s = sample_rewards([0.0, 0.0, 1.0], n_rewards=4, rng=0)
    >>> s.rewards.shape, s.true_index in range(4), round(float(s.prior.sum()), 6)
    ((4, 3), True, 1.0)
    """

    rewards: np.ndarray
    prior: np.ndarray
    true_index: int


def sparsity_level(rewards):
    """The sparsity ``rho(r) = (z(r) + 1) / (n + 1)`` of each reward of a batch.

    Parameters
    ----------
    rewards : array_like of shape (K, ...)
        ``K`` rewards of ``n`` entries each (any trailing shape).

    Returns
    -------
    ndarray of float64, shape (K,)
        ``z(r)`` is the number of zero entries of ``r``; values lie in ``(0, 1]``.

    Examples
    --------
    >>> sparsity_level([[0.0, 0.0, 1.0], [1.0, 2.0, 3.0]]).tolist()
    [0.75, 0.25]
    """
    r = np.asarray(rewards)
    flat = r.reshape(r.shape[0], -1)
    return ((flat == 0).sum(axis=1) + 1.0) / (flat.shape[1] + 1.0)


def sample_rewards(true_reward, n_rewards=500, *, rng=None, sparsity_factor=2.0):
    """Sample ``n_rewards`` rewards, r* among them, with similar range and sparsity to r*.

    See the module docstring for the exact procedure (Section 4.1 of the paper).

    Parameters
    ----------
    true_reward : array_like of shape (X,) or (X, A)
        The expert's reward r*; it needs at least one non-zero entry.
    n_rewards : int, default 500
        ``K``, the size of the sample including r*.
    rng : seed or numpy.random.Generator, optional
    sparsity_factor : float, default 2.0
        ``f >= 1``: each sampled reward has between ``n*/f`` and ``f * n*`` non-zero
        entries, ``n*`` being r*'s.

    Returns
    -------
    RewardSample

    Raises
    ------
    InvalidInputError
        If ``true_reward`` is not a finite 1-D or 2-D array with a non-zero entry, or
        ``n_rewards < 1`` or ``sparsity_factor < 1``.

    Examples
    --------
    >>> s = sample_rewards([0.0, 0.0, 0.0, 1.0], n_rewards=3, rng=0)
    >>> s.rewards.shape, bool((s.rewards[s.true_index] == [0, 0, 0, 1]).all())
    ((3, 4), True)
    """
    owner = "sample_rewards"
    r_star = check_array(true_reward, "true_reward", owner, ndim=(1, 2))
    check_finite(r_star, "true_reward", owner)
    K = check_scalar(n_rewards, "n_rewards", owner, kind=numbers.Integral, low=1)
    f = check_scalar(sparsity_factor, "sparsity_factor", owner, low=1.0)
    values = r_star[r_star != 0]
    if values.size == 0:
        fail("true_reward", owner, "have at least one non-zero entry (its range and sparsity are sampled)",
             "an all-zero reward")
    gen = as_generator(rng)
    n, n_star = r_star.size, values.size
    low, high = math.ceil(n_star / f), min(n, math.floor(f * n_star))
    true_index = int(gen.integers(K))
    rewards = np.zeros((K, n))
    nnz = np.empty(K)
    for k, row in enumerate(rewards):
        if k == true_index:
            row[:] = r_star.ravel()
            nnz[k] = n_star
            continue
        m = int(gen.integers(low, high + 1))
        if 2 * m > n:  # the same uniform support, drawn as its (smaller) complement
            row[:] = values[gen.integers(n_star, size=n)]
            row[gen.choice(n, size=n - m, replace=False, shuffle=False)] = 0.0
        else:
            row[gen.choice(n, size=m, replace=False, shuffle=False)] = values[gen.integers(n_star, size=m)]
        nnz[k] = m
    rho = (n - nnz + 1.0) / (n + 1.0)  # sparsity_level(rewards), from the counts drawn
    return RewardSample(rewards=rewards.reshape((K,) + r_star.shape), prior=rho / rho.sum(), true_index=true_index)
