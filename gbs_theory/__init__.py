"""gbs-theory: the theory of GBS-IRL (Melo & Lopes), made computable and testable.

The modules follow the paper's pipeline, each using only those before it:
MDP (:mod:`.mdp`) -> optimal action sets (:mod:`.solve`) -> hypothesis space and its cells
(:mod:`.hypotheses`) -> neighbourhood graph (:mod:`.neighborhood`) and coherence LP
(:mod:`.coherence`) -> bounds (:mod:`.bounds`) -> which statements apply (:mod:`.conditions`);
and beliefs (:mod:`.belief`) + strategies (:mod:`.strategies`) + expert (:mod:`.expert`) ->
runs (:mod:`.experiment`) -> summaries (:mod:`.summary`) -> reports (:mod:`.report`).
"""

from . import domains
from .belief import Belief, Beliefs
from .bounds import (SampleComplexity, Theorem2Bound, epsilon, epsilon_printed, expected_eta, initial_odds,
                     rate_lambda, sample_complexity, theorem2_bound)
from .coherence import CoherenceResult, coherence, nowak_coherence
from .conditions import ConditionsReport, conditions
from .errors import (AssumptionViolationError, AssumptionWarning, ConvergenceWarning, GBSError, GBSWarning,
                     InvalidInputError, SolverError)
from .experiment import ExperimentResult, TrialRecords, run_experiment
from .expert import NoisyExpert
from .hypotheses import HypothesisSpace
from .mdp import FiniteMDP
from .neighborhood import is_k_neighborly, neighbor_graph, neighborliness
from .noise import NoiseModel
from .problem import Problem, make_problem
from .solve import bellman_residual, optimal_action_sets, policy_values, q_values, solve_optimal_sets
from .strategies import EMG, GBS, IQBC, QueryStrategy, RandomQueries, RewardQueries
from .summary import Summary, summarize, wilson_interval

__version__ = "0.1.0"

__all__ = [
    "AssumptionViolationError", "AssumptionWarning", "Belief", "Beliefs", "CoherenceResult", "ConditionsReport",
    "ConvergenceWarning", "EMG", "SampleComplexity", "Theorem2Bound", "coherence", "initial_odds", "nowak_coherence",
    "ExperimentResult", "FiniteMDP", "GBS", "GBSError", "GBSWarning", "HypothesisSpace", "IQBC",
    "InvalidInputError", "NoiseModel", "NoisyExpert", "Problem", "QueryStrategy", "RandomQueries", "RewardQueries",
    "SolverError", "Summary", "TrialRecords",
    "bellman_residual", "conditions", "domains", "epsilon", "epsilon_printed", "expected_eta", "is_k_neighborly",
    "make_problem", "neighbor_graph", "neighborliness", "optimal_action_sets", "policy_values", "q_values",
    "rate_lambda", "run_experiment", "sample_complexity", "solve_optimal_sets", "summarize", "theorem2_bound",
    "wilson_interval",
]
