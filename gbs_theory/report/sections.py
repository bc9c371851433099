"""The sections of a domain report, each formatted from results the library computed.

Each function takes library results (a :class:`~gbs_theory.problem.Problem`, a coherence
result, the conditions report, run summaries) and returns a
:class:`~gbs_theory.report.document.Section`; none computes a number of its own beyond
formatting. Figures are drawn by :mod:`gbs_theory.report.figures` from tables whose every
column is a library result.
"""

import numpy as np

from .document import Paragraph, Preformatted, Section, Table, fmt, unavailable

__all__ = ["problem_section", "structure_section", "conditions_section", "bounds_section", "verdicts_section",
           "error_section", "learning_section", "metadata_section", "noise_rows", "warning_blocks", "vacuity",
           "report_steps"]


def noise_rows(noise):
    """Table rows describing a :class:`~gbs_theory.noise.NoiseModel`."""
    def value(v):
        return fmt(v) if np.ndim(v) == 0 else f"per cell, {fmt(np.min(v))} .. {fmt(np.max(v))}"

    return [
        ("noise model", f"{noise.model} ({'eq. 6' if noise.model == 'per_action' else 'eq. 10'})"),
        ("expert gamma*, beta*", f"{value(noise.gamma_star)}, {value(noise.beta_star)}"),
        ("learner gammahat, betahat", f"{value(noise.gamma_hat)}, {value(noise.beta_hat)}"),
        ("noise level alpha = sup beta*", fmt(noise.alpha)),
        ("exact noise model (betahat = beta*)", fmt(noise.is_exact)),
    ]


def problem_section(problem, noise, noise_note):
    """The problem: sizes before and after merging, cells, prior, noise (``noise`` is the report's)."""
    hs = problem.hypotheses
    prior = hs.prior
    uniform = bool(np.allclose(prior, prior[0], rtol=0, atol=1e-12))
    h_star = problem.true_hypothesis
    rows = [
        ("domain", problem.name),
        ("states |X|", hs.n_states),
        ("actions |A| = m", hs.n_actions),
        ("discount", fmt(problem.mdp.gamma)),
        ("rewards sampled (|H| before merging)", problem.rewards.shape[0]),
        ("hypotheses |H| (identical greedy policies merged)", hs.n_hypotheses),
        ("cells N (coarsest partition)", hs.n_cells),
        ("Assumption 1 (one optimal action per cell)", "holds" if hs.satisfies_assumption1() else "fails"),
        ("true hypothesis h*", f"index {h_star}, prior p_0(h*) = {fmt(prior[h_star])}"),
        ("prior", "uniform" if uniform else f"not uniform: min {fmt(prior.min())}, max {fmt(prior.max())}"),
        *noise_rows(noise),
    ]
    blocks = [Paragraph(problem.description), Table(("quantity", "value"), rows)]
    if noise_note:
        blocks.append(Paragraph(noise_note))
    return Section("problem", "The problem", tuple(blocks))


def warning_blocks(outcome):
    """One paragraph per warning the library issued while computing ``outcome``."""
    return [Paragraph(f"The library warned: {w}") for w in outcome.warnings]


def structure_section(hs, neighborhood, coherence, graph_figure, max_cells):
    """Neighborliness (Definition 2), the 1-neighbour graph and the coherence ``c*`` with its certificate.

    ``neighborhood`` and ``coherence`` are outcomes of the report's stages (value, warnings
    or the reason they are missing); ``graph_figure`` the drawn graph or None.
    """
    blocks = []
    if neighborhood.missing:
        blocks.append(Paragraph(f"Neighbourhoods: not available yet: {neighborhood.missing}."))
    else:
        nb = neighborhood.value
        k = nb["neighborliness"]
        blocks.append(Table(("quantity", "value"), [
            ("neighborliness (smallest k with (X, H) k-neighborly, Definition 2)", k),
            ("1-neighborly (Theorem 2 needs it)", fmt(k <= 1)),
            ("edges of the 1-neighbour graph", nb["n_edges"]),
        ]))
        blocks += warning_blocks(neighborhood)
        if graph_figure is not None:
            blocks.append(graph_figure)
        else:
            blocks.append(Paragraph(f"The 1-neighbour graph is not drawn: {hs.n_cells} cells are more than "
                                    f"{max_cells} can show legibly."))
    if coherence.missing:
        blocks.append(Paragraph(f"Coherence: not available yet: {coherence.missing}."))
    else:
        c = coherence.value
        lower, upper = float(np.max(c.lower)), float(np.max(c.upper))
        rows = [("c* = max_a c_a", fmt(c.c_star, 6)),
                ("certified lower bound (from the dual q)", fmt(lower, 8)),
                ("certified upper bound (from the primal mu)", fmt(upper, 8)),
                ("certificate gap upper - lower", f"{upper - lower:.2e}"),
                ("c* < 1 (else lambda = 0, claim 9)", fmt(bool(c.c_star < 1)))]
        rows += [(f"c_a for action {a}", fmt(v, 6)) for a, v in enumerate(np.atleast_1d(c.per_action))]
        blocks.append(Table(("coherence (the LP of Section 1)", "value"), rows))
        blocks += warning_blocks(coherence)
    available = not (neighborhood.missing and coherence.missing)
    return Section("structure", "Structure of (X, H): neighbourhoods and coherence", tuple(blocks), available)


def conditions_section(conditions):
    """Every assumption of Theorems 1-3 and Corollaries 1-3 on this space and noise (``bounds.conditions``)."""
    title = "Conditions of the theorems"
    if conditions.missing:
        return unavailable("conditions", title, "gbs_theory.bounds", conditions.missing)
    return Section("conditions", title, (Preformatted(str(conditions.value)), *warning_blocks(conditions)))


def _range(v, digits=4):
    lo, hi = float(np.min(v)), float(np.max(v))
    return fmt(lo, digits) if lo == hi else f"{fmt(lo, digits)} .. {fmt(hi, digits)} (min over cells first)"


def vacuity(numbers, neighborliness, c_star):
    """Why Theorem 2 says nothing here, as a list of reasons (empty when its bound bites)."""
    reasons = []
    if float(np.min(numbers["epsilon"])) <= 0:
        reasons.append(f"epsilon = {fmt(float(np.min(numbers['epsilon'])))} <= 0 (eq. 9: betahat <= beta* somewhere, "
                       "claim 4, or betahat >= 1/m, claim 3), so lambda = 0")
    if c_star >= 1:
        reasons.append("c* = 1, so lambda = 0 (claim 9)")
    if neighborliness is not None and neighborliness > 1:
        reasons.append(f"(X, H) is only {neighborliness}-neighborly, and Theorem 2 requires 1-neighborly")
    return reasons


def bounds_section(problem, structure, bounds, delta):
    """epsilon, lambda and Corollary 1's sample complexity, for the report's noise and the exact model."""
    title = "Bounds: epsilon, lambda, Corollary 1"
    if bounds["report"].missing:
        return unavailable("bounds", title, "gbs_theory.bounds", bounds["report"].missing)
    columns = [k for k in ("report", "exact") if k in bounds and not bounds[k].missing]
    header = ("quantity", *("this report's learner" if k == "report" else "exact model (betahat = beta*)"
                            for k in columns))
    values = {k: bounds[k].value for k in columns}
    sc = {k: values[k]["sample_complexity"] for k in columns}
    rows = [
        ("betahat", *(_range(values[k]["noise"].beta_hat) for k in columns)),
        ("epsilon, eq. (9) closed form", *(_range(values[k]["epsilon"]) for k in columns)),
        ("epsilon, Appendix A.3 factorisation as printed", *(_range(values[k]["epsilon_printed"]) for k in columns)),
        ("lambda, Theorem 2 = eps min((1 - c*)/2, 1/4)", *(fmt(values[k]["lambda"]) for k in columns)),
        ("lambda, Corollary 2 = eps (1 - c*)/2", *(fmt(values[k]["lambda_corollary2"]) for k in columns)),
        (f"Corollary 1: t >= log(|H|/delta)/lambda, delta = {fmt(delta)}", *(fmt(sc[k].printed) for k in columns)),
        ("same with C_0 for |H| (claim 5)", *(fmt(sc[k].proved) for k in columns)),
        ("smallest t with |H|(1 - lambda)^t <= delta", *(fmt(sc[k].smallest_printed) for k in columns)),
        ("smallest t with C_0(1 - lambda)^t <= delta", *(fmt(sc[k].smallest_proved) for k in columns)),
    ]
    blocks = [Table(header, rows)]
    nb = structure["neighborhood"].value
    c_star = structure["coherence"].value.c_star
    for k in columns:
        reasons = vacuity(values[k], nb and nb["neighborliness"], c_star)
        who = header[1 + columns.index(k)]
        if reasons:
            blocks.append(Paragraph(f"**Vacuous** for {who}: " + "; ".join(reasons) + "."))
        else:
            blocks.append(Paragraph(f"For {who} Theorem 2's bound decays: lambda = {fmt(values[k]['lambda'])} > 0."))
        blocks += warning_blocks(bounds[k])
    return Section("bounds", title, tuple(blocks))


def report_steps(n_steps):
    """The steps shown in the tables: 0, 10, 25, 50, 100 up to ``n_steps``, and ``n_steps`` itself."""
    return sorted({t for t in (0, 10, 25, 50, 100) if t <= n_steps} | {n_steps})


def _interval(summary, t):
    return f"{summary.error_rate[t]:.3f} [{summary.error_low[t]:.3f}, {summary.error_high[t]:.3f}]"


def error_section(title, structure, report_bound, curve, runs, figure_blocks):
    """Theorem 2's bound (printed and C_0 forms) beside the empirical ``P[h_t != h*]`` of each learner."""
    blocks = []
    if report_bound.missing:
        blocks.append(Paragraph(f"Theorem 2's bound: not available yet: {report_bound.missing}."))
    else:
        nb = structure["neighborhood"].value
        reasons = vacuity(report_bound.value, nb and nb["neighborliness"], structure["coherence"].value.c_star)
        if reasons:
            blocks.append(Paragraph("**Theorem 2 says nothing here**, so its curve is not drawn: " + "; ".join(reasons)
                                    + ". The empirical error is shown alone."))
        else:
            b = curve.value
            blocks.append(Paragraph(
                f"Theorem 2 applies (1-neighborly, c* < 1, epsilon > 0): P[h_t != h*] <= |H|(1 - lambda)^t with "
                f"|H| = {b.n_hypotheses}, lambda = {fmt(b.lam)}; its proof gives C_0(1 - lambda)^t with "
                f"C_0 = (1 - p_0(h*))/p_0(h*) = {fmt(b.c0)} (claim 5)."))
    if runs.missing:
        blocks.append(Paragraph(f"Empirical error: not available yet: {runs.missing}."))
    else:
        summaries = runs.value["summaries"]
        n_steps = int(next(iter(summaries.values())).steps[-1])
        steps = report_steps(n_steps)
        rows = [(label, *(_interval(s, t) for t in steps)) for label, s in summaries.items()]
        if curve is not None and not curve.missing and curve.value.informative:
            rows += [("bound |H|(1 - lambda)^t", *(fmt(curve.value.printed[t], 3) for t in steps)),
                     ("bound C_0(1 - lambda)^t", *(fmt(curve.value.proved[t], 3) for t in steps))]
        blocks.append(Table(("P[h_t != h*] [95% Wilson]", *(f"t = {t}" for t in steps)), rows,
                            caption=f"{next(iter(summaries.values())).n_trials} trials per learner."))
        blocks += warning_blocks(runs)
    blocks += figure_blocks
    available = not (report_bound.missing and runs.missing)
    return Section("error", title, tuple(blocks), available)


def learning_section(title, summaries, figure_blocks, n_steps):
    """Mean policy accuracy and value loss of each learner at a few steps, and their curves."""
    steps = report_steps(n_steps)
    rows = [(label, *(f"{fmt(s.accuracy[t], 4)} / {fmt(s.value_loss[t], 3)}" for t in steps))
            for label, s in summaries.items()]
    table = Table(("accuracy (x n. states) / value loss", *(f"t = {t}" for t in steps)), rows,
                  caption="Accuracy: states where the learner's greedy policy is optimal for r*; value loss: "
                          "mean over states of V*(x) - V^pi(x) under r*.")
    return Section("learning", title, (table, *figure_blocks))


def metadata_section(metadata):
    """Run metadata: version, seed, parameters, wall time per stage, cache use."""
    params = Table(("parameter", "value"), sorted((k, fmt(v)) for k, v in metadata["parameters"].items()))
    stages = Table(("stage", "wall time (s)", "cache"),
                   [(s["stage"], f"{s['seconds']:.2f}", s["cache"]) for s in metadata["stages"]],
                   caption=f"Total {sum(s['seconds'] for s in metadata['stages']):.2f} s.")
    env = Table(("software", "version"), sorted(metadata["versions"].items()))
    return Section("metadata", "Run metadata", (
        Paragraph(f"Generated {metadata['created']} by `{metadata['command']}`."), params, stages, env))
