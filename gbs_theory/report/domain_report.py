"""``gbs-theory report``: what the theory promises for a domain, what the learners do, and where they part.

:func:`build_report` runs the stages below, each a call into the library whose result is
cached on disk by its parameters (:mod:`gbs_theory.report.cache`), and writes a folder:
``report.html`` (self-contained), ``report.md``, ``figures/*.png|svg``, ``data/*.csv|json``
(the numbers behind every figure) and ``metadata.json``.

Stages: the problem (MDP, rewards, hypothesis space); its structure (neighbour graph,
neighborliness, coherence ``c*``); the bounds (``epsilon``, ``lambda``, Theorem 2,
Corollary 1, the conditions of every statement); the verdicts of ``proofs_check`` on
those statements; the Monte-Carlo runs; the figures; the pages. A stage whose library
module does not exist yet yields a section that says so; a warning the library issues is
shown in the section it concerns.

The noise of the report. The paper's experiments use an exact noise model
(``betahat = beta*``), under which ``epsilon = 0`` and Theorem 2 says nothing (claim 4).
So that the chain report shows a bound that actually bites, its learner assumes
``betahat = 0.25`` against the expert's ``beta* = 0.1``: ``beta* < betahat < 1/m = 1/2``,
the range in which ``epsilon > 0`` (claim 3). The bounds section shows the exact model
beside it. Other domains keep their own (exact) noise unless ``beta_hat`` is given.
"""

import dataclasses
import datetime
import importlib
import json
import numbers
import platform
import sys
import time
import warnings
from pathlib import Path

import numpy as np
from tqdm import tqdm

from .._validation import check_scalar, fail
from ..domains import DOMAINS, get_domain
from ..noise import NoiseModel
from . import sections
from .cache import Cache
from .document import Paragraph, Section, unavailable
from .figures import curves_figure, error_bound_figure, neighbor_graph_figure, write_figure
from .render import to_html, to_markdown

__all__ = ["build_report", "ReportResult", "REPORT_BETA_HAT"]

REPORT_BETA_HAT = {"chain": 0.25}
"""The learner's ``betahat`` of each domain's default report when it differs from the domain's own noise."""


@dataclasses.dataclass(frozen=True)
class ReportResult:
    """What :func:`build_report` wrote.

    Attributes
    ----------
    out : Path
        The report folder.
    html, markdown, metadata : Path
        ``report.html``, ``report.md``, ``metadata.json``.
    sections : tuple of Section
        The document, in order.
    figures : dict
        Figure name to the :class:`matplotlib.figure.Figure` drawn (for inspection and tests).
    timings : dict
        Stage name to wall time in seconds.
    summary : str
        The main numbers as plain text (what the command prints).
    """

    out: Path
    html: Path
    markdown: Path
    metadata: Path
    sections: tuple
    figures: dict
    timings: dict
    summary: str


class _Stages:
    """Wall time and cache use of each stage, with a progress bar over the stages."""

    def __init__(self, names, cache, progress):
        self.cache = cache
        self.records = []
        self.bar = tqdm(total=len(names), desc="report", unit="stage", disable=not progress, leave=False)

    def run(self, name, fn):
        self.bar.set_postfix_str(name)
        hits, misses = len(self.cache.hits), len(self.cache.misses)
        start = time.perf_counter()
        value = fn()
        used = ("read back" if len(self.cache.hits) > hits else
                "computed" if len(self.cache.misses) > misses else "-")
        self.records.append({"stage": name, "seconds": time.perf_counter() - start, "cache": used})
        self.bar.update()
        return value

    def close(self):
        self.bar.close()


def _optional(module, *names):
    """``(module, None)`` if ``gbs_theory.<module>`` (or ``proofs_check...``) exists with ``names``, else ``(None, reason)``.

    Only the absence of that very module (or of a name in it) counts as "not available";
    any other import error inside it propagates, so a broken module is never hidden.
    """
    full = f"gbs_theory.{module}" if not module.startswith("proofs_check") else module
    try:
        mod = importlib.import_module(full)
    except ModuleNotFoundError as e:
        if e.name != full:
            raise
        return None, f"`{full}` is not available in this version of gbs-theory"
    missing = [n for n in names if not hasattr(mod, n)]
    if missing:
        return None, f"`{full}` does not provide {', '.join(f'`{n}`' for n in missing)} yet"
    return mod, None


def _report_noise(problem, beta_hat):
    """The learner's noise of the report: the domain's own, or with ``betahat = beta_hat``."""
    noise = problem.noise
    if beta_hat is None:
        return noise
    if noise.model == "per_action":
        return NoiseModel.per_action(beta_star=noise.beta_star, n_actions=noise.n_actions, beta_hat=beta_hat)
    return NoiseModel.aggregated(gamma_star=noise.gamma_star, gamma_hat=1 - np.asarray(beta_hat),
                                 n_actions=noise.n_actions)


def _noise_note(noise, chosen_by_default):
    if noise.is_exact:
        return ("The learner uses the exact noise model (betahat = beta*), as in the paper's experiments; with it "
                "epsilon = 0 and Theorem 2's bound does not decay (claim 4).")
    why = " (this report's default, chosen so that Theorem 2 can bite)" if chosen_by_default else ""
    return (f"The learner assumes betahat = {sections.fmt(np.max(noise.beta_hat))} while the expert errs with "
            f"beta* = {sections.fmt(np.max(noise.beta_star))}{why}; the paper's exact model (betahat = beta*) is "
            "shown beside it in the bounds section.")


def _exact(noise):
    """The same expert with a learner that knows its noise (the paper's setting)."""
    return dataclasses.replace(noise, gamma_hat=noise.gamma_star, beta_hat=noise.beta_star)


def build_report(domain="chain", out=None, *, n_trials=200, n_steps=100, seed=0, use_cache=True, beta_hat="default",
                 delta=0.05, verdict_budget=20.0, domain_params=None, cache_dir=None, progress=True, command=None):
    """Compute and write the report of one domain.

    Parameters
    ----------
    domain : str, default "chain"
        A name of :data:`gbs_theory.domains.DOMAINS`.
    out : path-like, optional
        The report folder, created if needed; default ``./<domain>``.
    n_trials, n_steps : int
        Monte-Carlo trials and queries per trial of the runs.
    seed : int
        Seeds the domain instance and the runs.
    use_cache : bool
        Read back earlier results with the same parameters (``False``: recompute).
    beta_hat : float, None or "default"
        The learner's ``betahat``: ``"default"`` takes :data:`REPORT_BETA_HAT` for the
        domain if listed, else the domain's noise; ``None`` the domain's noise.
    delta : float, default 0.05
        The confidence of Corollary 1's sample complexity.
    verdict_budget : float, default 20
        Seconds given to ``proofs_check`` for the verdicts on the statements the report
        relies on (``proofs-check`` itself defaults to 200 s for every statement); 0 skips them.
    domain_params : dict, optional
        Keyword arguments of the domain constructor (e.g. ``{"n_states": 8}``).
    cache_dir : path-like, optional
        Cache folder (default :func:`gbs_theory.report.cache.default_cache_dir`).
    progress : bool
        Show progress bars.
    command : str, optional
        The command line recorded in the metadata.

    Returns
    -------
    ReportResult
    """
    from .. import __version__

    out = Path(out if out is not None else domain)
    domain_params = dict(domain_params or {})
    owner = "build_report"
    if domain not in DOMAINS:
        fail("domain", owner, f"be one of {sorted(DOMAINS)}", repr(domain))
    n_trials = check_scalar(n_trials, "n_trials", owner, kind=numbers.Integral, low=1)
    n_steps = check_scalar(n_steps, "n_steps", owner, kind=numbers.Integral, low=1)
    seed = check_scalar(seed, "seed", owner, kind=numbers.Integral, low=0)
    delta = check_scalar(delta, "delta", owner, low=0.0, high=1.0, low_inclusive=False, high_inclusive=False)
    verdict_budget = check_scalar(verdict_budget, "verdict_budget", owner, low=0.0)
    if not (beta_hat is None or beta_hat == "default"):
        beta_hat = check_scalar(beta_hat, "beta_hat", owner, low=0.0, high=1.0)
    chosen_by_default = beta_hat == "default" and domain in REPORT_BETA_HAT
    if beta_hat == "default":
        beta_hat = REPORT_BETA_HAT.get(domain)
    cache = Cache(cache_dir, enabled=use_cache)
    stage_names = ["problem", "structure", "bounds", "verdicts", "runs", "figures", "pages"]
    stages = _Stages(stage_names, cache, progress)
    key = {"domain": domain, "domain_params": domain_params, "seed": seed}
    figures = {}
    try:
        problem = stages.run("problem", lambda: cache.get_or_compute(
            "problem", key, lambda: get_domain(domain)(rng=seed, **domain_params)))
        noise = _report_noise(problem, beta_hat)
        body = [sections.problem_section(problem, noise, _noise_note(noise, chosen_by_default))]
        structure = stages.run("structure", lambda: _structure(problem, cache, key))
        bound_sections, bounds = stages.run("bounds", lambda: _bounds_sections(problem, noise, structure, delta))
        verdicts = stages.run("verdicts", lambda: _verdicts_section(cache, seed, verdict_budget))
        runs = stages.run("runs", lambda: _runs(problem, noise, structure["coherence"], cache, key, n_trials, n_steps,
                                                progress))
        body += stages.run("figures", lambda: [
            *_structure_sections(problem, structure, out, figures), *bound_sections, verdicts,
            *_runs_sections(problem, structure, bounds, runs, n_trials, n_steps, out, figures)])
        metadata = {
            "created": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
            "command": command or f"gbs-theory report --domain {domain}",
            "parameters": {"domain": domain, **{f"domain.{k}": v for k, v in domain_params.items()},
                           "seed": seed, "n_trials": n_trials, "n_steps": n_steps, "use_cache": use_cache, "delta": delta,
                           "verdict_budget": verdict_budget,
                           "beta_hat": "domain's own" if beta_hat is None else beta_hat},
            "versions": _versions(__version__),
        }
        title = f"gbs-theory report: {problem.name}"
        html_path, md_path = out / "report.html", out / "report.md"

        def pages():
            out.mkdir(parents=True, exist_ok=True)
            doc = body + [sections.metadata_section({**metadata, "stages": stages.records})]
            html_path.write_text(to_html(title, doc))
            md_path.write_text(to_markdown(title, doc))
            return doc

        doc = stages.run("pages", pages)
    finally:
        stages.close()
    metadata["stages"] = stages.records
    meta_path = out / "metadata.json"
    meta_path.write_text(json.dumps(metadata, indent=1, default=str))
    return ReportResult(out=out, html=html_path, markdown=md_path, metadata=meta_path, sections=tuple(doc),
                        figures=figures, timings={r["stage"]: r["seconds"] for r in stages.records},
                        summary=sections.summary_text(problem, structure, bounds, runs, n_steps))


def _versions(version):
    versions = {"gbs-theory": version, "python": platform.python_version()}
    for name in ("numpy", "scipy", "networkx", "matplotlib", "cvxpy"):
        mod = sys.modules.get(name) or importlib.import_module(name)
        versions[name] = getattr(mod, "__version__", "?")
    return versions


GRAPH_MAX_CELLS = 80
"""Largest number of cells for which the 1-neighbour graph is drawn (beyond it, nobody can read it)."""


@dataclasses.dataclass(frozen=True)
class Outcome:
    """The result of one library call of a stage, or why it could not be made.

    Attributes
    ----------
    value : object
        The library's result (None when ``missing``).
    warnings : tuple of str
        The warnings the call issued (shown in the report rather than hidden).
    missing : str or None
        Why the call could not be made: the library module is not there yet.
    """

    value: object = None
    warnings: tuple = ()
    missing: str = None


class _Missing(Exception):
    """A library module that a stage needs (directly or through another module) is not there yet."""


def _attempt(module, names, compute, cache=None, kind=None, key=None):
    """Run ``compute(mod)`` with ``gbs_theory.<module>`` if it provides ``names``, cached under ``(kind, key)``.

    A module missing deeper down (the bounds need the coherence LP) also makes the outcome
    "missing", naming that module; such outcomes are never cached.
    """
    mod, why = _optional(module, *names)
    if mod is None:
        return Outcome(missing=why)

    def run():
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                value = compute(mod)
            except ModuleNotFoundError as e:
                if not (e.name or "").startswith(("gbs_theory.", "proofs_check")):
                    raise
                raise _Missing(f"`{e.name}`, which it needs, is not available in this version of gbs-theory") from e
        return Outcome(value=value, warnings=tuple(f"{w.category.__name__}: {w.message}" for w in caught))

    try:
        return run() if cache is None else cache.get_or_compute(kind, key, run)
    except _Missing as e:
        return Outcome(missing=str(e))


def _neighborhood(mod, hs):
    """Neighborliness and, for small spaces, a drawing of the 1-neighbour graph (networkx layout)."""
    import networkx as nx

    graph = mod.neighbor_graph(hs, k=1)
    result = {"neighborliness": mod.neighborliness(hs), "n_edges": graph.number_of_edges(), "drawing": None}
    if hs.n_cells <= GRAPH_MAX_CELLS:
        pos = nx.kamada_kawai_layout(graph) if graph.number_of_edges() else nx.circular_layout(graph)
        result["drawing"] = {
            "nodes": [{"id": int(i), "x": float(pos[i][0]), "y": float(pos[i][1])} for i in graph.nodes],
            "edges": [{"u": int(u), "v": int(v), "distance": int(d)} for u, v, d in graph.edges(data="distance")],
        }
    return result


def _structure(problem, cache, key):
    """Neighbourhood and coherence of the problem's space, each cached."""
    hs = problem.hypotheses
    return {
        "neighborhood": _attempt("neighborhood", ("neighbor_graph", "neighborliness"),
                                 lambda mod: _neighborhood(mod, hs), cache, "neighborhood", key),
        "coherence": _attempt("coherence", ("coherence",), lambda mod: mod.coherence(hs), cache, "coherence", key),
    }


def _structure_sections(problem, structure, out, figures):
    graph_figure = None
    drawing = structure["neighborhood"].value and structure["neighborhood"].value["drawing"]
    if drawing:
        fig = neighbor_graph_figure(drawing, title=f"1-neighbour graph on the {problem.hypotheses.n_cells} cells")
        figures["neighbor_graph"] = fig
        graph_figure = write_figure(fig, out, "neighbor_graph",
                                    "The 1-neighbour graph (Definition 1): an edge joins two cells on which exactly "
                                    "one hypothesis has different optimal action sets.", drawing)
    return [sections.structure_section(problem.hypotheses, structure["neighborhood"], structure["coherence"],
                                       graph_figure, GRAPH_MAX_CELLS)]


def _bound_numbers(mod, problem, noise, structure, delta):
    """The conditions report, epsilon in both forms and Corollary 1's sample complexity for one noise model."""
    from ..conditions import conditions

    hs = problem.hypotheses
    coherence, neighborhood = structure["coherence"], structure["neighborhood"]
    report = conditions(hs, noise, problem.true_hypothesis,
                            c_star=None if coherence.missing else coherence.value.c_star,
                            neighborliness=None if neighborhood.missing else neighborhood.value["neighborliness"])
    return {"noise": noise, "conditions": report, "epsilon": mod.epsilon(noise),
            "epsilon_printed": mod.epsilon_printed(noise),
            "sample_complexity": mod.sample_complexity(delta, report.lambda_theorem2, hs.n_hypotheses,
                                                       float(hs.prior[problem.true_hypothesis]))}


def _bounds(problem, noise, structure, delta):
    """The bound numbers of the report's noise and, if different, of the exact noise model."""
    names = ("epsilon", "epsilon_printed", "sample_complexity", "theorem2_bound")
    noises = {"report": noise} if noise.is_exact else {"report": noise, "exact": _exact(noise)}
    return {k: _attempt("bounds", names, lambda mod, n=n: _bound_numbers(mod, problem, n, structure, delta))
            for k, n in noises.items()}


def _bounds_sections(problem, noise, structure, delta):
    bounds = _bounds(problem, noise, structure, delta)
    return [sections.conditions_section(bounds), sections.bounds_section(bounds, delta)], bounds


VERDICT_IDS = ("lemma1", "lemma2", "theorem1", "theorem2", "corollary1", "eq9",
               "claim2", "claim3", "claim4", "claim5", "claim6", "claim9")
"""The ``proofs_check`` statements and claims that bear on what a domain report shows."""


def _verdicts_section(cache, seed, budget):
    """The verdicts of ``proofs_check`` on the statements this report relies on, run within ``budget`` seconds.

    A budget of 0 skips them (a quick report); the section then says so.
    """
    if budget == 0:
        return Section("verdicts", sections.VERDICTS_TITLE, (Paragraph(
            "Not run: the verdict budget is 0 s (`--verdict-budget 0`). Run `proofs-check` for every statement's "
            "verdict."),), available=False)

    def run(mod):
        results, errors = mod.run_checks(VERDICT_IDS, budget=budget, seed=seed)
        return {"results": results, "errors": errors}

    outcome = _attempt("proofs_check.registry", ("run_checks",), run, cache, "verdicts",
                       {"ids": VERDICT_IDS, "budget": budget, "seed": seed})
    return sections.verdicts_section(outcome, budget, seed)


def _learners(mod, coherence):
    """The report's learners, labelled; GBS v1 repaired needs c* and is left out without it."""
    learners = {"GBS-IRL v1 (as printed, W > c_t)": mod.GBS(version=1)}
    if not coherence.missing:
        learners["GBS-IRL v1 repaired (W > c*)"] = mod.GBS(version=1, threshold="c_star",
                                                           c_star=float(coherence.value.c_star))
    learners.update({"GBS-IRL v2": mod.GBS(version=2), "IQBC": mod.IQBC(), "random sampling": mod.RandomQueries()})
    return learners


EXACT_LABEL = "GBS-IRL v1, exact model (betahat = beta*)"


def _runs(problem, noise, coherence, cache, key, n_trials, n_steps, progress):
    """Monte-Carlo runs of every learner (and of GBS v1 under the exact model), summarised and cached.

    The runs write their trials under the cache as they finish (an interrupted report resumes
    them); their summaries are cached too, so a second report reads them back directly.
    """
    strategies, why = _optional("strategies", "GBS", "IQBC", "RandomQueries")
    if strategies is None:
        return Outcome(missing=why)
    learners = _learners(strategies, coherence)
    params = {**key, "n_trials": n_trials, "n_steps": n_steps, "learners": list(learners),
              "noise": {f: np.asarray(getattr(noise, f)).tolist()
                        for f in ("model", "gamma_star", "beta_star", "gamma_hat", "beta_hat")}}

    def run(mod):
        folder = cache.directory("runs", params)
        result = mod.run_experiment(problem, learners, n_trials=n_trials, n_steps=n_steps, seed=key["seed"],
                                    noise=noise, directory=folder, progress=progress)
        summaries = {name: result.summary(name) for name in learners}
        if not noise.is_exact:
            exact = mod.run_experiment(problem, {EXACT_LABEL: strategies.GBS(version=1)}, n_trials=n_trials,
                                       n_steps=n_steps, seed=key["seed"], noise=_exact(noise), directory=folder,
                                       progress=progress)
            summaries[EXACT_LABEL] = exact.summary(EXACT_LABEL)
        return {"summaries": summaries}

    return _attempt("experiment", ("run_experiment",), run, cache, "summaries", params)


def _runs_sections(problem, structure, bounds, runs, n_trials, n_steps, out, figures):
    curve = None
    report_bound = bounds["report"]
    if not report_bound.missing:
        hs = problem.hypotheses
        curve = _attempt("bounds", ("theorem2_bound",), lambda mod: mod.theorem2_bound(
            np.arange(n_steps + 1), report_bound.value["conditions"].lambda_theorem2, hs.n_hypotheses,
            float(hs.prior[problem.true_hypothesis])))
    blocks_error, blocks_learning = [], []
    if runs.missing and (curve is None or curve.missing):
        return [unavailable("error", ERROR_TITLE, "gbs_theory.experiment", runs.missing),
                unavailable("learning", LEARNING_TITLE, "gbs_theory.experiment", runs.missing)]
    table, empirical, drawn = _error_table(report_bound, curve, runs)
    if table is not None:
        fig = error_bound_figure(table, empirical, drawn, floor=0.5 / n_trials,
                                 title=f"{problem.name}: Theorem 2 against P[h_t != h*]")
        figures["error_vs_bound"] = fig
        blocks_error.append(write_figure(
            fig, out, "error_vs_bound",
            f"Empirical P[h_t != h*] over {n_trials} trials with 95% Wilson intervals (shaded), log scale; "
            f"estimates of 0 sit on the bottom edge. Black: Theorem 2's bound as printed, |H|(1 - lambda)^t, and "
            f"as its proof gives it, C_0(1 - lambda)^t (claim 5), where they say something.", table))
    sections_out = [sections.error_section(ERROR_TITLE, report_bound, curve, runs, blocks_error)]
    if runs.missing:
        sections_out.append(unavailable("learning", LEARNING_TITLE, "gbs_theory.experiment", runs.missing))
    else:
        summaries = runs.value["summaries"]
        for name, metric, ylabel in (("accuracy", "accuracy", "accuracy (x n. states)"),
                                     ("value_loss", "value_loss", "value loss")):
            table = {"t": summaries[next(iter(summaries))].steps,
                     **{label: getattr(s, metric) for label, s in summaries.items()}}
            fig = curves_figure(table, "t", list(summaries), ylabel=ylabel,
                                title=f"{problem.name}: {ylabel} (mean of {n_trials} trials)")
            figures[name] = fig
            blocks_learning.append(write_figure(
                fig, out, name, f"Mean {ylabel} of the learner's greedy policy against the number of queries, as "
                                f"in the paper's Figures 1-2 ({n_trials} trials).", table))
        sections_out.append(sections.learning_section(LEARNING_TITLE, summaries, blocks_learning, n_steps))
    return sections_out


def _error_table(report_bound, curve, runs):
    """The table of the error figure: ``t``, each learner's error with its interval, the bounds that bite."""
    drawn = []
    table = {}
    if curve is not None and not curve.missing:
        if report_bound.value["conditions"].statement("theorem2").applies:
            table = {"t": curve.value.t, "|H|(1-lambda)^t (printed)": curve.value.printed,
                     "C_0(1-lambda)^t (proof)": curve.value.proved}
            drawn = list(table)[1:]
    empirical = []
    if not runs.missing:
        for label, s in runs.value["summaries"].items():
            table.update({"t": s.steps, label: s.error_rate, f"{label} lo": s.error_low, f"{label} hi": s.error_high})
            empirical.append(label)
    if not empirical:
        return None, [], []
    return table, empirical, drawn


ERROR_TITLE = "Theorem 2 against the empirical error"
LEARNING_TITLE = "Policy accuracy and value loss"
