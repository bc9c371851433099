"""Finite Markov decision processes, validated once and immutable.

Axis order, used throughout gbs-theory: transitions ``P[a, x, y]`` (the probability of
moving from state ``x`` to state ``y`` under action ``a``), rewards ``r[k, x]`` or
``r[k, x, a]`` for a batch of ``K`` reward functions (paper, Section 2;
``../shared/theory.md``, Section 1).
"""

import numbers

import numpy as np
import scipy.sparse as sp

from ._validation import check_array, check_finite, check_scalar, fail

__all__ = ["FiniteMDP"]

_OWNER = "FiniteMDP"


class FiniteMDP:
    """A finite MDP ``(X, A, P, gamma)`` without its reward.

    Parameters
    ----------
    P : array_like of shape (A, X, X), or sequence of A scipy.sparse matrices of shape (X, X)
        Transition probabilities ``P[a, x, y]``. Every row ``P[a, x, :]`` must be a
        probability distribution.
    gamma : float
        Discount factor, ``0 <= gamma < 1``.
    atol : float, default 1e-10
        Tolerance on the row sums: ``|sum_y P[a, x, y] - 1| <= atol``.

    Attributes
    ----------
    n_states, n_actions : int
        ``|X|`` and ``|A|``.
    gamma : float
        Discount factor.
    next_state : ndarray of shape (X, A), dtype int64, or None
        For a deterministic MDP (every row of ``P`` puts mass 1 on one state), the successor
        ``y`` of ``(x, a)``; ``None`` otherwise. Solvers use it for exact, linear-time
        policy evaluation.
    is_sparse : bool
        Whether ``P`` is held as one sparse matrix per action.

    Raises
    ------
    InvalidInputError
        If ``P`` has the wrong shape, a negative or non-finite entry, a row that does not
        sum to 1 within ``atol``, or if ``gamma`` is outside ``[0, 1)``.

    Examples
    --------
    >>> import numpy as np
    >>> mdp = FiniteMDP.from_next_state(np.array([[0, 1], [0, 1]]), gamma=0.9)
    >>> mdp.n_states, mdp.n_actions, mdp.is_deterministic
    (2, 2, True)
    """

    __slots__ = ("_P", "_gamma", "_next_state", "_n_states", "_n_actions", "_frozen")

    def __init__(self, P, gamma, *, atol=1e-10):
        gamma = check_scalar(gamma, "gamma", _OWNER, low=0.0, high=1.0, high_inclusive=False)
        atol = check_scalar(atol, "atol", _OWNER, low=0.0)
        if sp.issparse(P) or (isinstance(P, (list, tuple)) and P and sp.issparse(P[0])):
            mats = _clean_sparse(P)
            n_actions, n_states = len(mats), mats[0].shape[0]
            _check_stochastic_sparse(mats, atol)
            next_state = _deterministic_successors_sparse(mats)
            self._P = tuple(mats)
        else:
            P = check_array(P, "P", _OWNER, ndim=3)
            n_actions, n_states, n_cols = P.shape
            if n_actions == 0 or n_states == 0 or n_cols != n_states:
                fail("P", _OWNER, "have shape (A, X, X) with A >= 1 and X >= 1", f"shape {P.shape}")
            check_finite(P, "P", _OWNER)
            _check_stochastic_dense(P, atol)
            P = P.copy()
            P.setflags(write=False)
            next_state = _deterministic_successors_dense(P)
            self._P = P
        if next_state is not None:
            next_state.setflags(write=False)
        self._next_state = next_state
        self._gamma = gamma
        self._n_states = int(n_states)
        self._n_actions = int(n_actions)
        self._frozen = True

    @classmethod
    def from_next_state(cls, next_state, gamma):
        """Build a deterministic MDP from its successor table.

        Parameters
        ----------
        next_state : array_like of int, shape (X, A)
            ``next_state[x, a]`` is the state reached from ``x`` under ``a``.
        gamma : float
            Discount factor, ``0 <= gamma < 1``.

        Returns
        -------
        FiniteMDP
            With ``P[a]`` held as a sparse permutation-like matrix per action.
        """
        owner = "FiniteMDP.from_next_state"
        arr = np.asarray(next_state)
        if arr.ndim != 2 or arr.shape[0] == 0 or arr.shape[1] == 0:
            fail("next_state", owner, "have shape (X, A) with X >= 1 and A >= 1", f"shape {arr.shape}")
        if not np.issubdtype(arr.dtype, np.integer):
            fail("next_state", owner, "contain integers", f"dtype {arr.dtype}")
        n_states, n_actions = arr.shape
        if arr.min() < 0 or arr.max() >= n_states:
            bad = tuple(int(i) for i in np.argwhere((arr < 0) | (arr >= n_states))[0])
            fail("next_state", owner, f"contain states in range(0, {n_states})",
                 f"{int(arr[bad])} at index {bad}")
        rows = np.arange(n_states)
        ones = np.ones(n_states)
        mats = [sp.csr_array((ones, (rows, arr[:, a])), shape=(n_states, n_states)) for a in range(n_actions)]
        return cls(mats, gamma)

    def __setattr__(self, name, value):
        if getattr(self, "_frozen", False):
            raise AttributeError("FiniteMDP is immutable")
        object.__setattr__(self, name, value)

    @property
    def P(self):
        """The transitions: a read-only ndarray ``(A, X, X)``, or a tuple of ``A`` sparse ``(X, X)`` arrays."""
        return self._P

    @property
    def gamma(self):
        return self._gamma

    @property
    def n_states(self):
        return self._n_states

    @property
    def n_actions(self):
        return self._n_actions

    @property
    def next_state(self):
        return self._next_state

    @property
    def is_deterministic(self):
        return self._next_state is not None

    @property
    def is_sparse(self):
        return isinstance(self._P, tuple)

    def dense_transitions(self):
        """Return ``P`` as a dense array of shape ``(A, X, X)`` (a copy for sparse MDPs)."""
        if self.is_sparse:
            return np.stack([m.toarray() for m in self._P])
        return self._P

    def __repr__(self):
        kind = "deterministic" if self.is_deterministic else "stochastic"
        return (f"FiniteMDP(n_states={self.n_states}, n_actions={self.n_actions}, "
                f"gamma={self.gamma}, {kind}, {'sparse' if self.is_sparse else 'dense'})")


def _clean_sparse(P):
    mats = [P] if sp.issparse(P) else list(P)
    if not all(sp.issparse(m) for m in mats):
        fail("P", _OWNER, "be a dense (A, X, X) array or a sequence of scipy.sparse matrices only",
             "a sequence mixing sparse and dense entries")
    out = []
    for a, m in enumerate(mats):
        m = sp.csr_array(m, dtype=np.float64)
        if m.ndim != 2 or m.shape[0] != m.shape[1] or m.shape[0] == 0:
            fail(f"P[{a}]", _OWNER, "be a square (X, X) matrix with X >= 1", f"shape {m.shape}")
        if m.shape != (mats[0].shape[0],) * 2:
            fail(f"P[{a}]", _OWNER, f"have the shape of P[0], {mats[0].shape}", f"shape {m.shape}")
        m.sum_duplicates()
        m.eliminate_zeros()
        check_finite(m.data, f"P[{a}]", _OWNER)
        out.append(m)
    return out


def _check_stochastic_dense(P, atol):
    if (P < 0).any():
        a, x, y = (int(i) for i in np.argwhere(P < 0)[0])
        fail("P", _OWNER, "have non-negative entries", f"P[{a}, {x}, {y}] = {float(P[a, x, y])!r}")
    sums = P.sum(axis=2)
    bad = np.abs(sums - 1.0) > atol
    if bad.any():
        a, x = (int(i) for i in np.argwhere(bad)[0])
        fail("P", _OWNER, f"have rows summing to 1 (within atol={atol}); normalise each P[a, x, :]",
             f"sum(P[{a}, {x}, :]) = {float(sums[a, x])!r}")


def _check_stochastic_sparse(mats, atol):
    for a, m in enumerate(mats):
        if (m.data < 0).any():
            coo = m.tocoo()
            j = int(np.argmax(coo.data < 0))
            fail("P", _OWNER, "have non-negative entries",
                 f"P[{a}][{int(coo.row[j])}, {int(coo.col[j])}] = {float(coo.data[j])!r}")
        sums = np.asarray(m.sum(axis=1)).ravel()
        bad = np.abs(sums - 1.0) > atol
        if bad.any():
            x = int(np.argmax(bad))
            fail("P", _OWNER, f"have rows summing to 1 (within atol={atol}); normalise each P[a][x, :]",
                 f"sum(P[{a}][{x}, :]) = {float(sums[x])!r}")


def _deterministic_successors_dense(P):
    if not (np.all(np.count_nonzero(P, axis=2) == 1) and np.all(P.max(axis=2) == 1.0)):
        return None
    return np.ascontiguousarray(P.argmax(axis=2).T.astype(np.int64))


def _deterministic_successors_sparse(mats):
    n = mats[0].shape[0]
    cols = []
    for m in mats:
        if m.nnz != n or not np.all(np.diff(m.indptr) == 1) or not np.all(m.data == 1.0):
            return None
        cols.append(m.indices.astype(np.int64))
    return np.ascontiguousarray(np.stack(cols, axis=1))
