"""Tests of proofs_check: exact evaluation, witnesses, every check's verdict, the command."""

import json
from fractions import Fraction

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gbs_theory.errors import InvalidInputError
from gbs_theory.hypotheses import HypothesisSpace
from proofs_check import cli, lemma2
from proofs_check.eq9 import expected_eta, identity_side
from proofs_check.exact import (Instance, coherence_exact, error_probability, expected_next, game_value,
                                neighborliness, nowak_exact, odds, one_step_ratio, query_options, run_distribution)
from proofs_check.instances import canonical_signs, instances
from proofs_check.lemma1 import lemma1_margin
from proofs_check.registry import IDS, SEARCHES, run_checks
from proofs_check.result import VERDICTS, CheckResult
from proofs_check.theorem2 import per_step_margin, rate
from proofs_check.witness import load_witness, make_witness, replay, save_witness

from .strategies import sign_tables

F = Fraction
ONE_CELL = (((1, -1),), ((-1, 1),))


def one_cell(beta_star, beta_hat, prior=(F(1, 2), F(1, 2))):
    """Two hypotheses on one cell, two actions, per-action noise."""
    return Instance(ONE_CELL, prior, 0, 1 - beta_star, beta_star, 1 - beta_hat, beta_hat)


CHAIN3 = ((((-1, 1), (1, -1), (1, -1)), ((-1, 1), (-1, 1), (1, -1))))  # thresholds b = 1, 2 on 3 states


# --- hand-checked exact values ------------------------------------------------------------

def test_one_step_expectation_by_hand():
    # answer a0 w.p. 9/10 gives p(h*) = 4/5, C = 1/4; a1 w.p. 1/10 gives p(h*) = 1/5, C = 4
    inst = one_cell(F(1, 10), F(1, 5))
    assert expected_next(inst, inst.prior, 0) == F(9, 10) * F(1, 4) + F(1, 10) * 4 == F(5, 8)
    assert odds(inst.prior, 0) == 1
    # Lemma 2's identity: ratio = 1 - eps (1 - delta*)/(1 - p*) with eps = 3/8
    assert one_step_ratio(inst, inst.prior, ((0, 1),)) == 1 - F(3, 8) * F(1, 2) / F(1, 2)
    assert expected_eta(inst, inst.prior, 0) == identity_side(inst, inst.prior, 0) == 1 - F(1, 2) * F(3, 8)


def test_error_dp_by_hand():
    inst = one_cell(F(1, 10), F(1, 5))
    P = [error_probability(inst, d) for d in run_distribution(inst, "alg1_printed", 2)]
    # t = 0: a tie counts as an error; t = 1: wrong iff the answer was wrong; t = 2: wrong iff not two right answers
    # (one right and one wrong answer is a tie)
    assert P == [1, F(1, 10), 1 - F(81, 100)]


def test_coherence_of_the_chain_by_hand():
    # each action has a cell where every hypothesis rejects it: mu on that cell gives -1
    per_action, (lo, hi) = coherence_exact(CHAIN3)
    assert lo == hi == -1 and all(g.exact for g in per_action)
    assert nowak_exact(CHAIN3).lower == nowak_exact(CHAIN3).upper == 0
    assert neighborliness(CHAIN3) == 1


def test_game_value_of_matching_pennies():
    g = game_value([[1, -1], [-1, 1]])
    assert g.lower == g.upper == 0 and g.mu == (F(1, 2), F(1, 2))


def test_algorithm1_pair_test_as_printed_and_repaired():
    # chain, p = (1/2, 1/2): W = (1, 0, 1); only cell 1 has W = c_t = 0, no pair has both W > 0
    inst = Instance(CHAIN3, (F(1, 2), F(1, 2)), 0, F(9, 10), F(1, 10), F(4, 5), F(1, 5))
    assert query_options(inst, inst.prior, "alg1_printed") == [((1, 1),)]
    # with W > c* = -1 every 1-neighbour pair with different A* qualifies: (0, 1) and (1, 2)
    assert query_options(inst, inst.prior, "alg1_repaired", c_star=-1) == [((0, F(1, 2)), (1, F(1, 2))),
                                                                            ((1, F(1, 2)), (2, F(1, 2)))]


# --- properties: checks that should hold find no violation -----------------------------------

@given(instances(region="repaired", max_A=4))
def test_lemma2_holds_when_betahat_in_repaired_region(inst):
    assert lemma2.one_step_margin(inst) >= 0


@given(instances(region="printed", max_A=4), st.data())
def test_eq9_identity_is_exact(inst, data):
    cell = data.draw(st.integers(0, inst.N - 1))
    assert expected_eta(inst, inst.prior, cell) == identity_side(inst, inst.prior, cell)


@settings(max_examples=25)
@given(instances(assumption1=False, max_A=3, max_K=4, max_N=3))
def test_lemma1_holds(inst):
    lo, hi = coherence_exact(inst.signs)[1]
    assert lo == hi
    assert lemma1_margin(inst.signs, inst.prior, lo, neighborliness(inst.signs)) >= 0


@settings(max_examples=25)
@given(instances(region="strict", max_A=2, max_K=5, max_N=4))
def test_c_star_at_most_nowak(inst):
    assert coherence_exact(inst.signs)[1][1] <= nowak_exact(inst.signs).lower


@settings(max_examples=25)
@given(instances(region="strict", max_K=4, max_N=4, max_A=3, prior="random"))
def test_repaired_pair_test_keeps_the_rate(inst):
    lo, hi = coherence_exact(inst.signs)[1]
    if neighborliness(inst.signs) != 1 or hi >= 1:
        return
    _, lam = rate(inst, hi)
    assert per_step_margin(inst, "alg1_repaired", hi, lam) >= 0


# --- the checks ---------------------------------------------------------------------------

@pytest.fixture(scope="module")
def run():
    """Every check with a small budget (the whole registry)."""
    return run_checks(IDS, budget=14, seed=1)


def test_every_check_reaches_a_verdict(run):
    results, errors = run
    assert errors == {}
    assert list(results) == list(IDS)
    for r in results.values():
        assert isinstance(r, CheckResult) and r.verdict in VERDICTS and r.evidence


def test_every_witness_reverifies_and_replays(run, tmp_path):
    results, _ = run
    n = 0
    for r in results.values():
        for k, w in enumerate(r.witnesses):
            fresh, agrees = replay(load_witness(save_witness(w, tmp_path / f"{r.id}-{k}.json")))
            assert agrees and fresh == w
            n += 1
    assert n > 20


def test_violations_have_failing_witnesses(run):
    results, _ = run
    for r in results.values():
        if r.verdict != "holds" and not r.id.startswith("claim"):
            assert any(not w.holds for w in r.witnesses), r.id


def test_lemma2_violation_below_beta_star_is_found():
    result = lemma2.check(rng=3, budget=2.0)
    below = result.details["regions"]["below"]
    assert below["violations"] > 0
    w = [w for w in result.witnesses if F(w.instance["beta_hat"]) < F(w.instance["beta_star"])]
    assert w and not w[0].holds
    assert F(w[0].lhs) > F(w[0].rhs)


def test_search_checks_respect_small_budgets(run):
    results, _ = run
    assert sum(results[s].seconds for s in SEARCHES) < 60


# --- the command and bad inputs --------------------------------------------------------------

def test_cli_writes_verdicts_and_exits_zero(tmp_path, capsys):
    rc = cli.main(["--only", "eq11", "--only", "claim10", "--budget", "2", "--out", str(tmp_path)])
    assert rc == 0
    records = json.loads((tmp_path / "verdicts.json").read_text())
    assert [r["id"] for r in records] == ["eq11", "claim10"]
    assert all({"id", "statement", "verdict", "evidence"} <= set(r) for r in records)
    assert "holds after repair" in (tmp_path / "verdicts.md").read_text()
    assert "| eq11 |" in capsys.readouterr().out
    witness = tmp_path / records[0]["witness_files"][0]
    assert cli.main(["replay", str(witness)]) == 0


@pytest.mark.parametrize("call, message", [
    (lambda: make_witness("no_such_kind", "", {}), "The 'kind' parameter of proofs_check.witness must be one of"),
    (lambda: CheckResult("x", "x", "s", None, "maybe", 0, None, None, "e"),
     "The 'verdict' parameter of CheckResult must be one of"),
    (lambda: query_options(one_cell(F(1, 10), F(1, 5)), (F(1, 2), F(1, 2)), "alg4"),
     r"The 'rule' parameter of query_options must be one of \('alg1_printed'"),
], ids=["unknown-witness-kind", "unknown-verdict", "unknown-rule"])
def test_bad_inputs(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_unknown_kind_is_our_error():
    with pytest.raises(InvalidInputError):
        make_witness("no_such_kind", "", {})


def test_cli_rejects_unknown_id():
    with pytest.raises(SystemExit):
        cli.main(["--only", "lemma9"])


@given(sign_tables(max_hypotheses=5, max_states=5, max_actions=3))
def test_canonical_signs_merge_like_the_library(signs):
    assert canonical_signs(signs) == tuple(tuple(tuple(int(v) for v in row) for row in h)
                                           for h in HypothesisSpace.from_signs(signs).signs)
