"""The ``octgrasp`` command line: parse, call one API function, print.

Bad input gives one ``error: ...`` line on stderr and exit code 2; a valid
problem without a grasp is an answer (status "infeasible", exit 0).  The
numerical modules are imported by the command that needs them, so that
``octgrasp --help`` and argument errors answer at once.
"""

from __future__ import annotations

import argparse
import math
import os
import signal
import sys
import warnings
from pathlib import Path
from typing import Any, Sequence

from .atomicio import write_atomic
from .batchcli import add_batch, add_reach, run_batch_command, run_reach_command
from .errors import InputError, UnsupportedMethod
from .interrupts import interrupted, stop_on_signals
from .options import METHODS, OBJECTIVES, GraspOptions
from .version import VERSION

#: The ``--units`` choices (objects.UNITS; repeated here so that --help imports no numpy).
UNIT_CHOICES = ("mm", "cm", "m")
SCENE_HELP = "write a 3-D scene of {what}: PATH.glb (glTF) or PATH.html (opens offline in a browser)"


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


def _path(text: str) -> str:
    if not text:
        raise argparse.ArgumentTypeError("an empty path (give a file name, or - for stdout where allowed)")
    return text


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
    p.add_argument("--json", type=_path, metavar="PATH", help="write JSON to PATH, or - for stdout")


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
    s.add_argument("--plot", type=_path, metavar="PNG", help="write a 3-D picture of the solutions")
    s.add_argument("--scene", metavar="PATH", help=SCENE_HELP.format(what="the first solution and its circle"))


def _add_compare(sub: Any) -> None:
    c = sub.add_parser("compare", help="every method on one problem, in one run")
    _add_problem_arguments(c)
    c.add_argument("--plot", type=_path, metavar="PNG", help="write the families map (k1, phi1) to PNG")


def _add_grasp_options(g: argparse.ArgumentParser) -> None:
    g.add_argument("--robot", help="arm description (TOML); the OctArm by default")
    g.add_argument("--planes", type=_count, default=256, help="spiral cutting planes besides the principal axes' (256)")
    g.add_argument("--wrap", type=_number, default=0.7, help="wrap at least a*pi*r, a in (0, 2] (default 0.7)")
    g.add_argument(
        "--wrap-rule", default="at-least", help="at-least (default) or paper (sum s_min <= a pi r <= sum s_max)"
    )
    g.add_argument("--method", default="nlp", help=f"one of {', '.join(METHODS)} (default nlp)")
    g.add_argument("--objective", default="max-wrap", help=f"one of {', '.join(OBJECTIVES)} (default max-wrap)")
    g.add_argument("--top", type=_count, default=5, help="grasps to report: the first of the ranking (default 5)")
    g.add_argument(
        "--max-solves", type=_count, metavar="N", help="search at most N (circle, model) pairs (status partial)"
    )
    g.add_argument("--friction", type=_number, default=0.5, metavar="MU", help="friction coefficient mu (default 0.5)")
    g.add_argument(
        "--gravity", type=_number, nargs=3, default=(0.0, 0.0, -1.0), metavar=("GX", "GY", "GZ"),
        help="direction of the object's weight, base frame (default 0 0 -1)",
    )  # fmt: skip
    g.add_argument("--workers", type=_count, help="processes for the search (default 1)")
    g.add_argument("--time-limit", type=_number, metavar="S", help="stop searching after S seconds (status partial)")
    g.add_argument(
        "--grasp-point",
        type=_number,
        nargs=3,
        metavar=("X", "Y", "Z"),
        help="point the planes pass through, base frame, cm (default: centre of mass; with --at: "
        "of the object rotated but not yet moved)",
    )
    g.add_argument(
        "--units", choices=UNIT_CHOICES, help="unit of the mesh's coordinates (default: the file's, else cm)"
    )
    pose = g.add_mutually_exclusive_group()
    pose.add_argument("--translate", type=_number, nargs=3, metavar=("X", "Y", "Z"), help="object translation, cm")
    pose.add_argument(
        "--at",
        type=_number,
        nargs=3,
        metavar=("X", "Y", "Z"),
        help="put the object's grasp point here, cm (instead of --translate; for the OctArm: --at 30 37.5 60)",
    )
    g.add_argument("--rotate", type=_number, nargs=3, metavar=("RX", "RY", "RZ"), help="object rotation vector, rad")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="octgrasp", description="Grasping configurations of continuum arms (Li & Xiao), as an NLP.")
    parser.add_argument("--version", action="version", version=f"octgrasp {VERSION}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    _add_solve(sub)
    _add_compare(sub)
    g = sub.add_parser("grasp", help="grasps of a 3-D object (mesh file or TOML [object])")
    g.add_argument("mesh", help="mesh file (STL, OBJ, PLY, GLB/GLTF ...) or TOML with an [object] table")
    g.add_argument("--json", type=_path, metavar="PATH", help="write JSON to PATH, or - for stdout")
    g.add_argument("--plot", type=_path, metavar="PNG", help="write a 3-D picture of the best grasp")
    g.add_argument("--scene", metavar="PATH", help=SCENE_HELP.format(what="the best grasp, the object and its circle"))
    _add_grasp_options(g)
    add_batch(sub, _add_grasp_options)
    add_reach(sub, _add_grasp_options)
    for command in sub.choices.values():
        command.add_argument(
            "--no-timing",
            action="store_true",
            help="leave wall times out of the JSON (equal seeds then give equal bytes)",
        )
    return parser


class _StdoutError(Exception):
    """Standard output could not be written (not a broken pipe)."""


def _say(text: str, end: str = "\n") -> None:
    """A line on stdout, flushed now, so that a full disk shows here and a
    closed pipe raises BrokenPipeError here (both handled by :func:`main`)."""
    try:
        sys.stdout.write(text + end)
        sys.stdout.flush()
    except BrokenPipeError:
        raise
    except OSError as exc:
        raise _StdoutError(exc.strerror or str(exc)) from None


def _warn(text: str) -> None:
    """A line on stderr; if stderr itself cannot be written, nothing more can be said."""
    try:
        print(text, file=sys.stderr, flush=True)
    except (OSError, ValueError):
        pass


def _emit(result: Any, args: argparse.Namespace) -> None:
    """The common tail of solve, compare and grasp: JSON (to a path, written
    atomically, or stdout), a picture, a scene, and the table unless the JSON
    went to stdout."""
    if args.json == "-":
        _say(result.to_json(timing=not args.no_timing))
    elif args.json:
        write_atomic(args.json, (result.to_json(timing=not args.no_timing) + "\n").encode())
    if getattr(args, "plot", None):
        result.plot(args.plot)
    if getattr(args, "scene", None):
        result.scene(args.scene)
    if args.json != "-":
        _say(result.table())


# The commands import the numerical modules where they run: casadi, scipy
# and trimesh cost about a second to import, which --help never needs.


def _check_scene_path(args: argparse.Namespace) -> None:
    """A ``--scene`` path of the wrong kind is refused before any solving."""
    if getattr(args, "scene", None):
        from .scene import SUFFIXES  # deferred: trimesh (see above)

        if Path(args.scene).suffix.lower() not in SUFFIXES:
            raise InputError(f"--scene {args.scene}: the file must end in {' or '.join(SUFFIXES)}")


def _load_problem(args: argparse.Namespace) -> Any:
    """The problem file; a mesh or object file given instead points to ``grasp``."""
    from .problem import load_problem  # deferred: casadi (see above)

    try:
        return load_problem(args.problem, robot=args.robot)
    except InputError:
        from .objects import object_kind  # deferred: trimesh, only for this hint

        kind = object_kind(args.problem)
        if kind is not None:
            what = "a mesh" if kind == "mesh" else "an object file ([object] table)"
            raise InputError(
                f"{args.problem} is {what}, not a problem file: use octgrasp grasp {args.problem}"
            ) from None
        raise


def _run_solve(args: argparse.Namespace) -> None:
    from .solver import solve  # deferred: casadi, scipy (see above)

    _check_scene_path(args)
    problem = _load_problem(args)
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


def _run_compare(args: argparse.Namespace) -> None:
    from .comparison import compare  # deferred: casadi, scipy (see above)

    _emit(compare(_load_problem(args), seed=args.seed, starts=args.starts), args)


def _grasp_settings(args: argparse.Namespace) -> dict[str, Any]:
    """The grasp options and the robot, checked before any object is read."""
    from .problem import load_robot  # deferred: casadi (see above)

    settings = {
        "planes": args.planes,
        "wrap": args.wrap,
        "wrap_rule": args.wrap_rule,
        "method": args.method,
        "objective": args.objective,
        "top": args.top,
        "max_solves": args.max_solves,
        "friction": args.friction,
        "gravity": tuple(args.gravity),
        "workers": max(1, args.workers or 1),
        "time_limit": args.time_limit,
    }
    GraspOptions(**settings)
    settings["robot"] = load_robot(args.robot) if args.robot else None
    return settings


def _pose(args: argparse.Namespace) -> dict[str, Any]:
    import numpy as np  # deferred: numpy (see above)

    def vec(v: Any) -> Any:
        return None if v is None else np.array(v, dtype=float)

    return {
        "translation": vec(args.translate),
        "rotation": vec(args.rotate),
        "grasp_point": vec(args.grasp_point),
        "units": args.units,
        "at": vec(args.at),
    }


def _run_grasp(args: argparse.Namespace) -> None:
    from .grasping import grasp_object  # deferred: casadi, scipy, trimesh, fcl (see above)
    from .objects import load_object  # deferred: trimesh (see above)
    from .placement import placement_warnings  # deferred: trimesh (see above)

    _check_scene_path(args)
    settings = _grasp_settings(args)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a non-watertight mesh is reported in the result's warnings
        obj = load_object(args.mesh, **_pose(args))
    # said now, before the search; grasp_object puts the same lines in the result's warnings
    for note in obj.warnings + placement_warnings(obj, settings["robot"], args.wrap, args.wrap_rule):
        _warn(f"warning: {note}")
    _emit(grasp_object(obj, progress=sys.stderr.isatty() and args.json != "-", **settings), args)


def _run_batch(args: argparse.Namespace) -> None:
    run_batch_command(args, _grasp_settings(args), _pose(args), _say, _warn)


def _run_reach(args: argparse.Namespace) -> None:
    run_reach_command(args, _grasp_settings(args), _pose(args), _say, _warn)


COMMANDS = {"solve": _run_solve, "compare": _run_compare, "grasp": _run_grasp, "batch": _run_batch, "reach": _run_reach}


def run(argv: Sequence[str] | None = None) -> int:
    """Parse ``argv`` and run its command; returns the exit code.  No arguments at all: the
    usage on stderr and exit code 2, as Unix tools do."""
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser()
    if not argv:
        _warn(parser.format_help().rstrip("\n"))
        return 2
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version: their text must have reached stdout
        _say("", end="")
        return int(exc.code or 0)
    COMMANDS[args.command](args)
    return 0


#: Exit code when stdout is a pipe closed by its reader (``| head``): what a
#: shell reports for a tool killed by SIGPIPE, 128 + 13, said quietly.
EXIT_BROKEN_PIPE = 141


def _quiet_stdout() -> None:
    """Point stdout at /dev/null, so that the interpreter's last flush of
    what is still buffered cannot fail (and print) again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):
        pass


def main(argv: Sequence[str] | None = None) -> int:
    """The console entry point: :func:`run` with every failure one line and
    an exit code: 2 bad input or an output that cannot be written (a full
    disk), 130/143 SIGINT/SIGTERM (:mod:`interrupts`), 141 a closed pipe."""
    with stop_on_signals():
        try:
            return run(argv)
        except (InputError, UnsupportedMethod) as exc:
            _warn(f"error: {str(exc).splitlines()[0] if str(exc) else 'bad input'}")
            return 2
        except _StdoutError as exc:
            _quiet_stdout()
            _warn(f"error: cannot write to standard output: {exc}")
            return 2
        except BrokenPipeError:
            _quiet_stdout()
            return EXIT_BROKEN_PIPE
        except KeyboardInterrupt as exc:
            return _stopped(getattr(exc, "signum", signal.SIGINT))
        except Exception:
            if interrupted() is None:
                raise
            return _stopped(interrupted() or signal.SIGINT)  # e.g. a pool broken by the signal first


def _stopped(signum: int) -> int:
    _warn(f"error: interrupted by {signal.Signals(signum).name}; files written so far are complete")
    return 128 + signum


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
