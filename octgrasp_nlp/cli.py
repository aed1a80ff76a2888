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


def _pin(text: str) -> tuple[int, float]:
    index, sep, value = text.partition("=")
    if not sep:
        raise argparse.ArgumentTypeError(f"not INDEX=VALUE: {text!r}")
    try:
        return int(index), _number(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not INDEX=VALUE: {text!r}") from None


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
    s.add_argument(
        "--pin",
        type=_pin,
        action="append",
        default=[],
        metavar="INDEX=VALUE",
        help="fix any variable before the circle, by flat index into [k1, s1, phi1, k2, ...] (repeatable)",
    )
    s.add_argument("--time-limit", type=_number, metavar="S", help="stop after S seconds with status partial")
    s.add_argument("--plot", metavar="PNG", help="write a 3-D picture of the solutions")
    c = sub.add_parser("compare", help="every method on one problem, in one run")
    c.add_argument("problem", help="problem file (TOML)")
    c.add_argument("--robot", help="arm description (TOML) replacing the problem's [robot]")
    c.add_argument("--starts", type=_count, default=16, help="the NLP's Sobol starts (default 16)")
    c.add_argument("--seed", type=_count, default=0, help="seed of the Sobol starts (default 0)")
    c.add_argument("--json", metavar="PATH", help="write JSON to PATH, or - for stdout")
    c.add_argument("--plot", metavar="PNG", help="write the families map (k1, phi1) to PNG")
    for name, helptext in (
        ("grasp", "grasps of a 3-D object (mesh file or TOML [object])"),
        ("batch", "grasps of many objects, one JSON line each (resumable)"),
    ):
        g = sub.add_parser(name, help=helptext)
        if name == "grasp":
            g.add_argument("mesh", help="mesh file (STL, OBJ, PLY, GLB/GLTF ...) or TOML with an [object] table")
            g.add_argument("--json", metavar="PATH", help="write JSON to PATH, or - for stdout")
            g.add_argument("--plot", metavar="PNG", help="write a 3-D picture of the best grasp")
        else:
            g.add_argument("objects", help="a folder of objects or a glob pattern")
            g.add_argument("--out", required=True, metavar="JSONL", help="output file (lines already there are kept)")
        g.add_argument("--robot", help="arm description (TOML); the OctArm by default")
        g.add_argument("--planes", type=_count, default=256, help="cutting planes (default 256)")
        g.add_argument("--wrap", type=_number, default=1.0, help="the paper's wrap coefficient a in (0, 2] (default 1)")
        g.add_argument("--method", default="nlp", help=f"one of {', '.join(METHODS)} (default nlp)")
        g.add_argument("--objective", default="max-wrap", help=f"one of {', '.join(OBJECTIVES)} (default max-wrap)")
        g.add_argument("--top", type=_count, default=5, help="grasps to report (default 5)")
        g.add_argument("--workers", type=_count, default=1, help="processes for the solves (default 1)")
        g.add_argument("--time-limit", type=_number, metavar="S", help="stop solving after S seconds (status partial)")
        g.add_argument(
            "--grasp-point",
            type=_number,
            nargs=3,
            metavar=("X", "Y", "Z"),
            help="point the planes pass through, base frame, cm (default: centre of mass)",
        )
        g.add_argument("--translate", type=_number, nargs=3, metavar=("X", "Y", "Z"), help="object translation, cm")
        g.add_argument(
            "--rotate", type=_number, nargs=3, metavar=("RX", "RY", "RZ"), help="object rotation vector, rad"
        )
    for command in sub.choices.values():
        command.add_argument(
            "--no-timing",
            action="store_true",
            help="leave wall times out of the JSON (equal seeds then give equal bytes)",
        )
    return parser


def _emit(result, args: argparse.Namespace) -> None:
    """The common tail of solve, compare and grasp: JSON (to a path or
    stdout), a picture, and the table unless the JSON went to stdout."""
    if args.json:
        _write_json(result.to_json(timing=not args.no_timing), args.json)
    if getattr(args, "plot", None):
        result.plot(args.plot)
    if args.json != "-":
        print(result.table())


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
        result = solve(
            problem,
            method=args.method,
            objective=args.objective,
            pin_k1=args.pin_k1,
            pin_phi1=args.pin_phi1,
            starts=args.starts,
            seed=args.seed,
            time_limit=args.time_limit,
            pins=dict(args.pin),
        )
        _emit(result, args)
    elif args.command in ("grasp", "batch"):
        return _run_grasp(args)
    elif args.command == "compare":
        from .compare import compare

        problem = load_problem(args.problem, robot=args.robot)
        _emit(compare(problem, seed=args.seed, starts=args.starts), args)
    return 0


def _grasp_options(args: argparse.Namespace) -> dict:
    from .problem import load_robot

    if args.method not in METHODS:
        raise InputError(f"unknown method {args.method!r} (known: {', '.join(METHODS)})")
    if args.objective not in OBJECTIVES:
        raise InputError(f"unknown objective {args.objective!r} (known: {', '.join(OBJECTIVES)})")
    if not 0 < args.wrap <= 2:
        raise InputError(f"--wrap must be in (0, 2], got {args.wrap}")
    if args.planes < 1:
        raise InputError("--planes must be at least 1")
    return {
        "robot": load_robot(args.robot) if args.robot else None,
        "planes": args.planes,
        "wrap": args.wrap,
        "method": args.method,
        "objective": args.objective,
        "top": args.top,
        "workers": max(1, args.workers),
        "time_limit": args.time_limit,
    }


def _load(path: str, args: argparse.Namespace):
    import numpy as np

    from .objects import load_object

    def vec(v):
        return None if v is None else np.array(v, dtype=float)

    return load_object(
        path, translation=vec(args.translate), rotation=vec(args.rotate), grasp_point=vec(args.grasp_point)
    )


def _run_grasp(args: argparse.Namespace) -> int:
    import warnings

    from .grasping import grasp_object

    options = _grasp_options(args)
    if args.command == "grasp":
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # a non-watertight mesh is reported in the result's warnings
            obj = _load(args.mesh, args)
        for note in obj.warnings:
            print(f"warning: {note}", file=sys.stderr)
        _emit(grasp_object(obj, progress=sys.stderr.isatty() and args.json != "-", **options), args)
        return 0
    return _run_batch(args, options)


def _run_batch(args: argparse.Namespace, options: dict) -> int:
    import glob
    import warnings

    from .grasping import grasp_object

    target = Path(args.objects)
    if target.is_dir():
        files = sorted(p for p in target.iterdir() if p.is_file() and not p.name.startswith("."))
    else:
        files = sorted(Path(p) for p in glob.glob(args.objects))
    if not files:
        raise InputError(f"no objects match {args.objects}")
    out = Path(args.out)
    done = set()
    if out.exists():
        for line in out.read_text().splitlines():
            try:
                done.add(json.loads(line)["file"])
            except (ValueError, KeyError, TypeError):
                continue  # a line cut short by an interrupted run is redone
    try:
        handle = out.open("a")
    except OSError as exc:
        raise InputError(f"cannot write {out}: {exc.strerror}") from None
    with handle:
        for path in files:
            if str(path) in done:
                continue
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    obj = _load(str(path), args)
                record = grasp_object(obj, **options).to_dict(timing=not args.no_timing)
            except InputError as exc:  # one bad object does not stop the batch
                record = {"status": "error", "error": str(exc)}
            record["file"] = str(path)
            handle.write(json.dumps(record) + "\n")
            handle.flush()
            print(f"{path}: {record['status']}, {len(record.get('grasps', []))} grasp(s)")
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
