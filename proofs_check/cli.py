"""The ``proofs-check`` command.

``proofs-check [--only ID] [--budget SECONDS] [--seed N] [--out DIR]`` runs the checks,
prints a verdict table, and writes ``verdicts.json`` (a list of objects with ``id``,
``statement``, ``verdict``, ``evidence`` and the rest of each result), ``verdicts.md``
and one JSON file per witness under ``DIR/witnesses``. Verdicts are results: the exit
status is 0 whatever they say, and 1 only when a check could not run.

``proofs-check replay WITNESS.json`` recomputes both sides of a saved witness in
rational arithmetic; exit status 0 when they match the saved ones.
"""

import argparse
import json
import math
import sys
from fractions import Fraction
from pathlib import Path

from .registry import DEFAULT_BUDGET, IDS, run_checks
from .witness import load_witness, replay, save_witness

__all__ = ["main"]


def _parser():
    p = argparse.ArgumentParser(prog="proofs-check", description="Settle the statements of the GBS-IRL paper and the "
                                "claims of the theory notes in numbers.")
    p.add_argument("--only", choices=IDS, action="append", help="run this check only (repeatable)")
    p.add_argument("--budget", type=float, default=DEFAULT_BUDGET, help="total time budget in seconds "
                   f"(default {DEFAULT_BUDGET:g})")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--out", type=Path, default=Path("proofs_check_results"), help="output directory")
    return p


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


def _margin(x):
    return "-" if x is None else f"{x:.3g}"


def _witness_files(result, out):
    files = []
    for n, w in enumerate(result.witnesses):
        path = out / "witnesses" / f"{result.id}-{n}.json"
        save_witness(w, path)
        files.append(str(path.relative_to(out)))
    return files


def _row(result, files):
    return (f"| {result.id} | {result.verdict} | {result.instances} | {_margin(result.worst_margin)} | "
            f"{_margin(result.repaired_margin)} | {', '.join(files) or '-'} |")


def _markdown(results, files, errors):
    lines = ["# Verdicts", "", "| id | verdict | instances | worst margin | repaired margin | witnesses |",
             "|---|---|---|---|---|---|"]
    lines += [_row(r, files[r.id]) for r in results.values()]
    lines += [f"| {cid} | could not run | - | - | - | - |" for cid in errors]
    for r in results.values():
        lines += ["", f"## {r.title} (`{r.id}`): {r.verdict}", "", f"**Statement.** {r.statement}", ""]
        if r.repaired:
            lines += [f"**Repaired form.** {r.repaired}", ""]
        lines += [f"**Evidence.** {r.evidence}", "", f"Instances: {r.instances}; time: {r.seconds:.1f} s."]
        for w, f in zip(r.witnesses, files[r.id]):
            lines += ["", f"- `{f}` ({w.kind}): {w.description}. Exact: lhs = {w.lhs} ({float(Fraction(w.lhs)):.6g}), "
                      f"rhs = {w.rhs} ({float(Fraction(w.rhs)):.6g}); `lhs {w.relation} rhs` is {w.holds}."]
    for cid, text in errors.items():
        lines += ["", f"## `{cid}`: could not run", "", "```", text.rstrip(), "```"]
    return "\n".join(lines) + "\n"


def _replay(argv):
    p = argparse.ArgumentParser(prog="proofs-check replay", description="Recompute a saved witness exactly.")
    p.add_argument("witness", type=Path)
    path = p.parse_args(argv).witness
    saved = load_witness(path)
    fresh, agrees = replay(saved)
    print(f"{saved.kind}: {saved.description}")
    print(f"lhs = {fresh.lhs} ({float(Fraction(fresh.lhs)):.6g})")
    print(f"rhs = {fresh.rhs} ({float(Fraction(fresh.rhs)):.6g})")
    print(f"lhs {fresh.relation} rhs: {fresh.holds}")
    print("recomputed values match the saved witness" if agrees else "MISMATCH with the saved witness")
    return 0 if agrees else 1


def main(argv=None):
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["replay"]:
        return _replay(argv[1:])
    args = _parser().parse_args(argv)
    out = args.out
    (out / "witnesses").mkdir(parents=True, exist_ok=True)
    print("| id | verdict | instances | worst margin | repaired margin | witnesses |")
    print("|---|---|---|---|---|---|")
    files = {}

    def show(result):
        files[result.id] = _witness_files(result, out)
        print(_row(result, files[result.id]), flush=True)

    results, errors = run_checks(tuple(args.only) if args.only else IDS, args.budget, args.seed, on_result=show)
    for cid in errors:
        print(f"| {cid} | could not run | - | - | - | - |")
    records = [{**r.to_dict(), "witness_files": files[r.id]} for r in results.values()]
    records += [{"id": cid, "statement": None, "verdict": "could not run", "evidence": text} for cid, text in
                errors.items()]
    (out / "verdicts.json").write_text(json.dumps(_jsonable(records), indent=1, default=str, allow_nan=False))
    (out / "verdicts.md").write_text(_markdown(results, files, errors))
    print(f"wrote {out / 'verdicts.json'} and {out / 'verdicts.md'}")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
