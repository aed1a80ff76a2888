"""From an object to ranked grasps (the paper's whole pipeline, searched completely).

1. cutting planes through the grasp point (:mod:`planes`: the principal axes'
   and a spiral) and their object circles (:mod:`crosssections`), the
   models each suits by size (:func:`circle.suitable_models`);
2. a fast screen per (circle, model) and refined planes (:mod:`screening`);
3. every screened pair searched (:mod:`search`): each family's members are
   tried against the object with FCL, and the best penetration-free member
   of each family, with its grasp quality, is kept;
4. all grasps ranked (:func:`grasps.rank_key`: epsilon, load margin, wrap,
   contact), the first ``top`` distinct ones returned (:mod:`ranking`: the
   wrench-space hulls computed only where they can change that answer).

The answer is a function of the object, the robot and the options alone:
the pairs are searched in a fixed order, each independently (in this
process or in ``workers`` processes: only the wall time changes), and the
ranking is a total order.  ``max_solves`` or ``time_limit`` may cut the
search short: the status is then ``partial``, with the counts of what was
and was not searched.  ``infeasible`` means the whole search found nothing,
and ``reason`` names the stage that eliminated everything, with numbers.
"""

from __future__ import annotations

import math
import time
from collections import Counter
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import replace
from pathlib import Path
from typing import Any, Iterator

import numpy as np
import trimesh

from ..core.circle import model_radii
from ..core.errors import InputError
from ..core.models import GraspModel
from ..core.options import GraspOptions, check_settings, grasp_options
from ..core.robot import Robot, octarm
from ..objects.collision import ObjectModel
from ..objects.crosssections import Candidate, CutReport, candidate_circles
from ..objects.loading import GraspObject, load_object, make_object
from ..objects.mass import ObjectMass, object_mass
from ..objects.obstacles import ObstacleModel, obstacle_model
from ..objects.placement import cut_size_warning, placement_warnings
from ..objects.planes import plane_normals
from ..objects.pose import Pose
from ..objects.world import World
from ..objects.worldcheck import support_gravity_warning
from ..runtime.deadline import NEVER, Deadline
from ..runtime.pools import start_pool
from ..runtime.processes import die_with_parent
from ..runtime.progress import SearchProgress, Track
from ..runtime.serial import serialised
from .compiled import start_numba
from .grasps import Grasp, GraspResult
from .holding import Hold, evaluate_hold
from .ranking import serial_evaluations, serial_hulls, top_grasps
from .screening import refine, refine_all, screen_all, screen_failures, screened_pairs
from .search import CircleSearch, SearchSettings, SearchTarget, search_circle, wrapped_angle
from .stats import GraspStats, WorldStats
from .world_screen import Walled, drop_walled, world_reason, world_stats
from .wrenchspace import epsilon_volume

__all__ = ["Grasp", "GraspResult", "grasp", "grasp_object"]

#: Screened pairs a pool worker takes at a time at most (a failing screen is about 5 ms).
SCREEN_CHUNK = 16

# The search state of a worker process, set once by _start_worker.
_WORKER: dict[str, Any] = {}


def _start_worker(robot: Robot, obj: GraspObject, settings: SearchSettings) -> None:
    """Pool initializer: die with the parent process (even on its SIGKILL),
    and build the object's collision model once per process."""
    die_with_parent()
    _WORKER["target"] = _target(robot, obj)
    _WORKER["object"] = obj
    _WORKER["settings"] = settings


def _target(robot: Robot, obj: GraspObject) -> SearchTarget:
    """What every circle's search needs: the object's models and its world's obstacles."""
    return SearchTarget.of(robot, ObjectModel(obj.mesh), obstacle_model(obj.obstacles, obj.clearance))


def _search_in_worker(job: tuple[int, Candidate, int]) -> tuple[int, CircleSearch]:
    index, candidate, model_number = job
    return index, search_circle(_WORKER["target"], candidate, model_number, _WORKER["settings"])


def _screen_in_worker(pairs: list[tuple[Candidate, int]]) -> list[bool]:
    return list(screen_all(_WORKER["target"].robot, pairs))


def _refine_in_worker(job: tuple[Candidate, int, GraspOptions]) -> Candidate | None:
    candidate, model_number, options = job
    return refine(_WORKER["object"], _WORKER["target"].robot, candidate, model_number, options)


class _Workers:
    """The process pool of one search, shared by the screen and the circles'
    searches, started when first asked for (never for ``count <= 1``)."""

    def __init__(
        self,
        count: int,
        robot: Robot,
        obj: GraspObject,
        settings: SearchSettings,
        deadline: Deadline = NEVER,
    ) -> None:
        self.count, self._initargs, self._deadline = count, (robot, obj, settings), deadline
        self._pool: ProcessPoolExecutor | None = None
        self._target: SearchTarget | None = None
        self.hold_cpu_ms = 0.0  # CPU time of the ranking's evaluations of holds (:meth:`evaluate`), ms

    def target(self) -> SearchTarget:
        """The search's target in this process (:func:`_target`), built once: the serial search
        and the ranking's refinements share its object model (its BVH and trees)."""
        if self._target is None:
            self._target = _target(*self._initargs[:2])
        return self._target

    def pool(self) -> ProcessPoolExecutor | None:
        if self.count > 1 and self._pool is None:
            start_numba()  # here, once: the forked workers inherit it (compiled)
            self._pool = start_pool(self.count, _start_worker, self._initargs)
        return self._pool

    def screen(self, pairs: list[tuple[Candidate, int]]) -> Iterator[bool]:
        """:func:`screening.screen_all` in the pool: chunks of the pairs
        submitted at once, their verdicts yielded in order, ending early
        (fewer verdicts than pairs) once the time limit has passed; the
        chunks not yet started are cancelled when it ends early."""
        if self.count <= 1 or len(pairs) < 2 * self.count or self._deadline.expired():
            yield from screen_all(self._initargs[0], pairs)
            return
        pool = self.pool()
        assert pool is not None
        # 8 chunks a worker (balance, little overhead), of at most SCREEN_CHUNK pairs: a chunk still
        # running at the time limit is waited for when the pool closes.
        size = max(1, min(SCREEN_CHUNK, math.ceil(len(pairs) / (8 * self.count))))
        futures = [pool.submit(_screen_in_worker, pairs[k : k + size]) for k in range(0, len(pairs), size)]
        for verdicts in self._in_order(futures):
            yield from verdicts

    def _in_order(self, futures: list[Future]) -> Iterator[Any]:
        """The futures' results in order, ending early (fewer results) once
        the time limit has passed, the time limit holding while one runs;
        those not yet started are cancelled when it ends."""
        try:
            for future in futures:
                while not future.done():
                    if self._deadline.expired():
                        return
                    wait([future], timeout=0.02)
                yield future.result()
        finally:
            for future in futures:
                future.cancel()

    def refine(self, jobs: list[tuple[Candidate, int, GraspOptions]]) -> Iterator[Candidate | None]:
        """:func:`screening.refine` of each (candidate, model number, options), in the pool when
        there is one: their results in job order as they come, those before the time limit."""
        if self.count <= 1 or len(jobs) < 2:
            return refine_all(self._initargs[1], self._initargs[0], jobs, self._deadline)
        pool = self.pool()
        assert pool is not None
        return self._in_order([pool.submit(_refine_in_worker, job) for job in jobs])

    def hulls(self, wrench_sets: list[np.ndarray]) -> list[tuple[float, float]]:
        """:func:`ranking.serial_hulls`, in the pool when there is one."""
        pool = self._pool
        if pool is None or len(wrench_sets) < 2:
            return serial_hulls(wrench_sets)
        return list(pool.map(epsilon_volume, wrench_sets))

    def evaluate(self, holds: list[Hold]) -> list[Hold]:
        """:func:`ranking.serial_evaluations`, in the pool when there is one (its CPU time
        here counted in :attr:`hold_cpu_ms`)."""
        started = time.process_time()
        pool = self._pool
        if pool is None or len(holds) < 2:
            evaluated = serial_evaluations(holds)
        else:  # the workers' CPU time is not counted: the share is measured with one worker
            evaluated = list(pool.map(evaluate_hold, holds))
        self.hold_cpu_ms += (time.process_time() - started) * 1e3
        return evaluated

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)


def _search_all(
    jobs: list[tuple[int, Candidate, int]],
    settings: SearchSettings,
    workers: _Workers,
    deadline: Deadline,
    bar: SearchProgress,
) -> tuple[list[CircleSearch], bool]:
    """Search the pairs (in job order; in the pool when ``workers.count > 1``);
    stop starting jobs once ``deadline.expired()``; each search done counted on ``bar``.
    Returns the searches done, in job order, and whether the time limit stopped it."""
    done: dict[int, CircleSearch] = {}
    pool = workers.pool() if len(jobs) > 1 else None
    if pool is None:
        target = workers.target()
        for index, candidate, model_number in bar.track(jobs, "searching circles", len(jobs)):
            if deadline.expired():
                return [done[i] for i in sorted(done)], True
            done[index] = search_circle(target, candidate, model_number, settings)
        return [done[i] for i in sorted(done)], False
    if deadline.expired():
        return [], True
    stopped = False
    bar.stage("searching circles", len(jobs))
    pending = {pool.submit(_search_in_worker, job) for job in jobs}
    while pending:
        finished, pending = wait(pending, timeout=0.1, return_when=FIRST_COMPLETED)
        for future in finished:
            index, found = future.result()
            done[index] = found
        bar.advance(len(finished))
        if deadline.expired() and pending:
            stopped = True
            for future in pending:
                future.cancel()
            break
    # Only a prefix of the job order counts, so that a partial answer is one
    # a serial search could have given too.
    prefix = 0
    while prefix in done:
        prefix += 1
    return [done[i] for i in range(prefix)], stopped or prefix < len(jobs)


def _job_order(pairs: list[tuple[Candidate, int]], robot: Robot) -> list[tuple[Candidate, int]]:
    """The search order (it matters only when the search is cut short): the
    best-fitting circles first, then the most wrap, then plane and model."""
    return sorted(
        pairs,
        key=lambda cm: (
            -round(cm[0].fit, 9),
            -round(wrapped_angle(robot, GraspModel(cm[1], robot.n_sections), cm[0].circle.radius), 9),
            cm[0].plane,
            cm[1],
        ),
    )


def _reason(
    robot: Robot,
    report: CutReport,
    options: GraspOptions,
    candidates: list[Candidate],
    screened: int,
    searches: list[CircleSearch],
    world: tuple[ObstacleModel | None, Walled] = (None, Walled()),
) -> str:
    """Why the whole search found nothing: the stage that eliminated
    everything, in words with numbers (the obstacles first, :func:`world_screen.world_reason`)."""
    said = world_reason(world[0], robot, screened, world[1], searches)
    if said is not None:
        return said
    cut = report.planes - report.empty
    if cut == 0:
        return f"none of the {report.planes} planes through the grasp point cuts the object"
    if report.out_of_reach == cut:
        near, far = report.distance_range or (math.nan, math.nan)
        return (
            f"every cut's circle is out of reach: their centres lie {near:.1f}-{far:.1f} cm "
            f"from the arm's base, which reaches {robot.reach:.1f} cm"
        )
    if not report.suitable:
        grow = robot.width / 2 - robot.delta
        lo, hi = report.radius_range or (math.nan, math.nan)
        ranges = model_radii(robot, options.wrap, options.wrap_rule)
        wraps = "; ".join(f"Model {k} {lo:.1f}-{hi:.1f} cm" for k, (lo, hi) in ranges.items()) or "no circle at all"
        return (
            f"every cut's bounding circle is {lo:.1f}-{hi:.1f} cm ({lo + grow:.1f}-{hi + grow:.1f} cm grown by "
            f"w/2 - delta = {grow:.1f} cm); with wrap a = {options.wrap:g} the arm wraps circles of {wraps}"
        )
    pairs = sum(report.suitable.values())
    if screened == 0:
        why = screen_failures(robot, [(c, m) for c in candidates for m in c.models])
        return f"no configuration of the arm reaches any of the {pairs} suitable (circle, model) pairs: " + "; ".join(
            why
        )
    tried = sum(s.tried for s in searches)
    if tried == 0:
        return f"the solver found no configuration on the {len(searches)} screened circles"
    touchless = sum(s.touchless for s in searches)
    if touchless:  # no grasp at all, so every free member is in a touchless family
        circles = sum(1 for s in searches if s.touchless)
        return (
            f"the {sum(s.free for s in searches)} penetration-free configurations found ({touchless} families on "
            f"{circles} circle(s)) touch nothing: no part of the arm comes within delta = {robot.delta:g} cm of the "
            "object (their arcs miss the points that make the cuts' circles)"
        )
    sections = Counter[int]()
    for s in searches:
        sections.update(s.penetrating)
    worst = sorted(i for i, _ in sorted(sections.items(), key=lambda item: (-item[1], item[0]))[:2])
    which = f"sections {worst[0]} and {worst[1]}" if len(worst) == 2 else f"section {worst[0]}" if worst else "the arm"
    return (
        f"{tried} configurations on {len(searches)} circle(s) all penetrate the object deeper than "
        f"delta = {robot.delta:g} cm, most often with {which}"
    )


def _verdict(best: list[Grasp], found: int, mass: ObjectMass, safety: float) -> tuple[str, str | None]:
    """The status of a whole search and, when no grasp holds, why (:func:`_hold_reason`;
    without grasps the caller says why): ``ok`` when the best grasp holds."""
    if best and best[0].holds:
        return "ok", None
    return "infeasible", (_hold_reason(best[0], found, mass, safety) if best else None)


def _hold_reason(best: Grasp, found: int, mass: ObjectMass, safety: float) -> str:
    """Why none of the ``found`` penetration-free wraps holds the object: their count, the best
    safety factor (of ``best``, the first of the ranking) and the limit that binds there."""
    factor = best.safety_factor or 0.0
    weight = f"the object's weight, {mass.weight_N:.4g} N ({mass.mass_kg:.4g} kg),"
    count = f"none of the {found} penetration-free wrap{'s' if found != 1 else ''}"
    if best.hold is None or not best.hold.feasible:
        return f"{count} can hold {weight} along gravity at any squeeze: their friction cones cannot balance it"
    binding = best.hold.binding
    limit = "" if binding is None else f", limited by {binding.words()}"
    return (
        f"{count} holds {weight} with safety factor {safety:g}: the best holds {factor:.3g} times it "
        f"(payload {best.hold.payload_N:.4g} N){limit}"
    )


def _stats(
    pairs: int, screened: int, refined: int, searches: list[CircleSearch], uncertified: int,
    hold_ms: float = 0.0, world: WorldStats | None = None,
) -> GraspStats:  # fmt: skip
    """The counts of every stage, for the result's ``stats``; ``uncertified``:
    the object circles (cuts' and refined) not proved minimal; ``hold_cpu_ms``: the searches'
    holding bounds' CPU time and ``hold_ms``, the rest of the holding analysis's; ``member_sources``: per model
    (a string key, as JSON has them), the circles searched per source of their members
    (:attr:`search.CircleSearch.source`); ``world``: the obstacles' counts."""
    sources: dict[str, Counter] = {}
    for s in searches:
        sources.setdefault(str(s.model), Counter())[s.source] += 1
    return GraspStats(
        pairs=pairs,
        screened=screened,
        refined=refined,
        searched=len(searches),
        not_searched=screened - len(searches),
        families=sum(s.families for s in searches),
        configurations_tried=sum(s.tried for s in searches),
        discarded_by_bounds=sum(s.discarded for s in searches),
        fcl_checks=sum(s.checked for s in searches),
        certified=sum(s.certified for s in searches),
        free_members=sum(s.free for s in searches),
        touchless_dropped=sum(s.touchless for s in searches),
        grasps_found=sum(len(s.grasps) for s in searches),
        uncertified_circles=uncertified,
        member_sources={m: dict(sorted(c.items())) for m, c in sorted(sources.items())},
        polished=sum(s.polished for s in searches),
        hold_cpu_ms=round(sum(s.hold_cpu_ms for s in searches) + hold_ms, 1),
        world=world,
    )


def _uncertified(report: CutReport, pairs: list[tuple[Candidate, int]], refined: int) -> tuple[int, list[str]]:
    """Object circles whose minimality could not be proved: the cuts' (all of
    them, counted by the scan) and the refined ones (the last ``refined``
    pairs), with the warning that says so (none when there are none)."""
    count = report.uncertified + sum(not c.certified for c, _ in pairs[len(pairs) - refined :] if refined)
    if not count:
        return 0, []
    return count, [
        f"{count} object circle(s) could not be proved minimal (logged with their numbers); each still encloses "
        "its cut and was used as it is"
    ]


def _ranked(
    found: list[Grasp], top: int, obj: GraspObject, workers: _Workers
) -> tuple[list[Grasp], list[Grasp], float]:
    """The first ``top`` grasps of the ranking (:func:`ranking.top_grasps`) with their holds
    complete (their squeezes refined over their whole contact, their cones' epsilon), the
    best grasp (for the status and the reason, also when ``top`` is 0), and the CPU time of
    the holds' evaluations and completions, ms."""
    grasps = top_grasps(found, top, workers.hulls, workers.evaluate)
    best = grasps[:1] or top_grasps(found, 1, workers.hulls, workers.evaluate)
    started = time.process_time()
    if grasps:
        model = workers.target().object_model  # measures the refinements' new samples
        for g in grasps:
            g.hold = g.hold.refined(model).completed() if g.hold is not None else None
    return grasps, best, workers.hold_cpu_ms + (time.process_time() - started) * 1e3


def _weighed(obj: GraspObject, robot: Robot | None, options: GraspOptions) -> tuple[Robot, GraspObject, ObjectMass]:
    """The robot (the OctArm by default), the object with the placement's and the mass's
    warnings it lacks, and its mass (:func:`mass.object_mass`: the options' over the file's);
    an InputError for a robot that is not a :class:`Robot` (a path: ``load_robot`` reads it)."""
    if robot is not None and not isinstance(robot, Robot):
        kind = type(robot).__name__
        raise InputError(f"robot must be a Robot (octgrasp_nlp.load_robot(path) reads a robot file), not {kind}")
    robot = octarm() if robot is None else robot
    notes = [w for w in placement_warnings(obj, robot, options.wrap, options.wrap_rule) if w not in obj.warnings]
    tilted = support_gravity_warning(obj, options.gravity)
    notes += [] if tilted is None or tilted in obj.warnings else [tilted]
    mass, mass_notes = object_mass(obj.mesh, obj.name, options.mass, options.density, obj.mass_kg, obj.density_kg_m3)
    notes += [w for w in mass_notes if w not in obj.warnings and w not in notes]
    return robot, replace(obj, warnings=obj.warnings + notes), mass


def _cut(
    obj: GraspObject, robot: Robot, options: GraspOptions, deadline: Deadline, track: Track
) -> tuple[GraspObject, list[Candidate], CutReport]:
    """The object's cuts (:func:`crosssections.candidate_circles`, counted by ``track``): the
    object, with the cuts' size warning when there is one, its candidate circles and the report."""
    candidates, report = candidate_circles(obj, robot, options.planes, options.wrap, options.wrap_rule, deadline, track)
    cuts = report.planes - report.empty
    late = cut_size_warning(obj, robot, report.radius_range, cuts, options.wrap, options.wrap_rule, tuple(obj.warnings))
    return (obj if late is None else replace(obj, warnings=obj.warnings + [late])), candidates, report


@serialised
def grasp_object(
    obj: GraspObject,
    robot: Robot | None = None,
    progress: bool = False,
    options: GraspOptions | None = None,
    **settings: Any,
) -> GraspResult:
    """Ranked, verified, penetration-free grasps of an object.

    Parameters
    ----------
    obj : GraspObject
    robot : Robot, optional
        The OctArm by default.
    progress : bool
        Show a progress bar (tqdm, on stderr): the stage (cutting the planes, screening and
        refining the circles, searching them), its items done of all and the time it has left.
    options : GraspOptions, optional
        The search settings as one value; or give them as keywords:
    **settings
        The fields of :class:`options.GraspOptions` (planes, wrap, wrap_rule, method, objective, top,
        max_solves, workers, starts, seed, refine, friction, gravity, time_limit, mass, density,
        safety). Giving both is an InputError.

    Returns
    -------
    GraspResult
    """
    options = grasp_options(options, settings)
    started = time.perf_counter()
    deadline = Deadline.after(options.time_limit)
    robot, obj, mass = _weighed(obj, robot, options)  # the caller's object is left as it was
    bar, workers = SearchProgress(obj.name, progress), None
    try:
        obj, candidates, report = _cut(obj, robot, options, deadline, bar.track)
        search = SearchSettings(
            options.method, options.objective, options.starts, options.seed, options.friction, options.gravity,
            weight_N=mass.weight_N, safety=options.safety)  # fmt: skip
        workers = _Workers(options.workers, robot, obj, search, deadline)  # the object with every warning
        pairs, total, refined, stopped = screened_pairs(
            obj, robot, candidates, options, bar.track, deadline, workers.screen, workers.refine
        )
        stopped = stopped or deadline.expired()
        searchable, walled = drop_walled(pairs, robot, world := obstacle_model(obj.obstacles, obj.clearance))
        queue = [] if stopped else _job_order(searchable, robot)  # stopped: nothing more is searched
        limit = len(queue) if options.max_solves is None else options.max_solves
        jobs = [(i, c, m) for i, (c, m) in enumerate(queue[:limit])]
        searches, cut_short = _search_all(jobs, search, workers, deadline, bar) if jobs else ([], stopped)
        found = [g for s in searches for g in s.grasps]
        grasps, best, hold_ms = _ranked(found, options.top, obj, workers)
    finally:
        bar.close()
        if workers is not None:
            workers.close()
    partial = stopped or cut_short or len(searches) < len(queue)
    counts = (total, len(pairs), len(searches), len(queue))  # how far a partial search went
    why = _partial_reason(options, obj, report, counts, deadline.expired()) if partial else None
    status, reason = ("partial", why) if partial else _verdict(best, len(found), mass, options.safety)
    if not partial and not found:
        reason = _reason(robot, report, options, candidates, len(pairs), searches, (world, walled))
    uncertified, notes = _uncertified(report, pairs, refined)
    stats = _stats(total, len(pairs), refined, searches, uncertified, hold_ms, world_stats(world, walled, searches))
    obj = replace(obj, warnings=obj.warnings + notes)
    return GraspResult(status, obj, robot, grasps, report, stats, time.perf_counter() - started, reason, mass=mass,
        safety=options.safety, friction=options.friction, gravity=options.gravity)  # fmt: skip


def _partial_reason(
    options: GraspOptions, obj: GraspObject, report: CutReport, counts: tuple[int, int, int, int], timed_out: bool
) -> str:
    """Why a search is partial, and how far it went: the time limit (the planes cut of those
    planned, the (circle, model) pairs they made, those through the screen, those searched:
    ``counts`` has the last three and the pairs queued) or ``max_solves``."""
    pairs, passed, searched, queued = counts
    if timed_out:
        planned = len(plane_normals(obj.mesh, obj.point, obj.rotation, options.planes))  # the cut may have stopped
        return (
            f"the time limit of {options.time_limit:g} s ran out: {report.planes} of {planned} plane(s) cut into "
            f"{pairs} (circle, model) pair(s), {passed} through the screen, {searched} searched"
        )
    return f"max_solves = {options.max_solves}: {searched} of the {queued} screened pair(s) searched"


#: :func:`grasp`'s own keywords (the object's placement, the arm, how it runs), besides the settings.
PLACEMENT_KEYWORDS = ("robot", "grasp_point", "units", "at", "scale", "pose (Pose: units, scale, translation, "
                      "rotation, at, grasp_point)", "world (World: obstacles, support, clearance, target)",
                      "options", "progress")  # fmt: skip


@serialised
def grasp(
    target: Any,
    robot: Robot | None = None,
    grasp_point: Any = None,
    units: str | None = None,
    at: Any = None,
    scale: float | None = None,
    pose: Pose | None = None,
    world: World | None = None,
    **settings: Any,
) -> GraspResult:
    """Grasps of a mesh: a path (mesh file or TOML ``[object]``), a
    ``trimesh.Trimesh`` in the base frame, or a :class:`objects.GraspObject`.

    ``units`` (``"mm"``, ``"cm"``, ``"m"``; default the file's, else cm) and ``scale`` (a
    factor; default the file's, else 1) turn a path's or a mesh's coordinates into cm before
    ``at`` (cm) puts its grasp point there (:func:`objects.load_object`); a GraspObject is
    taken as it is.  ``pose`` gives the whole placement as one value (:class:`objects.Pose`;
    the keywords go over it); ``world`` what surrounds the object (:class:`objects.World`:
    obstacles, a support, the clearance, a scene file's target).
    ``settings`` go to :func:`grasp_object`: ``options=GraspOptions(...)``, or its fields as
    keywords (planes, wrap, method, objective, top, workers, time_limit ...); a bad one is an
    InputError (checked before the mesh is read).  To turn or move the object:
    ``pose=Pose(rotation=(rx, ry, rz), at=(x, y, z))`` (rad, cm; :class:`objects.Pose`).
    """
    # the placement keywords, besides the settings: named in the error of a bad keyword
    check_settings({k: v for k, v in settings.items() if k not in ("options", "progress")}, PLACEMENT_KEYWORDS)
    if isinstance(target, GraspObject):
        placed = {"pose": pose, "grasp_point": grasp_point, "units": units, "at": at, "scale": scale, "world": world}
        given = [k for k, v in placed.items() if v is not None]
        if given:  # a GraspObject is posed already: these would be ignored
            raise InputError(
                f"{', '.join(given)} given with a GraspObject, which is posed already: give "
                f"{'it' if len(given) == 1 else 'them'} to load_object or make_object, or give grasp() the "
                "path or the mesh"
            )
        obj = target
    elif isinstance(target, (trimesh.Trimesh, str, Path)):
        place = Pose.of(pose, grasp_point=grasp_point, at=at, units=units, scale=scale)
        load = make_object if isinstance(target, trimesh.Trimesh) else load_object
        obj = load(target, pose=place, world=world)
    elif isinstance(target, trimesh.Scene):
        raise TypeError(
            "grasp() takes a path, a trimesh.Trimesh or a GraspObject, not a trimesh.Scene: export it "
            "(scene.export('scene.glb')) and give the path, with world=World(target=NAME) for one of its geometries"
        )
    else:
        raise TypeError(f"grasp() takes a path, a trimesh.Trimesh or a GraspObject, not {type(target).__name__}")
    return grasp_object(obj, robot=robot, **settings)
