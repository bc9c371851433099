"""Witnesses: build them exactly, save them as JSON, replay them.

Each kind of witness has one *evaluator*, registered with :func:`evaluator`, that takes
the JSON instance data and returns ``(lhs, rhs, relation)`` computed in
:class:`fractions.Fraction`. :func:`make_witness` is the only way a check creates a
witness, so every reported witness has been recomputed exactly; :func:`replay`
recomputes a saved one.
"""

import json
import operator
from fractions import Fraction
from pathlib import Path

from gbs_theory._validation import fail

from .result import Witness

__all__ = ["evaluator", "make_witness", "save_witness", "load_witness", "replay", "RELATIONS"]

RELATIONS = {"<=": operator.le, "<": operator.lt, "==": operator.eq, ">=": operator.ge, ">": operator.gt,
             "!=": operator.ne}
_EVALUATORS = {}


def evaluator(kind):
    """Register ``fn(instance_dict) -> (lhs, rhs, relation)`` as the evaluator of ``kind``."""
    def register(fn):
        _EVALUATORS[kind] = fn
        return fn
    return register


def _evaluate(kind, instance):
    if kind not in _EVALUATORS:
        fail("kind", "proofs_check.witness", f"be one of {sorted(_EVALUATORS)}", repr(kind))
    lhs, rhs, relation = _EVALUATORS[kind](instance)
    return Fraction(lhs), Fraction(rhs), relation


def make_witness(kind, description, instance):
    """Evaluate ``instance`` exactly and wrap it as a :class:`Witness`."""
    lhs, rhs, relation = _evaluate(kind, instance)
    return Witness(kind=kind, description=description, instance=instance, lhs=str(lhs), rhs=str(rhs),
                   relation=relation, holds=bool(RELATIONS[relation](lhs, rhs)))


def save_witness(witness, path):
    """Write ``witness`` as JSON to ``path``."""
    Path(path).write_text(json.dumps(witness.to_dict(), indent=1))
    return Path(path)


def load_witness(path):
    return Witness.from_dict(json.loads(Path(path).read_text()))


def replay(witness):
    """Recompute a witness; return ``(fresh, agrees)`` where ``agrees`` says both sides match."""
    from . import registry  # noqa: F401  (imports every check, which registers the evaluators)

    fresh = make_witness(witness.kind, witness.description, witness.instance)
    return fresh, (fresh.lhs, fresh.rhs, fresh.holds) == (witness.lhs, witness.rhs, witness.holds)
