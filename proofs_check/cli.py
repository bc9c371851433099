"""The ``proofs-check`` command.

``proofs-check [--only ID] [--budget N] [--seed N] [--max-seconds S] [--out DIR]`` runs
the checks on ``N`` instances in all (split by weight, see :mod:`proofs_check.registry`),
prints a verdict table, and writes ``verdicts.json`` (a list of objects with ``id``,
``statement``, ``verdict``, ``evidence`` and the rest of each result: a function of the
seed and the budget only), ``verdicts.md``, ``timings.json`` (seconds per check, the one
machine-dependent output) and one JSON file per witness under ``DIR/witnesses``.
``--max-seconds`` caps the wall time; a search it cuts reads ``not settled``. Verdicts
are results: the exit status is 0 whatever they say, and 1 only when a check could not run.

``proofs-check replay WITNESS.json`` recomputes both sides of a saved witness in
rational arithmetic; exit status 0 when they match the saved ones.

A user's mistake (a bad option value, an output directory that cannot be written, a
witness file that is missing, malformed, impossible or tampered with) is one line on
stderr naming the option or field, the value and the rule, with exit status 2, before
any computation.
"""

import argparse
import json
import math
import os
import sys
from fractions import Fraction
from pathlib import Path

from gbs_theory.errors import InvalidInputError

from .registry import DEFAULT_BUDGET, IDS, run_checks
from .witness import differences, load_witness, replay, save_witness

__all__ = ["main", "verdict_records"]


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line on stderr (no usage block), exit status 2."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message}\n")


def _non_negative_int(what):
    def parse(text):
        try:
            value = int(text)
        except ValueError:
            value = -1
        if value < 0:
            raise argparse.ArgumentTypeError(f"must be a non-negative integer ({what}); got {text!r}")
        return value
    return parse


def _positive_seconds(text):
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"must be a finite number of seconds > 0; got {text!r}")
    return value


def _parser():
    p = _Parser(prog="proofs-check", description="Settle the statements of the GBS-IRL paper and the claims of "
                "the theory notes in numbers.")
    p.add_argument("--only", choices=IDS, action="append", metavar="ID",
                   help="run this check only (repeatable; one of " + ", ".join(IDS) + ")")
    p.add_argument("--budget", type=_non_negative_int("a number of instances"), default=DEFAULT_BUDGET,
                   help=f"total number of instances, split over the searches by weight (default {DEFAULT_BUDGET})")
    p.add_argument("--seed", type=_non_negative_int("a random seed"), default=0, help="random seed (default 0)")
    p.add_argument("--max-seconds", type=_positive_seconds, default=None,
                   help="optional wall-clock cap; a search it cuts reads 'not settled' (default: none)")
    p.add_argument("--out", type=Path, default=Path("proofs_check_results"), help="output directory")
    return p


def _writable_dir(parser, out):
    """Create ``out/witnesses`` or fail with one line naming ``--out``."""
    if out.exists() and not out.is_dir():
        parser.error(f"argument --out: must be a directory (or a path where one can be created); got {str(out)!r}, "
                     "which is a file")
    try:
        (out / "witnesses").mkdir(parents=True, exist_ok=True)
    except OSError as e:
        parser.error(f"argument --out: must be a directory that can be created and written; got {str(out)!r} "
                     f"({e.strerror or e})")
    if not os.access(out, os.W_OK) or not os.access(out / "witnesses", os.W_OK):
        parser.error(f"argument --out: must be a writable directory; got {str(out)!r} (not writable)")


def _jsonable(x):
    """JSON-ready copy: non-finite floats as strings, Fractions as strings, tuples as lists."""
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return str(x)
    if isinstance(x, Fraction):
        return str(x)
    return x


def verdict_records(results, errors, files=None):
    """The content of ``verdicts.json``: one object per result (no timings), then one per check that could not run.

    ``files`` maps a result id to its witness file names (default: ``witnesses/<witness id>.json``).

    Examples
    --------
    >>> from proofs_check.registry import run_checks
    >>> results, errors = run_checks(("eq9",), budget=200, seed=0)
    >>> [(r["id"], r["verdict"]) for r in verdict_records(results, errors)]
    [('eq9', 'holds after repair')]
    """
    records = [{**r.to_dict(), "witness_files": (files or {}).get(r.id, [f"witnesses/{w}.json" for w in r.witness_ids])}
               for r in results.values()]
    records += [{"id": cid, "statement": None, "verdict": "could not run", "evidence": text}
                for cid, text in errors.items()]
    return _jsonable(records)


def _margin(x):
    return "-" if x is None else f"{x + 0.0:.3g}"  # + 0.0: a margin of -0.0 prints as 0


def _short(text, width=110):
    """``text`` cut at a word boundary to at most ``width`` characters (the full text follows in its section)."""
    text = " ".join(text.split())
    return text if len(text) <= width else text[:text.rfind(" ", 0, width - 1)] + " …"


def _witness_files(result, out):
    files = []
    for wid, w in zip(result.witness_ids, result.witnesses):
        path = out / "witnesses" / f"{wid}.json"
        save_witness(w, path)
        files.append(str(path.relative_to(out)))
    return files


HEADER = "| id | statement | verdict | instances | min | search | worst margin | repaired margin | witnesses |"
RULE = "|---|---|---|---|---|---|---|---|---|"


def _named(result):
    """The statement in words, led by its title unless it already starts with it."""
    text = result.statement if result.statement.startswith(result.title) else f"{result.title}: {result.statement}"
    return _short(text).replace("|", "/")


def _row(result, files):
    return (f"| {result.id} | {_named(result)} | {result.verdict} | "
            f"{result.instances} | {result.min_instances} | {result.search_kind} | {_margin(result.worst_margin)} | "
            f"{_margin(result.repaired_margin)} | {', '.join(files) or '-'} |")


def _markdown(results, files, errors):
    lines = ["# Verdicts", "", HEADER, RULE]
    lines += [_row(r, files[r.id]) for r in results.values()]
    lines += [f"| {cid} | - | could not run | - | - | - | - | - | - |" for cid in errors]
    for r in results.values():
        lines += ["", f"## {r.title} (`{r.id}`): {r.verdict}", "", f"**Statement.** {r.statement}", ""]
        if r.repaired:
            lines += [f"**Repaired form.** {r.repaired}", ""]
        lines += [f"**Evidence.** {r.evidence}", "",
                  f"Instances: {r.instances} ({r.search_kind} search; minimum for a verdict: {r.min_instances})."]
        for w, f in zip(r.witnesses, files[r.id]):
            lines += ["", f"- `{f}` ({w.kind}): {w.description}. Exact: lhs = {w.lhs} ({float(Fraction(w.lhs)):.6g}), "
                      f"rhs = {w.rhs} ({float(Fraction(w.rhs)):.6g}); `lhs {w.relation} rhs` is {w.holds}."]
    for cid, text in errors.items():
        lines += ["", f"## `{cid}`: could not run", "", "```", text.rstrip(), "```"]
    return "\n".join(lines) + "\n"


def _replay(argv):
    p = _Parser(prog="proofs-check replay", description="Recompute a saved witness exactly.")
    p.add_argument("witness", type=Path)
    path = p.parse_args(argv).witness
    try:
        saved = load_witness(path)
        fresh, agrees = replay(saved)
    except InvalidInputError as e:
        p.error(str(e))
    if not agrees:
        p.error("; ".join(f"the '{k}' field of the witness file {str(path)!r} must match its exact recomputation; got "
                          f"{getattr(saved, k)!r} instead of {getattr(fresh, k)!r}" for k in differences(saved, fresh)))
    print(f"{saved.kind}: {saved.description}")
    print(f"lhs = {fresh.lhs} ({float(Fraction(fresh.lhs)):.6g})")
    print(f"rhs = {fresh.rhs} ({float(Fraction(fresh.rhs)):.6g})")
    print(f"lhs {fresh.relation} rhs: {fresh.holds}")
    print("recomputed values match the saved witness")
    return 0


def main(argv=None):
    """Run the checks and write the verdicts, or replay a saved witness (``proofs-check replay FILE``).

    Parameters
    ----------
    argv : list of str, optional
        The command-line arguments without the program name (default: ``sys.argv[1:]``).

    Returns
    -------
    int
        The exit status: 0, or 1 when a check could not run (2 for a usage error; 141 when the
        reader of the output closes it, e.g. `| head`).
    """
    try:
        return _main(argv)
    except BrokenPipeError:
        # The reader of our output went away (e.g. `| head`): stop quietly, as other commands do.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141


def _main(argv):
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["replay"]:
        return _replay(argv[1:])
    parser = _parser()
    args = parser.parse_args(argv)
    out = args.out
    _writable_dir(parser, out)
    print(HEADER)
    print(RULE)
    files = {}

    def show(result):
        files[result.id] = _witness_files(result, out)
        print(_row(result, files[result.id]), flush=True)

    results, errors = run_checks(tuple(args.only) if args.only else IDS, args.budget, args.seed, on_result=show,
                                 max_seconds=args.max_seconds)
    for cid in errors:
        print(f"| {cid} | - | could not run | - | - | - | - | - | - |")
    records = verdict_records(results, errors, files)
    (out / "verdicts.json").write_text(json.dumps(records, indent=1, allow_nan=False))
    (out / "verdicts.md").write_text(_markdown(results, files, errors))
    timings = {r.id: round(r.seconds, 3) for r in results.values() if r.search_kind != "derived"}
    (out / "timings.json").write_text(json.dumps(timings, indent=1))
    print(f"searches took {sum(timings.values()):.1f} s: " + ", ".join(f"{k} {v:.1f} s" for k, v in timings.items()))
    print(f"wrote {out / 'verdicts.json'}, {out / 'verdicts.md'} and {out / 'timings.json'}")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
