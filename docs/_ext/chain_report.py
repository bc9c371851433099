"""Build the chain-world report that docs/getting-started.md walks through.

At ``builder-inited`` this runs what ``gbs-theory report`` runs, with its defaults (the
chain world, 200 trials of 100 queries, seed 0), into ``docs/_report/chain/``, and writes
its one-screen summary to ``docs/_report/summary.txt``. The figures shown in the docs are
therefore the ones the code produces at build time. The report's own disk cache
(``$GBS_THEORY_CACHE``, default ``~/.cache/gbs-theory``) makes a rebuild take seconds;
a first build takes about a minute on two cores.
"""

from pathlib import Path


def build(app):
    from gbs_theory.report import build_report

    out = Path(app.srcdir) / "_report"
    result = build_report("chain", out / "chain", progress=False, command="gbs-theory report")
    text = result.summary.rstrip() + "\n"
    summary = out / "summary.txt"
    if not summary.exists() or summary.read_text() != text:
        summary.write_text(text)


def setup(app):
    app.connect("builder-inited", build)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
