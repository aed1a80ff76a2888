"""The ``octgrasp`` command line: parse, call one API function, print.

Bad input gives one ``error: ...`` line on stderr and exit code 2; a valid
problem without a grasp is an answer (status "infeasible", exit 0); an
internal error (a bug) is one line too, and exit code 1 (:mod:`bugreport`).  The
numerical modules are imported by the command that needs them, so that
``octgrasp --help`` and argument errors answer at once.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import warnings
from pathlib import Path
from typing import Any, Mapping, Sequence

from ..core.errors import InputError, UnsupportedMethod
from ..core.limits import MAX_WORKERS
from ..core.options import GraspOptions
from ..runtime.atomicio import write_atomic
from ..runtime.interrupts import interrupted, stop_on_signals
from ..runtime.processes import usable_cpus
from .arguments import build_parser
from .batch_commands import progress_shown, run_batch_command, run_reach_command
from .bugreport import print_bug, said_in_one_line
from .simulate_command import run_simulate_command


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


#: The arguments that name files a command reads (one path, or a list of them).
INPUT_ARGUMENTS = ("mesh", "problem", "robot", "grasps", "obstacle")


def _check_not_an_input(args: argparse.Namespace) -> None:
    """An InputError when ``--json``, ``--plot`` or ``--scene`` names a file the command reads (a new
    user's ``--json can.stl`` replaced the mesh with the answer)."""
    inputs = []
    for name in INPUT_ARGUMENTS:
        given = getattr(args, name, None)
        for path in given if isinstance(given, list) else [given]:
            if isinstance(path, (str, Path)) and os.path.isfile(path):
                inputs.append((name, path))
    for option in ("json", "plot", "scene"):
        out = getattr(args, option, None)
        if not isinstance(out, str) or out == "-" or not os.path.isfile(out):
            continue
        for name, path in inputs:
            if os.path.samefile(out, path):
                what = f"the {name} file" if name != "mesh" else "the mesh (or object file)"
                raise InputError(f"--{option} {out} is {what} this command reads: give another path")


def _check_output_paths(args: argparse.Namespace) -> None:
    """The ``--json``, ``--plot`` and ``--scene`` paths, refused before any solving when they cannot
    be written: a missing folder or a directory (as ``batch --out``), a picture or scene suffix
    of no format written."""
    from ..batch.batchfile import check_output  # deferred: the batch layer, only when writing (see above)

    _check_not_an_input(args)
    if args.json and args.json != "-":
        check_output(args.json)
    if getattr(args, "plot", None):
        from ..viz.views import check_figure_path  # deferred: numpy, matplotlib (see above)

        check_figure_path(check_output(args.plot))
    if getattr(args, "scene", None):
        from ..viz.scene import SUFFIXES  # deferred: trimesh (see above)

        if Path(args.scene).suffix.lower() not in SUFFIXES:
            raise InputError(f"--scene {args.scene}: the file must end in {' or '.join(SUFFIXES)}")
        check_output(args.scene)


def _load_problem(args: argparse.Namespace) -> Any:
    """The problem file; a mesh or object file given instead points to ``grasp``."""
    from ..core.problem import load_problem  # deferred: casadi (see above)

    try:
        return load_problem(args.problem, robot=args.robot)
    except InputError:
        from ..objects.loading import object_kind  # deferred: trimesh, only for this hint

        kind = object_kind(args.problem)
        if kind in ("urdf", "mjcf"):
            what = "a URDF" if kind == "urdf" else "a MuJoCo model (MJCF)"
            raise InputError(
                f"{args.problem} is {what}, not a problem file: octgrasp grasp {args.problem} names the mesh "
                "it holds and the options that grasp it"
            ) from None
        if kind is not None:
            what = "a mesh" if kind == "mesh" else "an object file ([object] table)"
            raise InputError(
                f"{args.problem} is {what}, not a problem file: use octgrasp grasp {args.problem}"
            ) from None
        raise


def _run_solve(args: argparse.Namespace) -> None:
    from ..core.reference import read_reference  # deferred: casadi, scipy (see above)
    from ..solving.solver import solve  # deferred: casadi, scipy (see above)

    _check_output_paths(args)
    problem = _load_problem(args)
    if (args.object or args.start) and not args.approach:
        raise InputError("--object and --start are options of --approach")
    _check_start(args, problem.robot)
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
    _say_distance(result.stats, args)
    _say_approach(result.stats, args)


def _say_distance(stats: Mapping[str, Any], args: argparse.Namespace) -> None:
    """One line under the table for ``--objective near``: the answer's
    distance to the reference, and each family's nearest (the JSON has them)."""
    if args.objective != "near" or args.json == "-" or stats.get("distance") is None:
        return
    families = ", ".join(f"{f['family']}: {f['distance']:.4f}" for f in stats.get("nearest_per_family", []))
    _say(f"distance to the reference: {stats['distance']:.4f} (nearest per family: {families})")


def _approach(problem: Any, result: Any, args: argparse.Namespace) -> None:
    """Plan the approach to the result's first grasp into its stats; with
    --plot, draw the path (and leave the solutions' picture out)."""
    from ..motion.approach import approach_for_result  # deferred: trimesh, fcl (see above)

    approach = approach_for_result(problem, result, args.object, args.start)
    if approach is not None and args.plot:
        approach.plot(args.plot, problem.circle, f"{problem.name}: approach")
        args.plot = None


def _run_compare(args: argparse.Namespace) -> None:
    from ..solving.comparison import compare  # deferred: casadi, scipy (see above)

    _check_output_paths(args)
    _emit(compare(_load_problem(args), seed=args.seed, starts=args.starts), args)


def _grasp_settings(args: argparse.Namespace) -> dict[str, Any]:
    """The grasp options and the robot, checked before any object is read."""
    from ..core.problem import load_robot  # deferred: casadi (see above)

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
        "workers": args.workers or min(usable_cpus(), MAX_WORKERS),
        "time_limit": args.time_limit,
        "mass": args.mass,
        "density": args.density,
        "safety": args.safety,
    }
    GraspOptions(**settings)
    settings["robot"] = load_robot(args.robot) if args.robot else None
    return settings


def _pose(args: argparse.Namespace) -> Any:
    """The :class:`objects.pose.Pose` of the options (checked)."""
    from ..objects.pose import Pose  # deferred: numpy (see above)

    return Pose(args.units, args.scale, args.translate, args.rotate, args.at, args.grasp_point)


def _world(args: argparse.Namespace) -> Any:
    """The :class:`objects.world.World` of the options (checked)."""
    from ..objects.world import World  # deferred: trimesh (see above)

    clearance = 0.0 if args.clearance is None else args.clearance
    return World(tuple(args.obstacle or ()), args.support, clearance, args.target)


def _run_grasp(args: argparse.Namespace) -> None:
    from ..grasping.pipeline import grasp_object  # deferred: casadi, scipy, trimesh, fcl (see above)
    from ..objects.loading import load_object  # deferred: trimesh (see above)
    from ..objects.placement import placement_warnings  # deferred: trimesh (see above)

    _check_output_paths(args)
    settings = _grasp_settings(args)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a non-watertight mesh is reported in the result's warnings
        obj = load_object(args.mesh, pose=_pose(args), world=_world(args))
    # said now, before the search; grasp_object puts the same lines in the result's warnings
    said = obj.warnings + placement_warnings(obj, settings["robot"], args.wrap, args.wrap_rule)
    for note in said:
        _warn(f"warning: {note}")
    if (args.start or args.approach_grasp is not None) and not args.approach:
        raise InputError(f"{'--start' if args.start else '--approach-grasp'} is an option of --approach")
    if (args.approach_grasp or 0) >= args.top:  # refused before the search: it cannot report that grasp
        raise InputError(f"--approach-grasp {args.approach_grasp} is past the grasps reported (--top {args.top})")
    _check_start(args, settings["robot"])
    result = grasp_object(obj, progress=progress_shown(args), **settings)
    for note in result.object.warnings:  # those found in the search: the cuts' size, circles not proved minimal
        if note not in said:
            _warn(f"warning: {note}")
    if args.approach:
        _grasp_approach(result, args)
    _emit(result, args)
    _say_approach(result.stats, args)


def _say_approach(stats: Mapping[str, Any], args: argparse.Namespace) -> None:
    """One line under the table on the approach planned (the JSON has the path)."""
    approach = stats.get("approach")
    if approach is None or args.json == "-":
        return
    said = "approach" if not approach.get("grasp") else f"approach to grasp {approach['grasp']}"
    if approach.get("plan") is None:
        tried = ", ".join(
            f"{p['name']}: {p['note']}"
            if p.get("first_collision") is None
            else f"{p['name']} penetrates at sample {p['first_collision']['sample']}"
            for p in approach.get("plans", [])
        )
        _say(f"{said}: none free ({approach.get('reason') or tried})")
    else:
        clearance = approach["clearance_cm"]
        gap = "" if clearance is None else f", clearance {clearance:.2f} cm"
        refused = [p["name"] for p in approach.get("plans", []) if not p["free"]]
        after = f" ({', '.join(refused)} refused)" if refused else ""
        _say(f"{said}: {approach['plan']}, free, {len(approach['path'])} samples{gap}{after}")


def _check_start(args: argparse.Namespace, robot: Any) -> None:
    """A bad --start is an error before the search, not after it (``robot``
    None: the OctArm)."""
    if args.start:
        # deferred: trimesh, fcl, numpy (see above)
        from ..core.reference import read_reference
        from ..core.robot import octarm
        from ..motion.approach import check_start

        check_start(read_reference(args.start, "start"), octarm() if robot is None else robot)


def _grasp_approach(result: Any, args: argparse.Namespace) -> None:
    """Plan the approach to the best grasp into the result's stats; with
    --plot, draw the path (and leave the grasp's picture out)."""
    from ..motion.approach import approach_for_grasp_result  # deferred: trimesh, fcl (see above)

    index = args.approach_grasp or 0
    approach = approach_for_grasp_result(result, args.start, index)
    if approach is not None and args.plot:
        which = "the best grasp" if index == 0 else f"grasp {index}"
        approach.plot(args.plot, result.grasps[index].circle, f"{result.object.name}: approach to {which}")
        args.plot = None


def _run_batch(args: argparse.Namespace) -> None:
    run_batch_command(args, _grasp_settings(args), _pose(args), _say, _warn, _world(args))


def _run_reach(args: argparse.Namespace) -> None:
    run_reach_command(args, _grasp_settings(args), _pose(args), _say, _warn, _world(args))


def _run_simulate(args: argparse.Namespace) -> None:
    _check_output_paths(args)  # before the search and the simulation, as grasp's
    run_simulate_command(args, _grasp_settings(args), _pose(args), _say, _warn)


def _run_track(args: argparse.Namespace) -> None:
    from ..core.models import GraspModel  # deferred: casadi (see above)
    from ..core.problem import load_robot  # deferred: casadi (see above)
    from ..core.reference import read_reference  # deferred: casadi, scipy (see above)
    from ..core.robot import octarm  # deferred: numpy (see above)
    from ..online.planner import Planner  # deferred: casadi, scipy (see above)
    from ..online.tracking import json_lines  # deferred: casadi, scipy (see above)

    robot = load_robot(args.robot) if args.robot else octarm()
    model = GraspModel(args.model, robot.n_sections, special=args.special)
    reference = None if args.reference is None else read_reference(args.reference)
    planner = Planner(robot, model, reference=reference, starts=args.starts)
    for line in json_lines(planner, sys.stdin, timing=not args.no_timing):
        _say(line)


COMMANDS = {
    "solve": _run_solve,
    "track": _run_track,
    "compare": _run_compare,
    "grasp": _run_grasp,
    "batch": _run_batch,
    "reach": _run_reach,
    "simulate": _run_simulate,
}


def parse(argv: Sequence[str]) -> argparse.Namespace | int:
    """The parsed ``argv``, or the exit code of a run that ends here: no arguments at all (the
    usage on stderr and exit code 2, as Unix tools do), ``--help`` or ``--version`` (0)."""
    parser = build_parser()
    if not argv:
        _warn(parser.format_help().rstrip("\n"))
        return 2
    try:
        return parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version: their text must have reached stdout
        _say("", end="")
        return int(exc.code or 0)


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
    """The console entry point: parse, run the command, and say every failure
    in one line with an exit code: 2 bad input or an output that cannot be
    written (a full disk), 130/143 SIGINT/SIGTERM (:mod:`interrupts`), 141 a
    closed pipe, 1 an internal error (a bug: :mod:`bugreport`; its traceback
    with --debug)."""
    args: argparse.Namespace | int | None = None
    with stop_on_signals():
        try:
            args = parse(sys.argv[1:] if argv is None else list(argv))
            if isinstance(args, int):
                return args
            if sys.stderr.isatty() and not getattr(args, "quiet", False):  # where the progress bars are
                from tqdm import tqdm  # deferred with it

                from ..core.jit import announce_compilation  # deferred: numba, numpy (see above)

                announce_compilation(lambda note: tqdm.write(note, file=sys.stderr))
            with said_in_one_line(args.debug):
                COMMANDS[args.command](args)
            return 0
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
        except Exception as exc:
            if interrupted() is not None:  # e.g. a pool broken by the signal first
                return _stopped(interrupted() or signal.SIGINT)
            return print_bug(exc, bool(getattr(args, "debug", False)), _warn)


def _stopped(signum: int) -> int:
    _warn(f"error: interrupted by {signal.Signals(signum).name}; files written so far are complete")
    return 128 + signum


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
