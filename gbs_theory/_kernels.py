"""Compiled kernels (numba) for the hot loops of exact MDP solution.

Kept apart so that importing gbs_theory does not compile anything; the first call
compiles (about a second) and the result is cached on disk.
"""

import numba as nb
import numpy as np

__all__ = ["policy_iteration_deterministic", "evaluate_functional_graph"]


@nb.njit(cache=True, nogil=True)
def evaluate_functional_graph(succ, r, gamma, V, state, stack):
    """Exact values of the Markov chain ``x -> succ[x]`` with rewards ``r``: ``V = r + gamma V[succ]``.

    Each state reaches a cycle ``c_0 -> ... -> c_{L-1} -> c_0``, whose values have the closed
    form ``V(c_0) = sum_j gamma^j r(c_j) / (1 - gamma^L)``; the tail states then follow by
    back-substitution. ``O(X)`` time. ``state`` and ``stack`` are scratch arrays of length X.
    """
    X = succ.shape[0]
    for x in range(X):
        state[x] = 0  # 0 unvisited, 1 on the current path, 2 done
    for start in range(X):
        if state[start] != 0:
            continue
        top = 0
        x = start
        while state[x] == 0:
            state[x] = 1
            stack[top] = x
            top += 1
            x = succ[x]
        if state[x] == 1:
            # x is on the current path: stack[pos:top] is a cycle starting at x.
            pos = top - 1
            while stack[pos] != x:
                pos -= 1
            acc = 0.0
            disc = 1.0
            for j in range(pos, top):
                acc += disc * r[stack[j]]
                disc *= gamma
            V[x] = acc / (1.0 - disc)
            state[x] = 2
            for j in range(top - 1, pos, -1):
                y = stack[j]
                V[y] = r[y] + gamma * V[succ[y]]
                state[y] = 2
            top = pos
        for j in range(top - 1, -1, -1):
            y = stack[j]
            V[y] = r[y] + gamma * V[succ[y]]
            state[y] = 2


@nb.njit(cache=True, parallel=True)
def policy_iteration_deterministic(next_state, R, gamma, tau, max_iter, Q, iters):
    """Policy iteration for each reward of ``R`` (K, X, A) on a deterministic MDP.

    Writes ``Q`` (K, X, A) and the number of improvement rounds per reward in ``iters``
    (``-1`` when it did not stabilise). An action is switched only when it beats the
    current one by more than ``tau[k]``.
    """
    K, X, A = R.shape
    for k in nb.prange(K):
        policy = np.empty(X, dtype=np.int64)
        succ = np.empty(X, dtype=np.int64)
        r = np.empty(X)
        V = np.empty(X)
        state = np.empty(X, dtype=np.int8)
        stack = np.empty(X, dtype=np.int64)
        for x in range(X):
            best = 0
            for a in range(1, A):
                if R[k, x, a] > R[k, x, best]:
                    best = a
            policy[x] = best
        n = 0
        while n < max_iter:
            for x in range(X):
                succ[x] = next_state[x, policy[x]]
                r[x] = R[k, x, policy[x]]
            evaluate_functional_graph(succ, r, gamma, V, state, stack)
            changed = False
            for x in range(X):
                best = policy[x]
                q_best = R[k, x, best] + gamma * V[next_state[x, best]]
                cur = q_best
                for a in range(A):
                    q = R[k, x, a] + gamma * V[next_state[x, a]]
                    if q > q_best:
                        best = a
                        q_best = q
                if q_best > cur + tau[k]:
                    policy[x] = best
                    changed = True
            n += 1
            if not changed:
                break
        # -1 marks a policy still changing after max_iter rounds; Q is then that of the
        # last policy evaluated.
        iters[k] = -1 if changed else n
        for x in range(X):
            for a in range(A):
                Q[k, x, a] = R[k, x, a] + gamma * V[next_state[x, a]]
