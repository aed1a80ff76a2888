"""Grasps of many objects: one JSON line per job, resumable, one run at a time, here or on Dask.

:func:`grasp_batch` runs :func:`grasping.grasp_object` for every job of a
folder, a glob, a manifest or a list (:mod:`jobs`: an object file with,
from a manifest, a pose and options of its own) and appends one JSON line per
job to an output file (:mod:`batchfile`); a bad object becomes a record with
``"status": "error"`` instead of stopping the batch.  The output is JSON Lines
(UTF-8, one JSON object a line):

- its first line is a **header**, ``{"format": "octgrasp-batch", "version": 1,
  "options": {...}}``: the grasp options, the arm and the pose of the run (not
  ``workers``, which changes how fast, not what is searched);
- every other line is a **record**: the :class:`grasping.GraspResult`'s dict
  (or ``status``/``error``) with ``file`` (the path as found), ``key`` and, for
  a job with settings of its own, ``job`` (those settings: its options and pose
  are the header's with these over them).  The key is the object's resolved
  path and the SHA-256 of its bytes (of the mesh a TOML ``[object]`` names
  too), ``"/abs/mug.stl#sha256=..."``, then for a job with settings of its own
  ``?`` and their canonical JSON (:func:`jobs.job_key`);
- a later header (a resume with other options and ``force``) holds for the
  records after it; the last record of a key is the one that counts.

A run resumes where the last one stopped: jobs whose key is recorded are
skipped (error records too, unless ``retry_errors``), so another spelling of
the same folder or a moved manifest finds its records, and an edited file or
manifest line is redone (its key changed) while the other lines are not.  A
resume with other run options is refused unless ``force``.  Before
appending, a torn last line (a run killed mid-write, a full disk) is cut off
and logged.  The run holds an exclusive ``flock`` on ``.OUT.lock`` beside the
output (holding "pid N on HOST"): a second run on the same output is refused
and told who holds it; the kernel releases the lock when the run ends,
crashes or is killed.  The output and its lock file are never read as objects.

**Engines.**  By default the jobs run one after another in this process
(each search with ``workers`` processes); with ``scheduler`` they run on Dask
(:mod:`cluster`: a LocalCluster, or a cluster's address), one job per worker
process, and this process writes each record as it arrives.  A record's bytes
do not depend on the engine or the number of workers (without timing); the
order of the lines does: job order here, completion order on Dask.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import json
import logging
import os
import warnings
from pathlib import Path
from typing import Any, Callable, Generator, Sequence

import numpy as np

from ..core.errors import InputError
from ..core.limits import MAX_WORKERS
from ..core.options import GraspOptions, check_address, check_count
from ..core.robot import Robot, octarm
from ..grasping.pipeline import grasp_object
from ..objects.loading import load_object
from ..objects.pose import Pose
from ..objects.world import World
from ..runtime.interrupts import interrupted
from ..runtime.processes import usable_cpus
from ..runtime.progress import BatchProgress
from .batchfile import OutputLock, append_line, check_output, lock_path, open_appending, read_output, start_output
from .jobs import Job, collect_jobs, job_keys, job_options

_log = logging.getLogger("octgrasp_nlp")

__all__ = ["OutputLock", "grasp_batch", "run_batch", "run_job"]


def run_options(options: GraspOptions, robot: Robot | None, pose: Pose, world: World | None = None) -> dict[str, Any]:
    """The header's options: what decides a record (as JSON gives them back); the pose's and
    the world's keys as :meth:`pose.Pose.header` and :meth:`world.World.header` give them."""
    fields = {k: v for k, v in dataclasses.asdict(options).items() if k != "workers"}
    fields["robot"] = dataclasses.asdict(robot if robot is not None else octarm())
    fields.update(pose.header())
    fields.update(World().header() if world is None else world.header())
    return json.loads(json.dumps(fields, allow_nan=False))


def _grasp_record(path: Path, robot: Robot | None, place: tuple[Pose, World], timing: bool, settings: dict) -> dict:
    """One object's record (an error record when it cannot be grasped), in its world."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            obj = load_object(path, pose=place[0], world=place[1])
        record = grasp_object(obj, robot=robot, **settings).to_dict(timing=timing)
        json.dumps(record, allow_nan=False)  # a non-finite number is a bug: an error record, not invalid JSON
    except InputError as exc:  # one bad object does not stop the batch
        record = {"status": "error", "error": str(exc)}
    except Exception as exc:  # nor does a failure of a library on it (logged in full)
        if interrupted() is not None:  # a pool broken by the signal that stops the run: not this object's fault
            raise
        _log.exception("%s: unexpected failure", path)
        record = {"status": "error", "error": f"unexpected {type(exc).__name__}: {str(exc)[:200]}"}
    return record


#: Turns a job's grasp record into the record written (:mod:`reach` keeps a summary).
Summary = Callable[[dict[str, Any], Job], dict[str, Any]]


def run_job(
    job: Job,
    robot: Robot | None,
    pose: Pose,
    settings: dict[str, Any],
    timing: bool = True,
    summary: Summary | None = None,
    world: World | None = None,
) -> dict[str, Any]:
    """One job's record, in this process or a Dask worker: the run's pose and
    grasp options with the job's own over them (its ``at`` or ``translation``
    replaces both of the run's); ``job`` holds the job's own settings, unless
    ``summary`` makes the record."""
    own = job.own
    options = job_options(settings, own)
    around = (World() if world is None else world).over(own)
    record = _grasp_record(job.path, robot, (pose.over(own), around), timing, options)
    if summary is not None:
        return summary(record, job)
    return dict(record, job=own) if own else record


#: What an engine yields for each finished job: (index in the jobs, record, jobs still running).
Results = Generator[tuple[int, dict[str, Any], int], None, None]


def _dask_engine() -> Callable[..., Results]:
    """:func:`cluster.dask_results`, or an InputError saying how to install dask."""
    try:
        from .cluster import dask_results  # deferred: dask.distributed, heavy and needed by a Dask run only
    except ImportError as exc:
        raise InputError(f"a Dask scheduler needs dask.distributed ({exc}): pip install 'dask[distributed]'") from None
    return dask_results


def _in_process(jobs: list[Job], work: Callable[[Job], dict[str, Any]]) -> Results:
    for index, job in enumerate(jobs):
        yield index, work(job), int(index + 1 < len(jobs))


@dataclasses.dataclass(frozen=True)
class Engine:
    """Where a batch's jobs run.

    Attributes
    ----------
    scheduler : None, "local", str or dask Client
        None: one after another in this process; else Dask (:mod:`cluster`).
    workers : int
        Processes of each job's search (in this process), or of a LocalCluster.
    dashboard : str or None
        HOST:PORT of a LocalCluster's dashboard (None: :data:`cluster.DASHBOARD`, this machine only).
    """

    scheduler: Any = None
    workers: int = 1
    dashboard: str | None = None

    @staticmethod
    def of(scheduler: Any, workers: int | None, dashboard: str | None = None) -> Engine:
        """The engine of ``grasp_batch(scheduler=..., workers=..., dashboard=...)``: ``workers`` sizes
        a LocalCluster (default: one per CPU this process may use) and ``dashboard`` says where its
        dashboard listens; a cluster given by its address or Client has its own."""
        if isinstance(scheduler, str) and not scheduler.strip():
            raise InputError("the scheduler must be 'local' or a Dask scheduler's address (tcp://host:8786)")
        if scheduler is not None and scheduler != "local" and workers not in (None, 1):
            raise InputError("workers sizes a local cluster (scheduler 'local'); a cluster's address brings its own")
        if dashboard is not None and scheduler != "local":
            raise InputError("a dashboard address is for a local cluster (scheduler 'local'); a cluster's has its own")
        if workers:
            check_count(workers, "workers", 1, MAX_WORKERS)
        if dashboard is not None:
            check_address(dashboard, "dashboard")
        default = min(usable_cpus(), MAX_WORKERS) if scheduler == "local" else 1
        return Engine(scheduler, workers or default, dashboard)

    @staticmethod
    def prepare(scheduler: Any, settings: dict[str, Any], dashboard: str | None = None) -> tuple[Engine, GraspOptions]:
        """The engine and the checked grasp options of a run; on Dask each job's search gets one
        process (``settings["workers"]`` is set to 1)."""
        engine = Engine.of(scheduler, settings.get("workers"), dashboard)
        if scheduler is not None:
            settings["workers"] = 1
        return engine, GraspOptions(**settings)  # bad options fail before any object is read


def run_batch(
    jobs: list[Job],
    out: Path,
    header: dict[str, Any],
    work: Callable[[Job], dict[str, Any]],
    engine: Engine,
    on_record: Callable[[dict[str, Any]], None] | None = None,
    force: bool = False,
    retry_errors: bool = False,
    progress: bool = False,
    on_message: Callable[[str], None] | None = None,
) -> list[dict[str, Any]]:
    """Run the jobs not recorded in ``out`` yet and append their records (under the lock).

    ``work(job)`` makes a job's record (:func:`run_job` with the run's
    settings); the record written adds ``file`` and ``key``.  Records are written as they arrive: in job
    order in this process, in completion order on Dask.
    """
    dask_results = None if engine.scheduler is None else _dask_engine()  # a missing dask: said before the output
    keys = job_keys(jobs)
    written: list[dict[str, Any]] = []
    with OutputLock(out):
        existing = read_output(out)
        fd = open_appending(out)
        try:
            start_output(fd, out, existing, header, force)
            done = existing.done
            to_do = [(j, k) for j, k in zip(jobs, keys) if done.get(k) is None or (retry_errors and done[k] == "error")]
            todo_jobs = [job for job, _ in to_do]
            if on_message is not None and len(to_do) < len(jobs):  # a resume: say what it skips
                on_message(f"{out}: {len(jobs) - len(to_do)} of {len(jobs)} jobs already recorded, {len(to_do)} to run")
            with BatchProgress(len(to_do), progress) as bar:
                if dask_results is None or not to_do:  # nothing to do: no cluster either
                    results = _in_process(todo_jobs, work)
                else:
                    said = None if on_message is None else bar.saying(on_message)
                    results = dask_results(todo_jobs, work, engine.scheduler, engine.workers, said, engine.dashboard)
                with contextlib.closing(results):  # a Dask run's client and cluster close with it
                    for index, record, running in results:
                        job, key = to_do[index]
                        written.append(dict(record, file=str(job.path), key=key))
                        append_line(fd, out, written[-1])
                        bar.finished(record, running)
                        if on_record is not None:
                            bar.say(functools.partial(on_record, written[-1]))
        finally:
            os.close(fd)
    return written


def grasp_batch(
    objects: str | Path | Sequence[Any],
    out: str | Path,
    robot: Robot | None = None,
    translation: np.ndarray | None = None,
    rotation: np.ndarray | None = None,
    grasp_point: np.ndarray | None = None,
    timing: bool = True,
    on_record: Callable[[dict[str, Any]], None] | None = None,
    force: bool = False,
    retry_errors: bool = False,
    units: str | None = None,
    at: np.ndarray | None = None,
    scheduler: Any = None,
    progress: bool = False,
    on_message: Callable[[str], None] | None = None,
    scale: float | None = None,
    pose: Pose | None = None,
    world: World | None = None,
    dashboard: str | None = None,
    **settings: Any,
) -> list[dict[str, Any]]:
    """Grasp every job of a folder, a glob, a manifest or a list, appending JSON lines to ``out``
    (the format, the resume and the lock: the module docstring; jobs and manifests: :mod:`jobs`).

    Parameters
    ----------
    objects : str, Path or list
        A folder, a glob, a manifest (``.jsonl``, ``.csv``) or a list of job dicts (``{"mesh": ...}``).
    out, robot : str or Path, Robot, optional
        The JSONL output (jobs already recorded there are skipped); the arm.
    translation, rotation, grasp_point, at, pose : (3,) float or Pose, optional
        Pose (cm, rotation vector in rad), grasp point or ``at`` (cm) of every job that gives
        none of its own; ``pose``: all of it as one value (these keywords, units and scale over it);
        ``world``: the obstacles, support, clearance and target of every job (:class:`World`).
    timing, progress : bool
        Keep wall times in the records; show a progress bar on stderr (jobs done, failed, running, time left).
    on_record, on_message : callable, optional
        Called with each record once it is written; with lines about the run: the files a
        folder or glob skips (without ``on_message``: a warning), a resume, a Dask cluster.
    force, retry_errors : bool
        Resume an output made with other options (a new header says so); redo jobs recorded as errors.
    units, scale : {"mm", "cm", "m"}, float, optional
        Of every mesh's coordinates, and a factor they are multiplied by, before the pose (default each file's).
    scheduler, dashboard : None, "local", str or dask.distributed.Client; str, optional
        None: here; ``"local"``: a LocalCluster of ``workers`` processes (default: the CPUs usable), its dashboard
        at ``dashboard`` (default 127.0.0.1, a free port); an address, a Client: that cluster.  Same records.
    **settings
        :class:`options.GraspOptions` fields; ``workers`` sizes a LocalCluster when ``scheduler="local"``.

    Returns
    -------
    list of dict
        The records written by this run, in the order written.  (InputError: bad options
        or jobs (every bad manifest line, by number); an output that is a directory, a
        device, not a batch output, in use or made with other options; a full disk.)
    """
    pose = Pose.of(pose, translation=translation, rotation=rotation, grasp_point=grasp_point, at=at)
    pose = Pose.of(pose, units=units, scale=scale)  # checked before the options are
    engine, options = Engine.prepare(scheduler, settings, dashboard)
    header = run_options(options, robot, pose, world)
    out = check_output(out)
    jobs = collect_jobs(objects, settings, exclude=(out, lock_path(out)), on_message=on_message)
    work = functools.partial(run_job, robot=robot, pose=pose, settings=settings, timing=timing, world=world)
    return run_batch(jobs, out, header, work, engine, on_record, force, retry_errors, progress, on_message)
