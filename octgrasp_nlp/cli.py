"""The ``octgrasp`` command line: a thin layer over :func:`solve.solve`.

Bad input gives one ``error: ...`` line on stderr and exit code 2; a valid
problem without a grasp is an answer (status "infeasible", exit 0).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Sequence

from .errors import InputError
from .nlp import OBJECTIVES
from .problem import load_problem
from .solve import METHODS, solve


class _Parser(argparse.ArgumentParser):
    """argparse that reports a usage error as one line and exit code 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise InputError(message)


def _number(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"not a finite number: {text!r}")
    return value


def _count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0: {text!r}")
    return value


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="octgrasp", description="Grasping configurations of continuum arms (Li & Xiao), as an NLP.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    s = sub.add_parser("solve", help="grasping configurations for one object circle")
    s.add_argument("problem", help="problem file (TOML)")
    s.add_argument("--method", default="nlp", help=f"one of {', '.join(METHODS)} (default nlp)")
    s.add_argument("--objective", default="feasible", help=f"one of {', '.join(OBJECTIVES)} (default feasible)")
    s.add_argument("--pin-k1", type=_number, help="fix section 1's curvature (1/cm)")
    s.add_argument("--pin-phi1", type=_number, help="fix section 1's orientation (rad)")
    s.add_argument("--robot", help="arm description (TOML) replacing the problem's [robot]")
    s.add_argument("--starts", type=_count, default=16, help="Sobol starts besides the map's seeds (default 16)")
    s.add_argument("--seed", type=_count, default=0, help="seed of the Sobol starts (default 0)")
    s.add_argument("--json", metavar="PATH", help="write JSON to PATH, or - for stdout")
    c = sub.add_parser("compare", help="every method on one problem, in one run")
    c.add_argument("problem", help="problem file (TOML)")
    c.add_argument("--robot", help="arm description (TOML) replacing the problem's [robot]")
    c.add_argument("--starts", type=_count, default=16, help="the NLP's Sobol starts (default 16)")
    c.add_argument("--seed", type=_count, default=0, help="seed of the Sobol starts (default 0)")
    c.add_argument("--json", metavar="PATH", help="write JSON to PATH, or - for stdout")
    c.add_argument("--plot", metavar="PNG", help="write the families map (k1, phi1) to PNG")
    return parser


def _write_json(text: str, target: str) -> None:
    if target == "-":
        sys.stdout.write(text + "\n")
        return
    try:
        Path(target).write_text(text + "\n")
    except OSError as exc:
        raise InputError(f"cannot write {target}: {exc.strerror}") from None


def run(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if args.command == "solve":
        problem = load_problem(args.problem, robot=args.robot)
        result = solve(problem, method=args.method, objective=args.objective, pin_k1=args.pin_k1,
                       pin_phi1=args.pin_phi1, starts=args.starts, seed=args.seed)
        if args.json:
            _write_json(result.to_json(), args.json)
        if args.json != "-":
            print(result.table())
    elif args.command == "compare":
        from .compare import compare

        problem = load_problem(args.problem, robot=args.robot)
        comparison = compare(problem, seed=args.seed, starts=args.starts)
        if args.json:
            _write_json(comparison.to_json(), args.json)
        if args.plot:
            from .plot import plot_family_map

            plot_family_map(comparison, args.plot)
        if args.json != "-":
            print(comparison.table())
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    try:
        return run(argv)
    except InputError as exc:
        print(f"error: {str(exc).splitlines()[0] if str(exc) else 'bad input'}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
