"""``gbs-theory figures``: the paper's Figures 1, 2, 3, 4, 8, 10 and 11 from their stated protocols.

Each figure is a :class:`PaperFigure`: its protocol as the paper's Section 4 states it, the
*settings* it needs (problems, learners, steps), its *panels* (which metric of which
setting, as the paper's sub-figures (a), (b), ...), and the numbers the paper's text gives
(only axis ranges and a few sentences: the extracted text carries no curve values), which
the page sets beside ours. Every run is :func:`gbs_theory.experiment.run_experiment`,
resumed from the cache; trials of the 10 MDPs of a size are pooled by
:func:`gbs_theory.summary.summarize`.

Choices the paper leaves open, fixed here and stated on the page:

* "GBS-IRL" is Algorithm 1 as printed (``GBS(version=1)``): the experiments run a fixed
  100 (or 50) queries, which Algorithm 3's stopping rule would not, and the learner's
  update is the domain's noise model (eq. 10 with ``gamma* = 0.9``, exact, as Section 4
  says);
* the reward noise of Section 4.2 is ``sigma = REWARD_SIGMA`` (eq. 11, the paper gives none);
* Figure 11 pools the trials of ``n_problems`` grids, each with its own reward sample: on one
  sample the active reward queries ask the same states in every trial (every answer away
  from the goal is about 0), so they find r*'s goal in all trials or in none, and one
  sample would show where its goal falls in that order rather than how the rule does
  (:mod:`gbs_theory.strategies.reward_queries`);
* Figure 3 times 10 trials of 50 queries on one MDP of each size (it shows computation
  time, which needs no more), the total of a trial's step times, batched as our runs are.
"""

import dataclasses
import json
import numbers
import time
from pathlib import Path

import numpy as np

from .. import strategies
from .._validation import check_scalar, fail
from ..domains import get_domain
from ..experiment import run_experiment
from ..summary import summarize
from .cache import Cache
from .document import Paragraph, Section, Table, fmt
from .figures import curves_figure, times_figure, write_figure
from .folders import writable_folder
from .metadata import run_metadata
from .progress import WorkProgress, format_duration, in_terminal, progress_bar
from .protocols import PROTOCOLS, estimate_cost
from .render import to_html, to_markdown
from .sections import metadata_section

__all__ = ["build_figures", "FiguresResult", "PaperFigure", "PAPER_FIGURES", "REWARD_SIGMA"]

REWARD_SIGMA = 0.1
"""The expert's reward noise ``sigma`` of eq. (11) in the Section 4.2 runs: ``u ~ N(r*(x), sigma / 2)``."""

FIG3_TRIALS, FIG3_STEPS = 10, 50
"""Trials and queries of each timing run of Figure 3."""


@dataclasses.dataclass(frozen=True)
class Setting:
    """One experimental condition: a family of problems and the learners run on each.

    Attributes
    ----------
    key : str
    domain : str
        A name of :data:`gbs_theory.domains.DOMAINS`.
    params : dict
        Keyword arguments of the domain constructor.
    n_problems : int or None
        Independent instances (the paper's 10 random MDPs per size); None for 1.
    learners : tuple of str
        Keys of :func:`_learners`.
    n_steps : int
    reward_feedback : bool
        Whether some learner asks for rewards (``sigma = REWARD_SIGMA``).
    """

    key: str
    domain: str
    params: dict
    n_problems: int
    learners: tuple
    n_steps: int
    reward_feedback: bool = False


@dataclasses.dataclass(frozen=True)
class Panel:
    """A sub-figure: ``metric`` ("accuracy" or "value_loss") of every learner of one setting."""

    label: str
    setting: str
    metric: str
    title: str
    paper: str


@dataclasses.dataclass(frozen=True)
class PaperFigure:
    """One of the paper's figures: protocol, settings, panels and the paper's stated numbers."""

    number: str
    title: str
    protocol: str
    settings: tuple
    panels: tuple
    paper_notes: tuple = ()
    timing: bool = False


_SMALL = ("GBS-IRL", "IQBC", "EMG")
_LARGE = ("GBS-IRL", "IQBC")
_YLABEL = {"accuracy": "accuracy (x n. states)", "value_loss": "value loss"}
_STYLES = {"IQBC": ":"}
"""The paper draws GBS-IRL solid and IQBC dotted (Figs. 4 and 8)."""


def _random(n_states, n_actions, learners, n_steps, n_problems=10):
    return Setting(f"random-{n_states}x{n_actions}", "random", {"n_states": n_states, "n_actions": n_actions},
                   n_problems, learners, n_steps)


def _pair(setting, letter_acc, letter_vl, name, paper_acc, paper_vl):
    return (Panel(letter_acc, setting.key, "accuracy", f"Policy accuracy ({name})", paper_acc),
            Panel(letter_vl, setting.key, "value_loss", f"Value loss ({name})", paper_vl))


_F1 = _random(10, 5, _SMALL, 50)
_F2 = _random(10, 10, _SMALL, 100)
_F4 = {(x, a): _random(x, a, _LARGE, 100) for x in (50, 100) for a in (5, 10)}
_F8 = {name: Setting(name, name, {}, None, _LARGE, 100) for name in ("puddle", "trap", "driver")}
_F10 = Setting("grid-random-feedback", "grid", {}, None, ("random actions", "random rewards",
                                                          "random actions and rewards"), 100, True)
_F11 = {shaped: Setting(f"grid-{'dense' if shaped else 'sparse'}", "grid", {"shaped": shaped}, 10,
                        ("active reward sampling", "GBS-IRL", "random reward sampling"), 100, True)
        for shaped in (False, True)}
_F3 = tuple(Setting(f"timing-{x}x{a}", "random", {"n_states": x, "n_actions": a}, None, _SMALL, FIG3_STEPS)
            for x, a in ((10, 5), (10, 10), (50, 5), (50, 10), (100, 5), (100, 10)))

PAPER_FIGURES = (
    PaperFigure("1", "Random MDPs, |X| = 10, |A| = 5",
                "10 random MDPs, 200 trials each, 50 queries; GBS-IRL, IQBC and EMG; policy accuracy (a) and value "
                "loss (b).", (_F1,), _pair(_F1, "a", "b", "10 x 5", "axis 5 .. 10", "axis 0 .. 12"),
                ("GBS-IRL slightly outperforms the other two; the differences from IQBC are smaller than from "
                 "EMG.",)),
    PaperFigure("2", "Random MDPs, |X| = 10, |A| = 10",
                "10 random MDPs, 200 trials each, 100 queries; GBS-IRL, IQBC and EMG.", (_F2,),
                _pair(_F2, "a", "b", "10 x 10", "axis 2 .. 8", "axis 0 .. 16")),
    PaperFigure("3", "Computation time against problem dimension",
                "Average total computation time of GBS-IRL, IQBC and EMG for problems of different dimensions "
                f"|X| x |A| (ours: one random MDP per size, {FIG3_TRIALS} trials of {FIG3_STEPS} queries).", _F3, (),
                ("Time axis 0 .. 1200 s over dimensions 10 .. 10^5; EMG is many times slower than the others, "
                 "growing with |X| x |A|.",), timing=True),
    PaperFigure("4", "Medium random MDPs, |X| in {50, 100}, |A| in {5, 10}",
                "10 random MDPs per size, 200 trials each, 100 queries; GBS-IRL and IQBC.", tuple(_F4.values()),
                (*_pair(_F4[50, 5], "a", "d", "50 x 5", "axis 15 .. 50", "axis -2 .. 14"),
                 *_pair(_F4[100, 5], "b", "e", "100 x 5", "axis 50 .. 100", "axis -2 .. 10"),
                 *_pair(_F4[50, 10], "c", "f", "50 x 10", "axis 20 .. 50", "axis -2 .. 10"),
                 *_pair(_F4[100, 10], "g", "h", "100 x 10", "axis 30 .. 100", "axis -2 .. 10")),
                ("IQBC deteriorates more with the number of actions than GBS-IRL.",)),
    PaperFigure("8", "Puddle world, trap world, driver",
                "200 trials, 100 queries; GBS-IRL and IQBC.", tuple(_F8.values()),
                (*_pair(_F8["puddle"], "a", "d", "puddle world", "axis 330 .. 400", "axis 0 .. 2"),
                 *_pair(_F8["trap"], "b", "e", "trap world", "axis 650 .. 900", "axis -0.2 .. 0.8"),
                 *_pair(_F8["driver"], "c", "f", "driver", "axis 2,000 .. 18,000", "axis 0 .. 30")),
                ("The driver domain needs about 10 queries for GBS-IRL to single out h*, the trap world about 20.",)),
    PaperFigure("10", "Grid world: reward and action feedback, random sampling",
                "19 x 10 grid world, 100 steps, each adding one random state-action or state-reward sample; value "
                f"loss (ours: reward noise sigma = {REWARD_SIGMA}).", (_F10,),
                (Panel("", _F10.key, "value_loss", "Value loss with random feedback", "axis 0 .. 180"),),
                ("All three kinds of demonstration slowly improve the learner; action samples are generally more "
                 "informative.",)),
    PaperFigure("11", "Grid world: active reward queries, sparse against dense (shaped) reward",
                "19 x 10 grid world, 100 queries: active reward sampling, GBS-IRL (action queries) and random "
                f"reward sampling; (a) sparse r*, (b) shaped r* (ours: sigma = {REWARD_SIGMA}, trials of several "
                "grids pooled, each with its own reward sample).", tuple(_F11.values()),
                (Panel("a", _F11[False].key, "value_loss", "Value loss, sparse reward", "axis 2 .. 10"),
                 Panel("b", _F11[True].key, "value_loss", "Value loss, shaped reward", "axis 0 .. 6")),
                ("With the shaped reward convergence is extremely fast even with random sampling; with the sparse "
                 "one all methods do poorly, the active one slightly better.",)),
)


def _learners(names):
    """The learners of the figures by their labels (module notes for the choices)."""
    table = {
        "GBS-IRL": lambda: strategies.GBS(version=1),
        "IQBC": strategies.IQBC,
        "EMG": strategies.EMG,
        "random actions": lambda: strategies.RandomQueries(feedback="action"),
        "random rewards": lambda: strategies.RandomQueries(feedback="reward"),
        "random actions and rewards": lambda: strategies.RandomQueries(feedback="both"),
        "active reward sampling": strategies.RewardQueries,
        "random reward sampling": lambda: strategies.RandomQueries(feedback="reward"),
    }
    return {name: table[name]() for name in names}


@dataclasses.dataclass(frozen=True)
class FiguresResult:
    """What :func:`build_figures` wrote; ``summary`` is the plain-text table of the main numbers."""

    out: Path
    html: Path
    markdown: Path
    sections: tuple
    figures: dict
    summary: str
    timings: dict


def _problem(cache, setting, index, seed):
    params = {"domain": setting.domain, "params": setting.params, "index": index, "seed": seed}
    rng = [seed, index] if setting.n_problems else seed
    return cache.get_or_compute("problem", params, lambda: get_domain(setting.domain)(rng=rng, **setting.params))


def _plan(settings, protocol):
    """``(setting, n_trials, n_steps, n_instances)`` of each setting under ``protocol``."""
    plan = []
    for setting in settings:
        steps = setting.n_steps if protocol.n_steps is None else min(protocol.n_steps, setting.n_steps)
        trials = min(protocol.n_trials, FIG3_TRIALS) if _is_timing(setting) else protocol.n_trials
        plan.append((setting, trials, steps, protocol.n_problems if setting.n_problems else 1))
    return plan


def _is_timing(setting):
    return setting.key.startswith("timing-")


def _run_setting(setting, problems, n_trials, steps, seed, cache, execution, tracker):
    """Pooled summaries per learner (trials of every instance together) and mean total time per trial.

    ``execution`` is ``{"n_jobs": ..., "client": ...}`` for :func:`run_experiment` (timing
    settings always run in this process, alone); ``tracker`` a :class:`WorkProgress` told
    of each instance as it finishes.
    """
    learners = _learners(setting.learners)
    folder = cache.directory("runs", {"setting": setting.key, "seed": seed})
    records = {name: [] for name in learners}
    computed = {name: 0 for name in learners}
    where = {"n_jobs": 1, "client": None} if _is_timing(setting) else execution
    for i, problem in enumerate(problems):
        result = run_experiment(problem, learners, n_trials=n_trials, n_steps=steps, seed=seed, directory=folder,
                                sigma=REWARD_SIGMA if setting.reward_feedback else None,
                                progress=in_terminal(tracker.enabled), **where)
        for name in learners:
            records[name].append(result.records[name])
            computed[name] += result.n_computed[name]
        tracker.finished(f"{setting.key} #{i + 1}", computed=any(result.n_computed.values()))
    pooled = {name: summarize(np.concatenate([r.map_correct for r in rs]), np.concatenate([r.accuracy for r in rs]),
                              np.concatenate([r.value_loss for r in rs])) for name, rs in records.items()}
    seconds = {name: float(np.mean(np.concatenate([r.time.sum(axis=1) for r in rs]))) for name, rs in records.items()}
    total = {name: float(sum(r.time.sum() for r in rs)) for name, rs in records.items()}
    return {"summaries": pooled, "seconds_per_trial": seconds, "n_problems": len(problems), "n_trials": n_trials,
            "n_steps": steps, "learner_seconds": total, "trials_computed": computed}


SINGLED_OUT = 0.05
"""A learner has singled out h* (Fig. 8's sentence) once its empirical P[h_t != h*] is at most this."""


def _first_step_below(summary, level):
    below = np.flatnonzero(summary.error_rate <= level)
    return int(below[0]) if below.size else None


def _curve_numbers(summary, metric):
    y = np.round(getattr(summary, metric), 6)
    return f"{fmt(y[0], 4)} -> {fmt(y[-1], 4)} (range {fmt(y.min(), 4)} .. {fmt(y.max(), 4)})"


def _figure_section(spec, runs, out, figures):
    """The page section of one paper figure: protocol, panels, and the paper's numbers beside ours."""
    blocks = [Paragraph(f"Protocol: {spec.protocol}")]
    rows = []
    if spec.timing:
        learners = spec.settings[0].learners
        dims = np.array([s.params["n_states"] * s.params["n_actions"] for s in spec.settings])
        table = {"dimension": dims, **{name: np.array([runs[s.key]["seconds_per_trial"][name] for s in spec.settings])
                                       for name in learners}}
        fig = times_figure(table, "dimension", list(learners), xlabel="dimension (n. states x n. actions)",
                           ylabel="total computation time per trial (s)", title="Figure 3: computation time")
        name = "fig3"
        figures[name] = fig
        blocks.append(write_figure(fig, out, name, "Figure 3 (ours): mean total time of one trial's queries and "
                                   "updates, batched as our runs are.", table))
        rows += [(f"{s.params['n_states']} x {s.params['n_actions']}", "(curve only)",
                  ", ".join(f"{n} {runs[s.key]['seconds_per_trial'][n]:.3g} s" for n in learners))
                 for s in spec.settings]
    for panel in spec.panels:
        run = runs[panel.setting]
        summaries = run["summaries"]
        table = {"t": next(iter(summaries.values())).steps,
                 **{label: getattr(sm, panel.metric) for label, sm in summaries.items()}}
        name = f"fig{spec.number}{panel.label}"
        fig = curves_figure(table, "t", list(summaries), ylabel=_YLABEL[panel.metric], styles=_STYLES,
                            title=f"Figure {spec.number}{f'({panel.label})' if panel.label else ''}: {panel.title}")
        figures[name] = fig
        blocks.append(write_figure(
            fig, out, name, f"Figure {spec.number}{f'({panel.label})' if panel.label else ''} (ours): "
                            f"{panel.title}, mean of {run['n_trials']} trials x {run['n_problems']} instance(s).",
            table))
        rows += [(f"({panel.label}) {panel.title}" if panel.label else panel.title, panel.paper,
                  "; ".join(f"{label}: {_curve_numbers(sm, panel.metric)}" for label, sm in summaries.items()))]
    blocks.append(Table(("panel", "paper (text)", "ours"), rows,
                        caption="The paper's text gives only axis ranges and a few sentences, set here beside our "
                                "curves' first and last values and ranges."))
    singled = [(key, label, _first_step_below(sm, SINGLED_OUT))
               for key in dict.fromkeys(p.setting for p in spec.panels)
               for label, sm in runs[key]["summaries"].items()]
    if singled:
        blocks.append(Table(("setting", "learner", f"first t with P[h_t != h*] <= {SINGLED_OUT}"),
                            [(k, label, "not within the run" if t is None else t) for k, label, t in singled]))
    blocks += [Paragraph(f"The paper says: {note}") for note in spec.paper_notes]
    return Section(f"figure{spec.number}", f"Figure {spec.number}: {spec.title}", tuple(blocks))


def _time_section(plan, runs, stages, protocol, execution):
    """Where the time went: each setting's wall time and each learner's summed query and update time."""
    rows = []
    for (setting, trials, steps, count), stage in zip(plan, stages):
        run = runs[setting.key]
        learners = ", ".join(f"{name} {fmt(sec, 3)} s" for name, sec in run["learner_seconds"].items())
        computed = sum(run["trials_computed"].values())
        rows.append((setting.key, f"{count} x {trials} x {steps}", f"{stage['seconds']:.1f}",
                     f"{computed} of {count * trials * len(run['learner_seconds'])}", learners))
    total = sum(stage["seconds"] for stage in stages)
    where = ("this process" if execution["client"] is None and execution["n_jobs"] == 1 else
             f"{execution['n_jobs']} local worker processes" if execution["client"] is None else
             "a Dask cluster")
    return Section("time", "Where the time goes", (
        Paragraph(f"Protocol {protocol.name}: {protocol.description}. Runs on {where} (Figure 3's timing runs "
                  f"always in this process, alone); {total:.1f} s of wall time in the runs, "
                  f"{format_duration(total)}."),
        Table(("setting", "instances x trials x queries", "wall (s)", "trials computed", "learners' query and update "
               "time, summed over trials (s)"), rows,
              caption="Trials read back from the cache cost no wall time here; the learners' times are those "
                      "measured when each trial was computed."),
    ))


def build_figures(out="figures", *, protocol="paper", n_trials=None, n_problems=None, n_steps=None, seed=0,
                  use_cache=True, only=None, cache_dir=None, n_jobs=1, client=None, progress=True, command=None):
    """Regenerate the paper's Figures 1, 2, 3, 4, 8, 10 and 11 and write them with a page comparing numbers.

    Parameters
    ----------
    out : path-like, default "figures"
        The folder: ``figures.html`` (self-contained), ``figures.md``, ``figures/*.png|svg``,
        ``data/*.csv``, ``metadata.json``.
    protocol : str, default "paper"
        A name of :data:`gbs_theory.report.protocols.PROTOCOLS`: ``"paper"`` runs the
        paper's 200 trials per learner and instance and 10 random MDPs per size, ``"quick"``
        a preview.
    n_trials : int, optional
        Overrides the protocol's trials per learner and instance. Figure 3 uses at most
        :data:`FIG3_TRIALS`.
    n_problems : int, optional
        Overrides the protocol's random MDPs per size.
    n_steps : int, optional
        Cap on the queries per trial (default: each figure's own, 50 or 100).
    seed : int
    use_cache : bool
        Read back finished runs (and every finished batch of 50 trials of an interrupted
        one) from the cache; a rerun resumes where the last one stopped.
    only : sequence of str, optional
        Figure numbers to make (default all).
    cache_dir : path-like, optional
    n_jobs : int, default 1
        Local worker processes for the trials (joblib).
    client : dask.distributed.Client, optional
        Run the trials on this Dask cluster instead (``n_jobs`` is then ignored); the
        batches come back to this process, which stores them, so the workers need no
        shared disk.
    progress : bool
        Bars in a terminal, one line per finished run elsewhere, each with an estimate of
        the time left (:class:`gbs_theory.report.progress.WorkProgress`).
    command : str, optional

    Returns
    -------
    FiguresResult
    """
    owner = "build_figures"
    if not isinstance(protocol, str) or protocol not in PROTOCOLS:
        fail("protocol", owner, f"be one of {sorted(PROTOCOLS)}", repr(protocol))
    overrides = {}
    for name, value in (("n_trials", n_trials), ("n_problems", n_problems), ("n_steps", n_steps)):
        if value is not None:
            overrides[name] = check_scalar(value, name, owner, kind=numbers.Integral, low=1)
    chosen = PROTOCOLS[protocol].overridden(**overrides)
    seed = check_scalar(seed, "seed", owner, kind=numbers.Integral, low=0)
    n_jobs = check_scalar(n_jobs, "n_jobs", owner, kind=numbers.Integral, low=1)
    numbers_known = [f.number for f in PAPER_FIGURES]
    if only is not None and (isinstance(only, str) or not set(map(str, only)) <= set(numbers_known)):
        fail("only", owner, f"be a sequence of figure numbers among {numbers_known}", repr(only))
    out = writable_folder(out, "out", owner)
    cache = Cache(cache_dir, enabled=use_cache)
    writable_folder(cache.root, "cache_dir", owner)
    wanted = [f for f in PAPER_FIGURES if only is None or f.number in {str(o) for o in only}]
    plan = _plan(list({s.key: s for f in wanted for s in f.settings}.values()), chosen)
    figures, stages, runs = {}, [], {}
    start = time.perf_counter()
    bar = progress_bar(sum(count for *_, count in plan), "figures: problems", "problem", progress)
    problems = {}
    for setting, _, _, count in plan:
        problems[setting.key] = []
        for i in range(count):
            problems[setting.key].append(_problem(cache, setting, i, seed))
            bar.update()
    bar.close()
    stages.append({"stage": "problems", "seconds": time.perf_counter() - start,
                   "cache": "read back" if cache.hits else "computed"})
    weights = [estimate_cost(p.hypotheses.n_states, p.hypotheses.n_actions, p.hypotheses.n_hypotheses,
                             setting.learners, trials, steps)
               for setting, trials, steps, _ in plan for p in problems[setting.key]]
    tracker = WorkProgress(weights, "figures: runs", enabled=progress)
    execution = {"n_jobs": n_jobs, "client": client}
    run_stages = []
    for setting, trials, steps, _ in plan:
        start = time.perf_counter()
        runs[setting.key] = _run_setting(setting, problems[setting.key], trials, steps, seed, cache, execution,
                                         tracker)
        run_stages.append({"stage": f"runs {setting.key}", "seconds": time.perf_counter() - start,
                           "cache": "computed" if any(runs[setting.key]["trials_computed"].values())
                           else "read back"})
    tracker.close()
    stages += run_stages
    body = [_figure_section(spec, runs, out, figures) for spec in wanted]
    metadata = run_metadata(command or "gbs-theory figures", {
        "protocol": chosen.name, "n_trials": chosen.n_trials, "n_problems": chosen.n_problems,
        "n_steps": "each figure's" if chosen.n_steps is None else chosen.n_steps,
        "seed": seed, "use_cache": use_cache, "cache_dir": str(cache.root), "reward sigma": REWARD_SIGMA,
        "workers": "Dask cluster" if client is not None else n_jobs, "figures": " ".join(f.number for f in wanted)})
    metadata["stages"] = stages
    doc = body + [_time_section(plan, runs, run_stages, chosen, execution), metadata_section(metadata)]
    title = "gbs-theory: the paper's figures reproduced"
    html_path, md_path = out / "figures.html", out / "figures.md"
    html_path.write_text(to_html(title, doc))
    md_path.write_text(to_markdown(title, doc))
    (out / "metadata.json").write_text(json.dumps(metadata, indent=1, default=str))
    return FiguresResult(out=out, html=html_path, markdown=md_path, sections=tuple(doc), figures=figures,
                         summary=_summary_text(doc), timings={s["stage"]: s["seconds"] for s in stages})


def _summary_text(doc):
    """The figures' comparison tables as plain text (what the command prints)."""
    lines = []
    for section in doc:
        if section.key == "metadata":
            continue
        lines.append(section.title)
        for block in section.blocks:
            if isinstance(block, Table):
                lines += ["  " + " | ".join(row) for row in block.rows]
    return "\n".join(lines)
