"""The baseline of the hypothesis-space benchmarks: plain value iteration, one reward at a time.

:func:`compare_with_per_reward_loop` times what a domain does between its reward sample and
its :class:`~gbs_theory.hypotheses.HypothesisSpace` (:func:`~gbs_theory.solve.solve_optimal_sets`
and the partition) against the loop a user would write: for each of the K rewards, numpy value
iteration until ``max |V_new - V| < 1e-8`` (an index gather per sweep for a deterministic MDP,
a sparse matrix product for a stochastic one), then :func:`~gbs_theory.solve.optimal_action_sets`
and the same partition. Both run on all K rewards, nothing is extrapolated.
"""

import numpy as np
import scipy.sparse as sp
from _timing import load_line, ratio_line, timed

from gbs_theory.hypotheses import HypothesisSpace
from gbs_theory.solve import as_state_action_rewards, optimal_action_sets, solve_optimal_sets


def value_iteration_one(next_state, r, gamma, tol=1e-8):
    """Plain value iteration for one state-action reward ``r`` (X, A) of a deterministic MDP; (Q, sweeps).

    Arrays are laid out action-major, (A, X), so that the max over actions runs over the
    leading axis: the fast way to write this loop in numpy (with the (X, A) layout the
    reduction over the short last axis makes it about 4x slower still).
    """
    r_t, next_t = np.ascontiguousarray(r.T), np.ascontiguousarray(next_state.T)
    V = np.zeros(r.shape[0])
    sweeps = 0
    while True:
        V_new = (r_t + gamma * V[next_t]).max(axis=0)
        sweeps += 1
        if np.abs(V_new - V).max() < tol:
            return r + gamma * V_new[next_state], sweeps
        V = V_new


def value_iteration_stochastic(stacked, r, gamma, tol=1e-8):
    """Plain value iteration for one reward ``r`` (X, A) with ``stacked`` = the ``P[a]`` stacked, (A * X, X)."""
    X, A = r.shape
    r_t = np.ascontiguousarray(r.T).ravel()
    V = np.zeros(X)
    sweeps = 0
    while True:
        Q = r_t + gamma * (stacked @ V)
        V_new = Q.reshape(A, X).max(axis=0)
        sweeps += 1
        if np.abs(V_new - V).max() < tol:
            return (r_t + gamma * (stacked @ V_new)).reshape(A, X).T, sweeps
        V = V_new


def per_reward_loop(mdp, rewards):
    """Optimal sets (K, X, A) by value iteration one reward at a time, and the sweeps (K,) each took."""
    R = as_state_action_rewards(mdp, rewards, owner="per_reward_loop")
    if mdp.is_deterministic:
        solved = [value_iteration_one(mdp.next_state, r, mdp.gamma) for r in R]
    else:
        stacked = sp.vstack(mdp.P, format="csr")
        solved = [value_iteration_stochastic(stacked, r, mdp.gamma) for r in R]
    return optimal_action_sets(np.stack([q for q, _ in solved])), np.array([s for _, s in solved])


def compare_with_per_reward_loop(mdp, rewards, prior, repeats):
    """Print the timings of solve + partition and of the per-reward loop + partition, on all K rewards.

    Returns the two :class:`~_timing.Timing` objects (code, baseline).
    """
    def ours():
        sets = solve_optimal_sets(mdp, rewards)
        return sets, HypothesisSpace.from_optimal_sets(sets, prior)

    def baseline():
        sets, sweeps = per_reward_loop(mdp, rewards)
        return sets, sweeps, HypothesisSpace.from_optimal_sets(sets, prior)

    print(f"  {load_line()}")
    new = timed("solve_optimal_sets + partition", ours, repeats, warmup=1)  # compile for these arrays' layout
    old = timed("per-reward numpy value iteration to 1e-8 + partition", baseline, repeats)
    sets, hs = new.result
    base_sets, sweeps, base_hs = old.result
    agree = float((base_sets == sets).all(axis=2).mean())
    print(f"  {new.line(f'K = {len(rewards)} rewards')}")
    print(f"  {old.line(f'all {len(rewards)} rewards, {sweeps.min()}-{sweeps.max()} sweeps each')}")
    print(f"  the loop's optimal sets agree with the exact ones on {100 * agree:.3f}% of (reward, state) pairs; "
          f"partitions: {base_hs.n_hypotheses} hypotheses x {base_hs.n_cells} cells against "
          f"{hs.n_hypotheses} x {hs.n_cells}")
    print(f"  {ratio_line(new, old)}")
    print(f"  {load_line()}")
    return new, old
