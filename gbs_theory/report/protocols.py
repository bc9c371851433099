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

_PER_QUERY_US = {"EMG": (200.0, 22.0), "active reward sampling": (1_000.0, 0.0)}
"""Microseconds per trial and query of a learner, ``a + b (|X| |A|)^2 |H| / 1e6``, beside the default
``(22, 0)`` plus ``16 N |H| |A| / 1e6`` of every learner (:func:`estimate_cost`)."""


def estimate_cost(n_states, n_actions, n_hypotheses, learners, n_trials, n_steps, n_cells=None):
    """A relative weight of one run: trials x queries x the per-query cost of each learner, in microseconds.

    Fitted on the paper protocol (2 worker processes, 2 cores): every learner's query and
    update costs about ``22 + 16 N |H| |A| / 1e6`` microseconds per trial (the action mass
    of eq. 14 is a product of ``N |A|`` by ``|H|``); EMG adds ``200 + 22 (|X| |A|)^2 |H| / 1e6``
    (one MDP per cell and answer), and active reward sampling about 1 ms (its expected
    reward information, Section 4.2; 0.4 ms on the sparse grid, 2.1 ms on the shaped one).
    Only ratios between runs matter; on the paper protocol's settings the measured time
    over the model's ranges over a factor of about 3 (0.6 on the sparse grid to 3.6 on
    Figure 10's), so the estimate of the time left is good to about that factor early on
    and sharpens as runs finish.

    Parameters
    ----------
    n_states, n_actions, n_hypotheses : int
        The problem's ``|X|``, ``|A|`` and ``|H|``.
    learners : sequence of str
        The learners' labels, as in the figures.
    n_trials, n_steps : int
    n_cells : int, optional
        The cells ``N`` of the partition (default ``|X|``).

    Returns
    -------
    float

    Examples
    --------
    >>> estimate_cost(10, 5, 100, ["GBS-IRL"], 200, 50) < estimate_cost(10, 5, 100, ["GBS-IRL", "EMG"], 200, 50)
    True
    """
    cells = n_states if n_cells is None else n_cells
    shared = 22.0 + 16.0 * cells * n_hypotheses * n_actions / 1e6
    size = (n_states * n_actions) ** 2 * n_hypotheses / 1e6
    per_query = 0.0
    for name in learners:
        fixed, per_size = _PER_QUERY_US.get(name, (0.0, 0.0))
        per_query += shared + fixed + per_size * size
    return float(n_trials * max(n_steps, 1) * per_query)
