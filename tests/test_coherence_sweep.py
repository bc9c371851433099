"""c* on the domains of :mod:`gbs_theory.domains`, seed after seed, against an independent LP.

The reference solves the coherence LP of each action (docs/theory/setting.md, coherence)
in its maximiser's form, ``max v  s.t.  q^T M_a >= v 1, 1^T q = 1, q >= 0`` (the dual of
``min t  s.t.  M_a mu <= t 1, 1^T mu = 1, mu >= 0``, same value; HiGHS's dual simplex is
about twice as fast on it when N >> K), with HiGHS through :func:`scipy.optimize.linprog`
on the whole, unreduced ``M_a``: no reduction, no double oracle, no shortcut, and nothing
shared with :mod:`gbs_theory.coherence`.
"""

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.optimize import linprog

from gbs_theory.coherence import coherence
from gbs_theory.domains import DOMAINS, puddle_world

TOL = 1e-6
SEEDS = range(20)
# The driver domain has 16,875 cells: the reference alone takes about 20 s of CPU per
# action (100 s per seed), so the sweep runs it on two seeds only.
DRIVER_SEEDS = range(2)
PUDDLE_SIZES = (5, 10, 30)


def highs_values(hs):
    """``c_a`` for every action of ``hs``, each from HiGHS on the unreduced maximiser's LP."""
    values = []
    for a in range(hs.n_actions):
        M = hs.signs[:, :, a].astype(np.float64)
        K, N = M.shape
        # Variables (q, v); minimise -v subject to v - (q^T M)_i <= 0 for every cell i.
        A_ub = sp.hstack([sp.csr_matrix(-M.T), sp.csr_matrix(np.ones((N, 1)))]).tocsr()
        res = linprog(np.r_[np.zeros(K), -1.0], A_ub=A_ub, b_ub=np.zeros(N), A_eq=np.r_[np.ones(K), 0.0][None],
                      b_eq=[1.0], bounds=[(0, None)] * K + [(None, None)], method="highs")
        assert res.status == 0, res.message
        values.append(-res.fun)
    return np.array(values)


def assert_matches_highs(hs, **options):
    res = coherence(hs, **options)
    reference = highs_values(hs)
    np.testing.assert_allclose(res.per_action, reference, rtol=0, atol=TOL)
    assert abs(res.c_star - reference.max()) <= TOL
    return res


CASES = ([pytest.param(name, {}, seed, id=f"{name}-rng{seed}")
          for name in ("chain", "random", "puddle", "trap", "grid") for seed in SEEDS]
         + [pytest.param("puddle", {"n": n}, seed, id=f"puddle{n}-rng{seed}") for n in PUDDLE_SIZES for seed in SEEDS]
         + [pytest.param("driver", {}, seed, id=f"driver-rng{seed}") for seed in DRIVER_SEEDS])


@pytest.mark.slow
@pytest.mark.parametrize("name, kwargs, seed", CASES)
def test_c_star_matches_highs_on_every_domain(name, kwargs, seed):
    assert_matches_highs(DOMAINS[name](rng=seed, **kwargs).hypotheses)


def test_puddle_rng2_is_certified_although_clarabel_reports_inaccurate_solutions():
    # Clarabel stalls just short of its tolerances on restricted games of this space and
    # reports optimal_inaccurate; their certificates are far inside gap_tol, so they are
    # accepted (coherence used to raise SolverError here). Clarabel first, with the batch
    # of 50 rows and columns under which it does.
    res = assert_matches_highs(puddle_world(rng=2).hypotheses, solver="CLARABEL", batch=50)
    assert res.gap <= 1e-7
    assert any(a.n_not_optimal > 0 for g in res.games for a in g.attempts)
    for g in res.games:
        assert g.solver == g.attempts[-1].solver and g.attempts[-1].gap <= 1e-7
