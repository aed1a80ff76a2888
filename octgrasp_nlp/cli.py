"""The ``octgrasp`` command line: parse, call one API function, print.

Bad input gives one ``error: ...`` line on stderr and exit code 2; a valid
problem without a grasp is an answer (status "infeasible", exit 0).  The
numerical modules are imported by the command that needs them, so that
``octgrasp --help`` and argument errors answer at once.
"""

from __future__ import annotations

import argparse
import math
import sys
import warnings
from pathlib import Path
from typing import Any, Sequence

from .errors import InputError, UnsupportedMethod
from .options import GRASP_OBJECTIVES, METHODS, OBJECTIVES, GraspOptions
from .version import VERSION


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


def _add_problem_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("problem", help="problem file (TOML)")
    p.add_argument("--robot", help="arm description (TOML) replacing the problem's [robot]")
    p.add_argument("--starts", type=_count, default=16, help="Sobol starts besides the map's seeds (default 16)")
    p.add_argument("--seed", type=_count, default=0, help="seed of the Sobol starts (default 0)")
    p.add_argument("--json", metavar="PATH", help="write JSON to PATH, or - for stdout")


def _add_solve(sub: Any) -> None:
    s = sub.add_parser("solve", help="grasping configurations for one object circle")
    _add_problem_arguments(s)
    s.add_argument("--method", default="nlp", help=f"one of {', '.join(METHODS)} (default nlp)")
    s.add_argument("--objective", default="feasible", help=f"one of {', '.join(OBJECTIVES)} (default feasible)")
    s.add_argument("--pin-k1", type=_number, help="fix section 1's curvature (1/cm)")
    s.add_argument("--pin-phi1", type=_number, help="fix section 1's orientation (rad)")
    s.add_argument(
        "--pin",
        type=_pin,
        action="append",
        default=[],
        metavar="INDEX=VALUE",
        help="fix any variable before the circle, by flat index into [k1, s1, phi1, k2, ...] (repeatable)",
    )
    s.add_argument("--time-limit", type=_number, metavar="S", help="stop after S seconds with status partial")
    s.add_argument("--plot", metavar="PNG", help="write a 3-D picture of the solutions (with --approach: of the path)")
    s.add_argument(
        "--reference",
        metavar="K1,S1,PHI1,...|FILE",
        help="objective near: the configuration to be near (3n numbers, or a JSON/TOML file with a config array)",
    )
    s.add_argument(
        "--approach",
        action="store_true",
        help="also plan a path to the grasp that does not push through the object (the JSON's stats.approach)",
    )
    s.add_argument(
        "--object",
        metavar="MESH|OBJECT.toml",
        help="the object the approach avoids (default: the circle's disc, one arm width thick)",
    )
    s.add_argument("--start", metavar="K1,S1,PHI1,...|FILE", help="the approach's start (default: the straight arm)")


def _add_track(sub: Any) -> None:
    t = sub.add_parser(
        "track", help="re-plan the nearest grasp as the object moves: one JSON circle per line in, one answer out"
    )
    t.add_argument("--robot", help="arm description (TOML); the OctArm by default")
    t.add_argument("--model", type=_count, default=1, help="grasping model (default 1)")
    t.add_argument("--special", action="store_true", help="Model 1's special situation")
    t.add_argument(
        "--reference",
        metavar="K1,S1,PHI1,...|FILE",
        help="a standing reference (default: stay near the last grasp found)",
    )
    t.add_argument("--starts", type=_count, default=16, help="Sobol starts of a full search without a map")


def _add_compare(sub: Any) -> None:
    c = sub.add_parser("compare", help="every method on one problem, in one run")
    _add_problem_arguments(c)
    c.add_argument("--plot", metavar="PNG", help="write the families map (k1, phi1) to PNG")


def _add_grasp_options(g: argparse.ArgumentParser) -> None:
    g.add_argument("--robot", help="arm description (TOML); the OctArm by default")
    g.add_argument("--planes", type=_count, default=256, help="cutting planes (default 256)")
    g.add_argument("--wrap", type=_number, default=1.0, help="the paper's wrap coefficient a in (0, 2] (default 1)")
    g.add_argument("--method", default="nlp", help=f"one of {', '.join(METHODS)} (default nlp)")
    g.add_argument("--objective", default="max-wrap", help=f"one of {', '.join(GRASP_OBJECTIVES)} (default max-wrap)")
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
    g.add_argument("--rotate", type=_number, nargs=3, metavar=("RX", "RY", "RZ"), help="object rotation vector, rad")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="octgrasp", description="Grasping configurations of continuum arms (Li & Xiao), as an NLP.")
    parser.add_argument("--version", action="version", version=f"octgrasp {VERSION}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    _add_solve(sub)
    _add_track(sub)
    _add_compare(sub)
    g = sub.add_parser("grasp", help="grasps of a 3-D object (mesh file or TOML [object])")
    g.add_argument("mesh", help="mesh file (STL, OBJ, PLY, GLB/GLTF ...) or TOML with an [object] table")
    g.add_argument("--json", metavar="PATH", help="write JSON to PATH, or - for stdout")
    g.add_argument("--plot", metavar="PNG", help="write a 3-D picture of the best grasp")
    _add_grasp_options(g)
    b = sub.add_parser("batch", help="grasps of many objects, one JSON line each (resumable)")
    b.add_argument("objects", help="a folder of objects or a glob pattern")
    b.add_argument("--out", required=True, metavar="JSONL", help="output file (lines already there are kept)")
    _add_grasp_options(b)
    for command in sub.choices.values():
        command.add_argument(
            "--no-timing",
            action="store_true",
            help="leave wall times out of the JSON (equal seeds then give equal bytes)",
        )
    return parser


def _write_json(text: str, target: str) -> None:
    if target == "-":
        sys.stdout.write(text + "\n")
        return
    try:
        Path(target).write_text(text + "\n")
    except OSError as exc:
        raise InputError(f"cannot write {target}: {exc.strerror}") from None


def _emit(result: Any, args: argparse.Namespace) -> None:
    """The common tail of solve, compare and grasp: JSON (to a path or
    stdout), a picture, and the table unless the JSON went to stdout."""
    if args.json:
        _write_json(result.to_json(timing=not args.no_timing), args.json)
    if getattr(args, "plot", None):
        result.plot(args.plot)
    if args.json != "-":
        print(result.table())


# The commands import the numerical modules where they run: casadi, scipy
# and trimesh cost about a second to import, which --help never needs.


def _run_solve(args: argparse.Namespace) -> None:
    from .problem import load_problem  # deferred: casadi (see above)
    from .reference import read_reference  # deferred: casadi, scipy (see above)
    from .solver import solve  # deferred: casadi, scipy (see above)

    problem = load_problem(args.problem, robot=args.robot)
    if (args.object or args.start) and not args.approach:
        raise InputError("--object and --start are options of --approach")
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
        reference=None if args.reference is None else read_reference(args.reference),
    )
    if args.approach:
        _approach(problem, result, args)
    _emit(result, args)


def _approach(problem: Any, result: Any, args: argparse.Namespace) -> None:
    """Plan the approach to the result's first grasp into its stats; with
    --plot, draw the path (and leave the solutions' picture out)."""
    from .approach import approach_for_result  # deferred: trimesh, fcl (see above)

    approach = approach_for_result(problem, result, args.object, args.start)
    if approach is not None and args.plot:
        approach.plot(args.plot, problem.circle, f"{problem.name}: approach")
        args.plot = None


def _run_compare(args: argparse.Namespace) -> None:
    from .comparison import compare  # deferred: casadi, scipy (see above)
    from .problem import load_problem  # deferred: casadi (see above)

    _emit(compare(load_problem(args.problem, robot=args.robot), seed=args.seed, starts=args.starts), args)


def _grasp_settings(args: argparse.Namespace) -> dict[str, Any]:
    """The grasp options and the robot, checked before any object is read."""
    from .problem import load_robot  # deferred: casadi (see above)

    settings = {
        "planes": args.planes,
        "wrap": args.wrap,
        "method": args.method,
        "objective": args.objective,
        "top": args.top,
        "workers": max(1, args.workers),
        "time_limit": args.time_limit,
    }
    GraspOptions(**settings)
    settings["robot"] = load_robot(args.robot) if args.robot else None
    return settings


def _pose(args: argparse.Namespace) -> dict[str, Any]:
    import numpy as np  # deferred: numpy (see above)

    def vec(v: Any) -> Any:
        return None if v is None else np.array(v, dtype=float)

    return {"translation": vec(args.translate), "rotation": vec(args.rotate), "grasp_point": vec(args.grasp_point)}


def _run_grasp(args: argparse.Namespace) -> None:
    from .grasping import grasp_object  # deferred: casadi, scipy, trimesh, fcl (see above)
    from .objects import load_object  # deferred: trimesh (see above)

    settings = _grasp_settings(args)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a non-watertight mesh is reported in the result's warnings
        obj = load_object(args.mesh, **_pose(args))
    for note in obj.warnings:
        print(f"warning: {note}", file=sys.stderr)
    _emit(grasp_object(obj, progress=sys.stderr.isatty() and args.json != "-", **settings), args)


def _run_batch(args: argparse.Namespace) -> None:
    from .batch import grasp_batch  # deferred: casadi, scipy, trimesh, fcl (see above)

    def report(record: dict[str, Any]) -> None:
        print(f"{record['file']}: {record['status']}, {len(record.get('grasps', []))} grasp(s)")

    grasp_batch(
        args.objects, args.out, timing=not args.no_timing, on_record=report, **_pose(args), **_grasp_settings(args)
    )


def _run_track(args: argparse.Namespace) -> None:
    import json  # deferred: with the command (see above)

    from .models import GraspModel  # deferred: casadi (see above)
    from .planner import Planner  # deferred: casadi, scipy (see above)
    from .problem import load_robot  # deferred: casadi (see above)
    from .reference import read_reference  # deferred: casadi, scipy (see above)
    from .robot import octarm  # deferred: numpy (see above)
    from .tracking import track_lines  # deferred: casadi, scipy (see above)

    robot = load_robot(args.robot) if args.robot else octarm()
    model = GraspModel(args.model, robot.n_sections, special=args.special)
    reference = None if args.reference is None else read_reference(args.reference)
    planner = Planner(robot, model, reference=reference, starts=args.starts)
    for record in track_lines(planner, sys.stdin, timing=not args.no_timing):
        sys.stdout.write(json.dumps(record) + "\n")
        sys.stdout.flush()


COMMANDS = {"solve": _run_solve, "track": _run_track, "compare": _run_compare, "grasp": _run_grasp, "batch": _run_batch}


def run(argv: Sequence[str] | None = None) -> int:
    """Parse ``argv`` and run its command; returns the exit code."""
    args = build_parser().parse_args(argv)
    COMMANDS[args.command](args)
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    try:
        return run(argv)
    except (InputError, UnsupportedMethod) as exc:
        print(f"error: {str(exc).splitlines()[0] if str(exc) else 'bad input'}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
