"""The ``gbs-theory`` command: describe a domain, report theory against empirics, redraw the paper's figures."""

import argparse
import math
import os
import socket
import sys

from . import __version__
from .domains import DOMAINS, GYMNASIUM_PREFIX, get_domain
from .errors import InvalidInputError, OptionalDependencyError, SolverError
from .problem_file import load_problem
from .report import PAPER_FIGURES, build_figures, build_report
from .report.cache import CACHE_LOCATION
from .report.document import fmt
from .report.domain_report import DEFAULT_VERDICT_BUDGET
from .report.protocols import PROTOCOLS

__all__ = ["main", "build_parser", "EXIT_USAGE", "EXIT_SOLVER"]

EXIT_USAGE = 2
"""Exit status of a user's mistake: a bad option value, an unwritable folder, an input the library refuses."""

EXIT_SOLVER = 3
"""Exit status when a numerical procedure (e.g. the coherence LP) cannot reach a certified answer."""

_EPILOG = f"""\
exit status: 0 success; {EXIT_USAGE} a mistake in the command (the message names the option, the value and
the rule), found before any long computation; {EXIT_SOLVER} a solver could not reach a certified answer
(SolverError); 130 interrupted; 141 the reader of the output closed it (e.g. | head)."""


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line on stderr (``prog: error: --option: ...``), exit status 2."""

    def error(self, message):
        if message.startswith("argument "):
            message = message[len("argument "):]
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def _integer(low, rule):
    def parse(text):
        try:
            value = int(text, 10)
        except ValueError:
            value = None
        if value is None or value < low:
            raise argparse.ArgumentTypeError(f"must be {rule}; got {text!r}")
        return value
    return parse


_positive = _integer(1, "a positive integer")
_count = _integer(0, "a non-negative integer")
_seed = _integer(0, "a non-negative integer (a random seed)")
_instances = _integer(0, "a non-negative integer (a number of instances; 0 skips the verdicts)")


def _beta_hat(text):
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not 0 < value < 1:
        raise argparse.ArgumentTypeError(f"must be a number with 0 < betahat < 1; got {text!r}")
    return value


def _folder(text):
    if not text.strip():
        raise argparse.ArgumentTypeError(f"must be a folder path; got {text!r}")
    return text


def _one_of(options, what):
    def parse(text):
        if text not in options:
            raise argparse.ArgumentTypeError(f"must be {what} among {', '.join(options)}; got {text!r}")
        return text
    return parse


SCHEDULER_TIMEOUT = 10
"""Seconds ``--scheduler`` waits for the Dask scheduler to answer."""


def _scheduler(text):
    """The address ``tcp://host:port`` of a Dask scheduler that accepts connections, or an argparse error."""
    try:
        import dask.distributed  # noqa: F401
    except ImportError:
        raise argparse.ArgumentTypeError("needs Dask: pip install 'gbs-theory[dask]'") from None
    rule = "must be the address of a running Dask scheduler, tcp://host:port or host:port"
    host, _, port = text.removeprefix("tcp://").rpartition(":")
    if not host or not port.isdigit():
        raise argparse.ArgumentTypeError(f"{rule}; got {text!r}")
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=SCHEDULER_TIMEOUT).close()
    except (OSError, ValueError, OverflowError) as e:
        raise argparse.ArgumentTypeError(f"{rule}; nothing answers at {text!r} within {SCHEDULER_TIMEOUT} s "
                                         f"({_one_line(e) or type(e).__name__})") from None
    return f"tcp://{host}:{port}"


def _domain(text):
    """A built-in domain name, or ``gymnasium:<id>`` for an installed and registered Gymnasium environment."""
    if text.startswith(GYMNASIUM_PREFIX):
        try:
            get_domain(text)
        except OptionalDependencyError as e:
            raise argparse.ArgumentTypeError(_one_line(e)) from None
        except InvalidInputError:
            raise argparse.ArgumentTypeError(f"must name a registered Gymnasium environment with a finite model "
                                             f"(e.g. gymnasium:FrozenLake-v1); got {text!r}") from None
        return text
    if text not in DOMAINS:
        raise argparse.ArgumentTypeError(f"must be a domain among {', '.join(sorted(DOMAINS))} or "
                                         f"{GYMNASIUM_PREFIX}<environment id>; got {text!r}")
    return text


def _problem_file(text):
    """A problem file written by :func:`gbs_theory.save_problem`, loaded and validated."""
    try:
        return load_problem(text)
    except InvalidInputError as e:
        raise argparse.ArgumentTypeError(f"must be a problem file (see gbs_theory.save_problem); {_one_line(e)}") \
            from None


_figure = _one_of([f.number for f in PAPER_FIGURES], "a figure number")


def _options(args):
    """The build function's keyword arguments of the options every long command shares."""
    return {"n_trials": args.trials, "n_steps": args.steps, "seed": args.seed, "use_cache": not args.no_cache,
            "cache_dir": args.cache_dir, "progress": not args.quiet,
            "command": "gbs-theory " + " ".join(args.argv)}


def _describe(args):
    problem = args.problem if args.problem is not None else get_domain(args.domain)(rng=args.seed)
    hs = problem.hypotheses
    lines = [
        f"domain        {problem.name}",
        f"description   {problem.description}",
        f"states |X|    {hs.n_states}",
        f"actions |A|   {hs.n_actions}",
        f"rewards       {problem.rewards.shape[0]} sampled (r* at row {problem.true_reward_index})",
        f"hypotheses    |H| = {hs.n_hypotheses} after merging identical greedy policies",
        f"cells         N = {hs.n_cells}",
        f"h*            hypothesis {problem.true_hypothesis}, prior mass {fmt(hs.prior[problem.true_hypothesis])}",
        f"Assumption 1  {'holds' if hs.satisfies_assumption1() else 'fails'} (one optimal action per cell)",
        f"noise         {problem.noise.model}: gamma* = {fmt(problem.noise.gamma_star)}, "
        f"beta* = {fmt(problem.noise.beta_star)}",
    ]
    print("\n".join(lines))
    return 0


def _report(args):
    result = build_report(args.problem if args.problem is not None else args.domain, args.out, beta_hat="default" if args.beta_hat is None else args.beta_hat,
                          verdict_budget=args.verdict_budget, **_options(args))
    total = sum(result.timings.values())
    print(f"wrote {result.html} and {result.markdown} ({total:.1f} s)")
    for section in result.sections:
        print(f"  {'ok ' if section.available else '-- '} {section.title}")
    print(result.summary)
    return 0


def _figures(args):
    client = None
    if args.scheduler is not None:
        from dask.distributed import Client

        client = Client(args.scheduler, timeout=SCHEDULER_TIMEOUT, set_as_default=False)
    try:
        result = build_figures(args.out, protocol=args.protocol, n_problems=args.mdps, only=args.only,
                               n_jobs=args.jobs, client=client, **_options(args))
    finally:
        if client is not None:
            client.close()
    print(f"wrote {result.html} and {result.markdown}")
    print(result.summary)
    return 0


def _add_common(parser, *, steps_help, steps_default, trials_help="Monte-Carlo trials per learner (default 200)",
                trials_default=200):
    parser.add_argument("--trials", type=_positive, default=trials_default, metavar="N", help=trials_help)
    parser.add_argument("--steps", type=_positive, default=steps_default, metavar="N", help=steps_help)
    parser.add_argument("--seed", type=_seed, default=0, metavar="N", help="random seed, >= 0 (default 0)")
    parser.add_argument("--cache-dir", type=_folder, default=None, metavar="DIR",
                        help=f"cache folder (default: {CACHE_LOCATION}). Results are keyed by "
                             "their parameters and a hash of the package's source, so edited code never reads "
                             "back stale results")
    parser.add_argument("--no-cache", action="store_true", help="recompute every stage instead of reading the cache")
    parser.add_argument("--quiet", action="store_true", help="no progress output on stderr")


def _add_source(parser, domains):
    source = parser.add_mutually_exclusive_group()
    source.add_argument("--domain", type=_domain, default="chain", metavar="NAME",
                        help=f"one of {domains}, or {GYMNASIUM_PREFIX}ID for a Gymnasium environment with a finite "
                             "model, e.g. gymnasium:FrozenLake-v1 (needs the gym extra) (default chain)")
    source.add_argument("--problem", type=_problem_file, default=None, metavar="FILE",
                        help="a problem file (.npz) written by gbs_theory.save_problem, instead of a domain")


def build_parser():
    """The ``gbs-theory`` argument parser (subcommands ``describe``, ``report``, ``figures``).

    Examples
    --------
    >>> args = build_parser().parse_args(["report", "--domain", "chain", "--trials", "20"])
    >>> args.command, args.domain, args.trials, args.steps
    ('report', 'chain', 20, 100)
    """
    parser = _Parser(prog="gbs-theory", description=__doc__, epilog=_EPILOG,
                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"gbs-theory {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    domains = ", ".join(sorted(DOMAINS))

    def command(name, help_text):
        return sub.add_parser(name, help=help_text, description=help_text, epilog=_EPILOG,
                              formatter_class=argparse.RawDescriptionHelpFormatter)

    describe = command("describe", "summarise a domain's hypothesis space")
    _add_source(describe, domains)
    describe.add_argument("--seed", type=_seed, default=0, metavar="N", help="random seed, >= 0 (default 0)")
    describe.add_argument("--quiet", action="store_true", help="accepted for symmetry: describe shows no progress")
    describe.set_defaults(func=_describe)

    report = command("report", "theory against empirics for one domain: HTML and Markdown report")
    _add_source(report, domains)
    report.add_argument("--out", type=_folder, default=None, metavar="DIR",
                        help="output folder, created if needed (default: a folder named after the domain)")
    _add_common(report, steps_help="queries per trial (default 100)", steps_default=100)
    report.add_argument("--beta-hat", type=_beta_hat, default=None, metavar="B",
                        help="the learner's betahat, 0 < B < 1 (default: 0.25 for the chain world, else the "
                             "domain's own)")
    report.add_argument("--verdict-budget", type=_instances, default=DEFAULT_VERDICT_BUDGET, metavar="N",
                        help="instances proofs-check evaluates for the verdicts on the report's statements "
                             f"(default {DEFAULT_VERDICT_BUDGET}, about 20 s; 0 skips them)")
    report.set_defaults(func=_report)

    figures = command("figures", "regenerate the paper's Figures 1-4, 8, 10 and 11")
    figures.add_argument("--out", type=_folder, default="figures", metavar="DIR", help="output folder (default: ./figures)")
    figures.add_argument("--protocol", type=_one_of(list(PROTOCOLS), "a protocol"), default="paper",
                         metavar="NAME", help="; ".join(f"{name}: {p.description}" for name, p in PROTOCOLS.items())
                         + " (default paper). --trials, --mdps and --steps override one of its numbers")
    _add_common(figures, steps_default=None, trials_default=None,
                trials_help="Monte-Carlo trials per learner and instance (default: the protocol's, 200 or 20)",
                steps_help="cap on the queries per trial (default: each figure's own, 50 or 100)")
    figures.add_argument("--mdps", type=_positive, default=None, metavar="N",
                         help="random MDPs per size (default: the protocol's; the paper's is 10)")
    parallel = figures.add_mutually_exclusive_group()
    parallel.add_argument("--jobs", type=_positive, default=1, metavar="N",
                          help="local worker processes that build the problems and run the trials (default 1)")
    parallel.add_argument("--scheduler", type=_scheduler, default=None, metavar="ADDRESS",
                          help="build the problems and run the trials on the Dask cluster whose scheduler is at "
                               "ADDRESS (e.g. tcp://host:8786; needs the dask extra); finished batches come back "
                               "here and are stored in the cache, so a rerun resumes")
    figures.add_argument("--only", type=_figure, nargs="+", default=None, metavar="FIGURE",
                         help=f"regenerate only these figures, among {', '.join(f.number for f in PAPER_FIGURES)} (e.g. 1 3 8)")
    figures.set_defaults(func=_figures)
    return parser


_OPTION_OF = {"n_trials": "--trials", "n_steps": "--steps", "seed": "--seed", "beta_hat": "--beta-hat",
              "verdict_budget": "--verdict-budget", "out": "--out", "cache_dir": "--cache-dir",
              "n_problems": "--mdps", "only": "--only", "protocol": "--protocol", "n_jobs": "--jobs",
              "problem": "--domain or --problem"}
"""The option of each build function argument, to name it in an error message."""


def _option_named(message):
    """The ``--option`` an InvalidInputError message of a build function is about, or None."""
    for name, option in _OPTION_OF.items():
        if message.startswith(f"The '{name}' parameter of build_"):
            return option
    return None


def _one_line(error):
    return " ".join(str(error).split())


def main(argv=None):
    """Run the command; returns the exit status (0, or :data:`EXIT_USAGE`, :data:`EXIT_SOLVER`, 130, 141).

    Examples
    --------
    >>> main(["describe", "--domain", "chain"])  # doctest: +ELLIPSIS
    domain        chain
    ...
    hypotheses    |H| = 31 after merging identical greedy policies
    ...
    0
    """
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser()
    args = parser.parse_args(argv)
    args.argv = argv
    prog = f"gbs-theory {args.command}"
    try:
        return args.func(args)
    except InvalidInputError as e:
        option = _option_named(str(e))
        if option == "--cache-dir" and args.cache_dir is None:
            option = f"the cache folder ({CACHE_LOCATION}; --cache-dir not given)"
        print(f"{prog}: error: {option + ': ' if option else ''}{_one_line(e)}", file=sys.stderr)
        return EXIT_USAGE
    except SolverError as e:
        print(f"{prog}: solver failure: {_one_line(e)}", file=sys.stderr)
        return EXIT_SOLVER
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader of our output went away (e.g. `| head`): stop quietly, as other commands do.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141


if __name__ == "__main__":
    sys.exit(main())
