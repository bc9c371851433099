"""The outcome of one check: a verdict on a statement, with its evidence and witnesses.

A *statement* is a lemma, theorem, corollary or equation of the paper, or one of the
claims of ``../shared/theory.md``, Section 4. A check evaluates it on many small
instances and reports one of three verdicts:

* ``holds``: no instance broke the statement as printed;
* ``violated``: some instance breaks it, and no repaired form was confirmed;
* ``holds after repair``: the printed form is broken, a stated repair held everywhere.

For a claim, ``holds`` means the claim is confirmed by the numbers and ``violated``
that it is refuted.
"""

from dataclasses import asdict, dataclass, field
from fractions import Fraction

__all__ = ["HOLDS", "VIOLATED", "REPAIRED", "VERDICTS", "Witness", "CheckResult", "verdict_of"]

HOLDS = "holds"
VIOLATED = "violated"
REPAIRED = "holds after repair"
VERDICTS = (HOLDS, VIOLATED, REPAIRED)


@dataclass(frozen=True)
class Witness:
    """A small instance on which an inequality or identity of a statement fails (or is shown).

    Attributes
    ----------
    kind : str
        The evaluator that recomputes both sides (see :mod:`proofs_check.witness`).
    description : str
        What the instance shows, in one sentence.
    instance : dict
        JSON-ready data: a ``signs`` table ``[k][i][a]`` of +-1, a ``prior`` and noise values
        as fraction strings, the index ``true`` of h*, the query or horizon, etc.
    lhs, rhs : str
        Both sides, as exact fractions (``"3/7"``), recomputed in rational arithmetic.
    relation : str
        The relation the statement asserts between them (``"<="``, ``"=="``, ...).
    holds : bool
        Whether ``lhs relation rhs`` is true on this instance (False for a counterexample).
    """

    kind: str
    description: str
    instance: dict
    lhs: str
    rhs: str
    relation: str
    holds: bool

    def to_dict(self):
        return asdict(self)

    @classmethod
    def from_dict(cls, d):
        return cls(**{k: d[k] for k in ("kind", "description", "instance", "lhs", "rhs", "relation", "holds")})

    @property
    def sides(self):
        """``(lhs, rhs)`` as :class:`fractions.Fraction`."""
        return Fraction(self.lhs), Fraction(self.rhs)


@dataclass(frozen=True)
class CheckResult:
    """The verdict of one check.

    Attributes
    ----------
    id : str
        ``lemma1``, ..., ``claim12``.
    title : str
        ``"Lemma 2"``, ``"Claim 6"``, ...
    statement : str
        The statement as printed (de-garbled as in ``../shared/theory.md``).
    repaired : str or None
        The repaired form tested, if any.
    verdict : str
        One of :data:`VERDICTS`.
    instances : int
        Number of instances (space, prior, noise, query or horizon) evaluated.
    worst_margin : float or None
        Smallest margin of the printed statement over all instances (negative: broken).
    repaired_margin : float or None
        Smallest margin of the repaired form.
    evidence : str
        What was computed and what it shows.
    witnesses : tuple of Witness
        Exactly re-verified instances (counterexamples, or demonstrations for a claim).
    details : dict
        Further figures (JSON-ready).
    seconds : float
        Wall time of the check.
    """

    id: str
    title: str
    statement: str
    repaired: object
    verdict: str
    instances: int
    worst_margin: object
    repaired_margin: object
    evidence: str
    witnesses: tuple = ()
    details: dict = field(default_factory=dict)
    seconds: float = 0.0

    def __post_init__(self):
        if self.verdict not in VERDICTS:
            raise ValueError(f"The 'verdict' parameter of CheckResult must be one of {VERDICTS}; "
                             f"got {self.verdict!r} instead.")

    def to_dict(self):
        d = asdict(self)
        d["witnesses"] = [w.to_dict() for w in self.witnesses]
        return d


def verdict_of(printed_ok, repaired_ok=None):
    """The verdict from whether the printed form and (if tested) the repaired form held."""
    if printed_ok:
        return HOLDS
    return REPAIRED if repaired_ok else VIOLATED
