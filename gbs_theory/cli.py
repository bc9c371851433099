"""The ``gbs-theory`` command."""

import argparse
import sys

from . import __version__
from .domains import DOMAINS, get_domain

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


def build_parser():
    parser = argparse.ArgumentParser(prog="gbs-theory", description=__doc__)
    parser.add_argument("--version", action="version", version=f"gbs-theory {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    describe = sub.add_parser("describe", help="summarise a domain's hypothesis space")
    describe.add_argument("--domain", default="chain", choices=sorted(DOMAINS))
    describe.add_argument("--seed", type=int, default=0)
    describe.set_defaults(func=_describe)
    return parser


def main(argv=None):
    args = build_parser().parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
