"""The protocols of ``gbs-theory figures``: how many trials, MDPs and queries each figure runs.

A protocol fixes the three numbers of the paper's Section 4 for every figure at once:
trials per learner and instance, random MDPs per size, and queries per trial (``None``:
each figure's own, 50 for Figure 1 and 100 elsewhere). ``paper`` is the paper's own
(200 trials, 10 MDPs per size, each figure's queries); ``quick`` is a preview of the same
figures in a few minutes, with curves too noisy to compare with the paper's. The
command's ``--trials``, ``--mdps`` and ``--steps`` override one number of the protocol,
and the page then names the protocol as overridden.

:func:`estimate_cost` is the model behind the estimate of the time left: it weighs each
run (a setting's instance and its learners) by a per-query cost that grows with the
problem's size, learner by learner. Only the ratios between runs matter: the estimate is
the time the computed runs took, scaled by the weight still to come, so it adapts to the
machine and sharpens as runs finish.
"""

import dataclasses

__all__ = ["Protocol", "PROTOCOLS", "estimate_cost"]


@dataclasses.dataclass(frozen=True)
class Protocol:
    """Trials, instances and queries of every figure.

    Attributes
    ----------
    name : str
    n_trials : int
        Trials per learner and instance.
    n_problems : int
        Random MDPs per size (settings with one fixed instance keep one).
    n_steps : int or None
        Queries per trial; None for each figure's own.
    description : str
    """

    name: str
    n_trials: int
    n_problems: int
    n_steps: object
    description: str

    def overridden(self, n_trials=None, n_problems=None, n_steps=None):
        """This protocol with the given numbers replaced, renamed ``"<name> with --trials N ..."``."""
        changes = {k: v for k, v in (("n_trials", n_trials), ("n_problems", n_problems), ("n_steps", n_steps))
                   if v is not None and v != getattr(self, k)}
        if not changes:
            return self
        option = {"n_trials": "--trials", "n_problems": "--mdps", "n_steps": "--steps"}
        name = f"{self.name} with " + ", ".join(f"{option[k]} {v}" for k, v in changes.items())
        return dataclasses.replace(self, name=name, **changes)


PROTOCOLS = {
    "paper": Protocol("paper", 200, 10, None,
                      "the paper's Section 4: 200 trials per learner and MDP, 10 random MDPs per size, each "
                      "figure's own queries (50 or 100)"),
    "quick": Protocol("quick", 20, 2, None,
                      "a preview: 20 trials per learner and MDP, 2 random MDPs per size, each figure's own "
                      "queries; curves too noisy to compare with the paper's"),
}
"""The named protocols, by name."""

_EMG_WEIGHT = 4.0
"""EMG's cost per query and state-action pair relative to GBS-IRL's per cell and hypothesis."""


def estimate_cost(n_states, n_actions, n_hypotheses, learners, n_trials, n_steps):
    """A relative weight of one run: learners x trials x queries x the per-query cost of each learner.

    Parameters
    ----------
    n_states, n_actions, n_hypotheses : int
        The problem's ``|X|``, ``|A|`` and ``|H|``.
    learners : sequence of str
        The learners' labels; ``"EMG"`` re-solves the MDP for each state and answer.
    n_trials, n_steps : int

    Returns
    -------
    float
        Arbitrary units; only ratios between runs are meaningful.

    Examples
    --------
    >>> estimate_cost(10, 5, 100, ["GBS-IRL"], 200, 50) < estimate_cost(10, 5, 100, ["GBS-IRL", "EMG"], 200, 50)
    True
    """
    base = n_states * n_actions * n_hypotheses
    per_query = sum(base * (_EMG_WEIGHT * n_states if name == "EMG" else 1.0) for name in learners)
    return float(n_trials * max(n_steps, 1) * per_query)
