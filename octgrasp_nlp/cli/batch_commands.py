"""How the command line's ``batch`` and ``reach`` run (their parsers are in
:mod:`arguments`).

:mod:`cli` hands each command its checked grasp settings, the pose and its
ways to print (``say`` a line on stdout, ``warn`` a line on stderr).  Like
:mod:`cli`, this module imports no numerical package until a command runs.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any, Callable

from ..core.errors import InputError


def progress_shown(args: argparse.Namespace) -> bool:
    """Whether a command draws its progress bar: on a terminal (stderr), unless ``--quiet``."""
    return not args.quiet and sys.stderr.isatty()


def _engine(args: argparse.Namespace, settings: dict[str, Any]) -> dict[str, Any]:
    """The run's ``scheduler``, ``workers``, ``dashboard`` and ``progress`` arguments of the API."""
    if args.scheduler is not None:
        settings["workers"] = args.workers  # None: one per usable CPU for a LocalCluster
    return {"scheduler": args.scheduler, "dashboard": args.dashboard, "progress": progress_shown(args)}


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
    pose: Any,
    say: Callable[[str], None],
    warn: Callable[[str], None],
    world: Any = None,
) -> None:
    """``octgrasp batch``: :func:`batch.grasp_batch` with a line per record on stdout (the run's
    ``world``: obstacles, support, clearance and target)."""
    from ..batch.runner import grasp_batch  # deferred: casadi, scipy, trimesh, fcl (see cli)

    grasp_batch(
        args.objects,
        args.out,
        timing=not args.no_timing,
        on_record=_reporter(say, warn),
        force=args.force,
        retry_errors=args.retry_errors,
        on_message=warn,
        pose=pose,
        world=world,
        **_engine(args, settings),
        **settings,
    )


def run_reach_command(
    args: argparse.Namespace,
    settings: dict[str, Any],
    pose: Any,
    say: Callable[[str], None],
    warn: Callable[[str], None],
    world: Any = None,
) -> None:
    """``octgrasp reach``: :func:`reach.reach_map`, a line per record, then a summary line (the
    ``world`` goes with the object to every point)."""
    from ..batch.reach import reach_map  # deferred: casadi, scipy, trimesh, fcl (see cli)

    if pose.translation is not None or pose.at is not None:
        raise InputError("reach places the object itself (--box, --step): --at and --translate are not used")
    result = reach_map(
        args.mesh,
        args.box,
        args.step,
        args.out,
        rotations=args.rotations,
        rotation=pose.rotation,
        grasp_point=pose.grasp_point,
        units=pose.units,
        scale=pose.scale,
        timing=not args.no_timing,
        plot=args.plot,
        on_record=_reporter(say, warn),
        on_message=warn,
        force=args.force,
        retry_errors=args.retry_errors,
        world=world,
        **_engine(args, settings),
        **settings,
    )
    graspable = int(result.per_point()[0].sum())
    say(f"{args.mesh}: graspable at {graspable} of {len(result.points)} grid points; records in {args.out}")
