"""The ``gbs-theory`` command."""

import argparse
import sys

from . import __version__
from .domains import DOMAINS, get_domain
from .report.paper_figures import PAPER_FIGURES

__all__ = ["main"]


def _describe(args):
    problem = get_domain(args.domain)(rng=args.seed)
    hs = problem.hypotheses
    lines = [
        f"domain        {problem.name}",
        f"description   {problem.description}",
        f"states |X|    {hs.n_states}",
        f"actions |A|   {hs.n_actions}",
        f"rewards       {problem.rewards.shape[0]} sampled (r* at row {problem.true_reward_index})",
        f"hypotheses    |H| = {hs.n_hypotheses} after merging identical greedy policies",
        f"cells         N = {hs.n_cells}",
        f"h*            hypothesis {problem.true_hypothesis}, prior mass {hs.prior[problem.true_hypothesis]:.4g}",
        f"Assumption 1  {'holds' if hs.satisfies_assumption1() else 'fails'} (one optimal action per cell)",
        f"noise         {problem.noise.model}: gamma* = {problem.noise.gamma_star}, beta* = {problem.noise.beta_star}",
    ]
    print("\n".join(lines))
    return 0


def _positive(text):
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be a positive integer; got {text!r}")
    return value


def _report(args):
    from .report import build_report

    result = build_report(args.domain, args.out, n_trials=args.trials, n_steps=args.steps, seed=args.seed,
                          use_cache=not args.no_cache, beta_hat="default" if args.beta_hat is None else args.beta_hat,
                          verdict_budget=args.verdict_budget, command="gbs-theory " + " ".join(args.argv))
    total = sum(result.timings.values())
    print(f"wrote {result.html} and {result.markdown} ({total:.1f} s)")
    for section in result.sections:
        print(f"  {'ok ' if section.available else '-- '} {section.title}")
    print(result.summary)
    return 0


def _figures(args):
    from .report import build_figures

    result = build_figures(args.out, n_trials=args.trials, n_problems=args.mdps, n_steps=args.steps, seed=args.seed,
                           use_cache=not args.no_cache, only=args.only, command="gbs-theory " + " ".join(args.argv))
    print(f"wrote {result.html} and {result.markdown}")
    print(result.summary)
    return 0


def build_parser():
    parser = argparse.ArgumentParser(prog="gbs-theory", description=__doc__)
    parser.add_argument("--version", action="version", version=f"gbs-theory {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    describe = sub.add_parser("describe", help="summarise a domain's hypothesis space")
    describe.add_argument("--domain", default="chain", choices=sorted(DOMAINS))
    describe.add_argument("--seed", type=int, default=0)
    describe.set_defaults(func=_describe)

    report = sub.add_parser("report", help="theory against empirics for one domain: HTML and Markdown report")
    report.add_argument("--domain", default="chain", choices=sorted(DOMAINS))
    report.add_argument("--out", default=None, help="output folder (default: a folder named after the domain)")
    report.add_argument("--trials", type=_positive, default=200, help="Monte-Carlo trials per learner")
    report.add_argument("--steps", type=_positive, default=100, help="queries per trial")
    report.add_argument("--seed", type=int, default=0)
    report.add_argument("--beta-hat", type=float, default=None,
                        help="the learner's betahat (default: 0.25 for the chain world, else the domain's own)")
    report.add_argument("--verdict-budget", type=float, default=20.0,
                        help="seconds for the proofs-check verdicts on the report's statements (default 20)")
    report.add_argument("--no-cache", action="store_true", help="recompute every stage instead of reading the cache")
    report.set_defaults(func=_report)

    figures = sub.add_parser("figures", help="regenerate the paper's Figures 1-4, 8, 10 and 11")
    figures.add_argument("--out", default="figures", help="output folder (default: ./figures)")
    figures.add_argument("--trials", type=_positive, default=200, help="Monte-Carlo trials per learner and MDP")
    figures.add_argument("--mdps", type=_positive, default=10, help="random MDPs per size (the paper: 10)")
    figures.add_argument("--steps", type=_positive, default=None,
                         help="cap on the queries per trial (default: each figure's own, 50 or 100)")
    figures.add_argument("--seed", type=int, default=0)
    figures.add_argument("--only", choices=[f.number for f in PAPER_FIGURES], nargs="+", default=None,
                         metavar="FIGURE", help="regenerate only these figures (e.g. 1 3 8)")
    figures.add_argument("--no-cache", action="store_true", help="recompute every run instead of reading the cache")
    figures.set_defaults(func=_figures)

    return parser


def main(argv=None):
    argv = sys.argv[1:] if argv is None else list(argv)
    args = build_parser().parse_args(argv)
    args.argv = argv
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
