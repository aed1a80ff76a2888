"""The command line's ``batch`` and ``reach``: their own arguments, and how they run.

:mod:`cli` adds the grasp options to both parsers and hands each command its
checked grasp settings, the pose and its ways to print (``say`` a line on
stdout, ``warn`` a line on stderr).  Like :mod:`cli`, this module imports no
numerical package until a command runs.
"""

from __future__ import annotations

import argparse
import math
import sys
from typing import Any, Callable

from .errors import InputError

SCHEDULER_HELP = (
    "run the jobs on Dask: 'local' starts a LocalCluster of --workers processes (default: one per core), "
    "an address (tcp://host:8786) uses that cluster (default: one job after another in this process)"
)


def _finite(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"not a finite number: {text!r}")
    return value


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", required=True, metavar="JSONL", help="output file (lines already there are kept)")
    p.add_argument("--force", action="store_true", help="resume an output made with other options")
    p.add_argument("--retry-errors", action="store_true", help="redo the jobs recorded as errors")
    p.add_argument("--scheduler", metavar="local|ADDRESS", help=SCHEDULER_HELP)


def add_batch(sub: Any, add_grasp_options: Callable[[argparse.ArgumentParser], None]) -> None:
    """The ``batch`` parser; ``add_grasp_options`` adds the options it shares with ``grasp``."""
    b = sub.add_parser("batch", help="grasps of many objects or jobs, one JSON line each (resumable, Dask)")
    b.add_argument(
        "objects", help="a folder of objects, a glob pattern, or a job manifest (.jsonl or .csv, one job a line)"
    )
    _common(b)
    add_grasp_options(b)


def add_reach(sub: Any, add_grasp_options: Callable[[argparse.ArgumentParser], None]) -> None:
    """The ``reach`` parser; ``add_grasp_options`` adds the options it shares with ``grasp``
    (``--planes`` defaults to 32 here)."""
    r = sub.add_parser(
        "reach",
        help="a graspability map: the grasp search with the object at every point of a grid (and turns about z)",
        description="Places the object's grasp point at every grid point of the box (in --rotations turns about z) "
        "and searches each for grasps, as batch jobs; --planes is 32 here unless given.",
    )
    r.add_argument("mesh", help="mesh file or TOML with an [object] table")
    r.add_argument(
        "--box", type=_finite, nargs=6, required=True, metavar=("XMIN", "XMAX", "YMIN", "YMAX", "ZMIN", "ZMAX"),
        help="where the grasp point goes, base frame, cm",
    )  # fmt: skip
    r.add_argument("--step", type=_finite, required=True, metavar="S", help="grid step, cm")
    r.add_argument("--rotations", type=int, default=1, metavar="K", help="turns about z per point: 2 pi k / K (1)")
    r.add_argument("--plot", metavar="PNG", help="write the map: one panel per z level, coloured by best epsilon")
    _common(r)
    add_grasp_options(r)
    r.set_defaults(planes=32)  # reach.REACH_PLANES (set after the argument: it replaces its default)


def _engine(args: argparse.Namespace, settings: dict[str, Any]) -> dict[str, Any]:
    """The run's ``scheduler``, ``workers`` and ``progress`` arguments of the API."""
    if args.scheduler is not None:
        settings["workers"] = args.workers  # None: one per core for a LocalCluster
    return {"scheduler": args.scheduler, "progress": sys.stderr.isatty()}


def _reporter(say: Callable[[str], None], warn: Callable[[str], None]) -> Callable[[dict[str, Any]], None]:
    def report(record: dict[str, Any]) -> None:
        grasps = record.get("grasps", [])
        count = grasps if isinstance(grasps, int) else len(grasps)
        own = record.get("job") or {k: record[k] for k in ("at", "rotation") if k in record}
        where = f" ({', '.join(f'{k} {v}' for k, v in own.items())})" if own else ""
        say(f"{record['file']}{where}: {record['status']}, {count} grasp(s)")
        for note in record.get("warnings", []):
            warn(f"warning: {record['file']}: {note}")

    return report


def run_batch_command(
    args: argparse.Namespace,
    settings: dict[str, Any],
    pose: dict[str, Any],
    say: Callable[[str], None],
    warn: Callable[[str], None],
) -> None:
    """``octgrasp batch``: :func:`batch.grasp_batch` with a line per record on stdout."""
    from .batch import grasp_batch  # deferred: casadi, scipy, trimesh, fcl (see cli)

    grasp_batch(
        args.objects,
        args.out,
        timing=not args.no_timing,
        on_record=_reporter(say, warn),
        force=args.force,
        retry_errors=args.retry_errors,
        on_message=warn,
        **_engine(args, settings),
        **pose,
        **settings,
    )


def run_reach_command(
    args: argparse.Namespace,
    settings: dict[str, Any],
    pose: dict[str, Any],
    say: Callable[[str], None],
    warn: Callable[[str], None],
) -> None:
    """``octgrasp reach``: :func:`reach.reach_map`, a line per record, then a summary line."""
    from .reach import reach_map  # deferred: casadi, scipy, trimesh, fcl (see cli)

    if pose["translation"] is not None or pose["at"] is not None:
        raise InputError("reach places the object itself (--box, --step): --at and --translate are not used")
    result = reach_map(
        args.mesh,
        args.box,
        args.step,
        args.out,
        rotations=args.rotations,
        rotation=pose["rotation"],
        grasp_point=pose["grasp_point"],
        units=pose["units"],
        timing=not args.no_timing,
        plot=args.plot,
        on_record=_reporter(say, warn),
        on_message=warn,
        force=args.force,
        retry_errors=args.retry_errors,
        **_engine(args, settings),
        **settings,
    )
    graspable = int(result.per_point()[0].sum())
    say(f"{args.mesh}: graspable at {graspable} of {len(result.points)} grid points; records in {args.out}")
