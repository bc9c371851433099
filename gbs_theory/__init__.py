"""gbs-theory: the theory of GBS-IRL (Melo & Lopes), made computable and testable."""

from .errors import (AssumptionViolationError, AssumptionWarning, ConvergenceWarning, GBSError, GBSWarning,
                     InvalidInputError, SolverError)
from .mdp import FiniteMDP
from .solve import bellman_residual, optimal_action_sets, q_values

__version__ = "0.1.0"
