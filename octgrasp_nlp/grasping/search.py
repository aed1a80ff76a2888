"""The search of one object circle for penetration-free grasps.

For a (circle, model) pair the solver gives the configurations (the
members; :attr:`CircleSearch.source` says which produced them): for Model 1
of a 3-section arm, with the methods ``exact`` and ``nlp``, the exact
closed-form solutions of a (k1, s1) grid over the circle
(:func:`s1grid.s1_families`; the (k1, phi1) family map where the grid finds
none), which are the NLP's seeds and exact already; with ``sweep`` the
paper's Algorithm 1; otherwise :func:`solver.solve`'s solutions with the
method (nlp where it does not handle the model) and the objective.  Every
member of every method wraps the most the on-circle sections can (each at
its longest, capped at one turn), so ``max-wrap`` has nothing to choose
between and chooses as ``feasible`` does.  In each
family the members are tried against the object, the safest first: the k-d
bounds of :class:`collision.ObjectModel` discard those that surely sink
deeper than delta, the rest are checked exactly (libigl's distances and FCL's
capsules, stopping at the first sample or capsule that proves a penetration, and
measuring only what the distance floors
of :meth:`collision.ObjectModel.distance_floor` leave open), until one is free; so a family is
rejected only when none of its members is.  The surface points nearest to where the family's
rejected members sank prove most later members sinking by the distance's Lipschitz bound
(:mod:`certificates`): those are rejected where the exact check would reject them, in the same
section, without the exact check.  A few more, in most estimated
contact, are then tried, and the free member with the most contact is the
family's grasp (under the NLP's min-s1 objective, polished once by IPOPT and
kept when still free and in more contact); its contact set gives its grasp
quality (:mod:`quality`).  A family whose free members all touch nothing (no
backbone sample's tube within delta of the object: the arc on the circle
misses the points that make the cut's circle, as on a tray's rim) gives no
grasp: a wrap that touches nothing holds nothing; it is counted.  Everything here is a pure function of its
inputs: the same circle gives the same answer in any process.
"""

from __future__ import annotations

import math
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..core.kinematics import Frames, backbone_points, frames_from_config
from ..core.models import (
    COSPHERICAL,
    GENERAL,
    GraspModel,
    check_configuration,
    on_circle_lengths,
    structure,
    supported_methods,
)
from ..core.options import STARTS_WITHOUT_SEEDS
from ..core.problem import Problem
from ..core.representation import fit_to_bounds
from ..core.robot import Robot
from ..exact.familymap import family_map
from ..exact.k1s1_grid import s1_families
from ..exact.resolutions import SEARCH_RESOLUTION, SEARCH_S1_GRID
from ..objects.collision import (
    SAMPLES_PER_SECTION,
    ContactReport,
    ObjectModel,
    check_contact,
    completed,
    section_order,
    shrunk_radii,
)
from ..objects.crosssections import Candidate
from ..objects.mass import mass_centre
from ..objects.obstacles import ObstacleModel
from ..optim.nlp import cached_nlp
from ..solving.solver import solve
from .certificates import Witnesses
from .grasps import Grasp
from .holding import hold_bound
from .quality import quality_parts
from .screen_kernel import member_figures, reopened_margins
from .wrenches import characteristic_length

#: Bound samples per section for the k-d screen of many members (a subset of
#: the exact check's samples, so that a bound below the shrunk radius proves
#: the exact check would fail).
SCREEN_SAMPLES = 8

#: Whether a run of members the witnesses prove sinking in the section the exact check tests
#: first is rejected at once (:func:`_free_members`); else each through :meth:`Witnesses.sunk`,
#: with the same answer and counts (tests/test_certificates.py).
BULK_CERTIFY = True

#: Members whose exact-check backbones are computed together, in the order
#: they are tried: the first batch of a family (a family has hundreds; one with
#: a free member finds it in a few tries), each next one twice the last, to
#: the most (a family with none has every member tried, mostly certified).
BACKBONE_BATCH = 16
BACKBONE_BATCH_MAX = 128

#: The exact check's batch where runs are certified (:data:`BULK_CERTIFY`): its members are
#: the few a family's runs stop at, the runs' own backbones one section each.
CHECK_BATCH = 8


@dataclass(frozen=True)
class SearchTarget:
    """What every circle's search needs of the object, built once per process.

    Attributes
    ----------
    robot : Robot
    object_model : ObjectModel
    centre : (3,) float
        The object's centre of mass (or its surface centroid), cm: the wrench
        space's reference point.
    length : float
        Characteristic length of the torques, cm (GraspIt's: the largest
        distance from ``centre`` to a vertex).
    obstacles : ObstacleModel or None
        The world's obstacles the whole tube keeps clear of (:mod:`objects.obstacles`).
    """

    robot: Robot
    object_model: ObjectModel
    centre: np.ndarray
    length: float
    obstacles: ObstacleModel | None = None

    @staticmethod
    def of(robot: Robot, object_model: ObjectModel, obstacles: ObstacleModel | None = None) -> SearchTarget:
        mesh = object_model.mesh
        centre = mass_centre(mesh)
        extent = float(np.max(np.linalg.norm(mesh.vertices - centre, axis=1)))
        # a mesh shrunk to one point has no lever arms: any length scales its zero torques
        length = characteristic_length(mesh.vertices, centre) if extent > 0 else 1.0
        return SearchTarget(robot, object_model, centre, length, obstacles)


@dataclass(frozen=True)
class SearchSettings:
    """How each circle is searched.

    Attributes
    ----------
    method, objective : str
        Where the members come from (the module docstring) and, with nlp,
        the objective the NLP solves and polishes Model-1 grasps under
        (min-s1; see :func:`search_circle`).
    starts, seed : int
        The NLP's Sobol starts per circle besides its closed-form seeds, and
        their seed; a model without closed-form seeds (:data:`models.GENERAL`:
        Model 3) gets at least :data:`options.STARTS_WITHOUT_SEEDS`, its
        only starts.
    friction : float
        Coulomb friction coefficient mu of the contacts.
    gravity : (3,) float
        Direction of the load (the object's weight) for the load margin.
    free_per_family : int
        Free members in most contact sought per family once one is found.
    tighten : int
        Members in most estimated contact tried per family once one is free.
    weight_N : float
        The object's weight, N (0: weightless), and ``safety`` the safety factor a grasp
        must reach to hold it (:mod:`holding`).
    """

    method: str = "nlp"
    objective: str = "max-wrap"
    starts: int = 4
    seed: int = 0
    friction: float = 0.5
    gravity: tuple[float, float, float] = (0.0, 0.0, -1.0)
    free_per_family: int = 2
    tighten: int = 6
    weight_N: float = 0.0
    safety: float = 2.0


@dataclass
class CircleSearch:
    """What the search of one (circle, model) pair found.

    Attributes
    ----------
    plane, model : int
    source : str
        What produced the members: ``exact-grid`` (the (k1, s1) grid),
        ``exact-map`` (the (k1, phi1) family map), or the method
        :func:`solver.solve` ran (``nlp``, ``exact``, ``sweep``).
    families : int
        Families of configurations on the circle.
    tried : int
        Configurations tried against the object.
    discarded : int
        Of those, surely penetrating by the k-d bounds (no exact check).
    checked : int
        Exact checks made (:func:`collision.check_contact`: the stats' ``fcl_checks``).
    certified : int
        Members a family's witnesses proved sinking (:class:`certificates.Witnesses`) where the exact
        check would have found it: not counted in ``checked`` (their sum is the checks
        without certificates), though the sections the exact check would test before the
        proved one are checked exactly.
    free : int
        Penetration-free configurations found.
    touchless : int
        Families with free members, none of which touches the object (no grasp).
    penetrating : Counter
        Section (1-based) -> configurations that sank deeper than delta there.
    polished : int
        Grasps whose member IPOPT's polish replaced (nlp, min-s1).
    blocked : Counter
        Obstacle name -> configurations whose tube an obstacle blocked (checked before the object).
    grasps : list of Grasp
        The best grasp of each family with a free member.
    hold_cpu_ms : float
        CPU time of the grasps' holding bounds (:func:`holding.hold_bound`), ms.
    """

    plane: int
    model: int
    source: str = ""
    families: int = 0
    tried: int = 0
    discarded: int = 0
    checked: int = 0
    certified: int = 0
    free: int = 0
    touchless: int = 0
    penetrating: Counter = field(default_factory=Counter)
    polished: int = 0
    grasps: list[Grasp] = field(default_factory=list)
    blocked: Counter = field(default_factory=Counter)
    hold_cpu_ms: float = 0.0


def wrapped_angle(robot: Robot, model: GraspModel, radius: float, config: np.ndarray | None = None) -> float:
    """On-circle arc length over the radius (capped at one turn), rad: of a
    configuration, or the most the model's sections can give."""
    on = list(model.on_circle)
    length = sum(config[i, 1] for i in on) if config is not None else sum(on_circle_lengths(robot, model, radius))
    return min(length, 2 * math.pi * radius) / radius


def _members(problem: Problem, settings: SearchSettings) -> tuple[list[tuple[np.ndarray, int]], int, str]:
    """The configurations to try, with their families, the family count and
    their source (:attr:`CircleSearch.source`)."""
    robot, model = problem.robot, problem.model
    method = settings.method if settings.method in supported_methods(robot, model) else "nlp"
    kind = structure(robot, model)
    if kind == COSPHERICAL and method != "sweep":
        # The closed-form (k1, s1) grid first (7 ms; on 954 Model-1 circles of five objects it missed
        # one circle the (k1, phi1) map finds, the map 14 it finds); the map where it finds nothing.
        # IPOPT would return these exact members unchanged under feasible, and max-wrap can only
        # move them along the family by its tie-break (polishing under it cost 1-2 s on 32 planes
        # of the example objects and lowered the disc's best epsilon from 0.0518 to 0.0513).
        source = "exact-grid"
        configs, labels = s1_families(robot, problem.circle, SEARCH_S1_GRID)
        if len(configs) == 0:
            source = "exact-map"
            fmap = family_map(robot, problem.circle, resolution=SEARCH_RESOLUTION)
            configs, labels = fmap.nodes.configs, fmap.labels
        families = int(labels.max()) + 1 if len(labels) else 0
        return list(zip(configs, labels.tolist())), families, source
    # Without closed-form seeds the Sobol starts are the NLP's only starts: keep the solver's floor.
    starts = max(settings.starts, STARTS_WITHOUT_SEEDS) if kind == GENERAL else settings.starts
    objective = settings.objective if method == "nlp" else "feasible"  # exact and sweep do not optimise
    result = solve(problem, method=method, objective=objective, starts=starts, seed=settings.seed)
    return [(s.config, s.family) for s in result.solutions], result.families, method


@dataclass(frozen=True)
class _Screen:
    """The k-d screen of a family's members (K of them).

    Attributes
    ----------
    sinks : (K, n) bool
        Sections that surely sink deeper than delta (a surface sample nearer
        than the shrunk tube's radius).
    safest : (S,) int
        The members not surely sinking, most estimated margin first: the
        order that finds a free member soonest.
    tightest : (S,) int
        The same members, most estimated contact first: the order that finds
        the free members that touch the object most.
    frames : Frames
        The members' frames (:func:`kinematics.frames_from_config`), for their exact-check backbones.
    """

    sinks: np.ndarray
    safest: np.ndarray
    tightest: np.ndarray
    frames: Frames


def _screen(target: SearchTarget, configs: np.ndarray) -> _Screen:
    """The k-d screen of configurations ((K, n, 3)) (see :class:`_Screen`).

    Its figures are the k-d upper bounds of the screened samples (:meth:`collision.ObjectModel.
    distance_bounds`): sections whose bound sinks below the shrunk radius, each member's least
    bound less its radius (its margin) and the bounds within delta of the arm's radius (its
    contact).  A sample whose distance floor (:meth:`collision.ObjectModel.distance_floor`, a
    lookup) clears the radius plus delta can neither sink nor touch, and its bound (no less than
    its floor) can be a member's least only if its floor less the radius is below the least of
    the member's other bounds: its k-d query is made only then (most of a member's samples are
    that far from the object; the figures are those of every sample's query)."""
    robot = target.robot
    radius = robot.width / 2
    limit = radius + robot.delta  # a sample farther than this (its floor) neither sinks nor touches
    frames = frames_from_config(configs)
    points = backbone_points(configs, SCREEN_SAMPLES, frames)  # (K, n, m, 3)
    shrunk = shrunk_radii(configs, robot.width, robot.delta)  # the exact check's tube radii, (K, n)
    floor = target.object_model.distance_floor(points)  # (K, n, m): lower bounds on the distances
    flat = points.reshape(-1, 3)
    near = floor.reshape(-1) <= limit
    near_bounds = target.object_model.distance_bounds(flat[near])  # upper bounds on the near ones' distances
    margin, far_least, sinks, contact = member_figures(floor, shrunk, near_bounds, limit, radius, robot.delta)
    open_margin = np.flatnonzero(far_least < margin)  # a far sample's bound may be the least
    if len(open_margin):
        far = ~near.reshape(floor.shape)[open_margin]
        far_bounds = target.object_model.distance_bounds(points[open_margin][far])
        margin[open_margin] = reopened_margins(floor, shrunk, near_bounds, far_bounds, open_margin, limit)
    keep = ~np.any(sinks, axis=1)
    index = np.arange(len(configs))
    safest = np.lexsort((index, -margin))
    tightest = np.lexsort((index, -margin, -contact))
    return _Screen(sinks, safest[keep[safest]], tightest[keep[tightest]], frames)


@dataclass(frozen=True)
class _Free:
    """A penetration-free configuration, its contact report (partial: see
    :func:`collision.check_contact`) and its backbone samples ((n, m, 3), cm)."""

    config: np.ndarray
    contact: ContactReport
    backbone: np.ndarray

    def completed(self, target: SearchTarget, model: GraspModel) -> _Free:
        """The same, its report with every sample measured (:func:`collision.completed`)."""
        robot = target.robot
        report = completed(
            target.object_model, self.contact, self.backbone, self.config, robot.width, robot.delta,
            model.first_on_circle,
        )  # fmt: skip
        return _Free(self.config, report, self.backbone)

    @property
    def proxy(self) -> tuple:
        """Which free member of a family to keep, before its quality is
        known: most contact length, then most contact points, then the
        configuration (a total order)."""
        c = self.contact
        return (-round(c.contact_length, 9), -len(c.contact_points), tuple(np.round(self.config, 9).ravel()))


def _free(
    target: SearchTarget,
    model: GraspModel,
    config: np.ndarray,
    backbone: np.ndarray | None = None,
    floor: np.ndarray | None = None,
    witnesses: Witnesses | None = None,
    member: int | None = None,
) -> tuple[_Free | None, int | None, str | None]:
    """The configuration with its contact report if it is free (else None),
    the section (0-based) found sinking deeper than delta (None if free of the object or
    blocked), and the obstacle whose clearance its tube breaks, checked first (None if none);
    ``backbone`` and ``floor`` as in :func:`collision.check_contact` (with a floor the
    report is partial); with ``witnesses`` (a family's, watching the ``member``, and a
    ``floor``) a member they prove sinking is rejected where the exact check would reject it
    (:meth:`certificates.Witnesses.sunk`), and a rejected member gives them witnesses."""
    robot = target.robot
    backbone = backbone_points(config, SAMPLES_PER_SECTION) if backbone is None else backbone
    if target.obstacles is not None:  # first: a blocked tube is found in a query or two, the object takes dozens
        hit = target.obstacles.blocker(backbone, np.asarray(config, dtype=float), robot.width)
        if hit is not None:
            return None, None, target.obstacles.names[hit[0]]
    if witnesses is not None:
        sunk = witnesses.sunk(member, target.object_model, backbone, floor, model.first_on_circle)
        if sunk is not None:
            return None, sunk, None
    contact = check_contact(
        target.object_model,
        config,
        robot.width,
        robot.delta,
        model.first_on_circle,
        complete=False,
        backbone=backbone,
        floor=floor,
    )
    if witnesses is not None and not contact.accepted:
        witnesses.add(member, target.object_model, backbone, contact.sunk)
    free = _Free(np.asarray(config, dtype=float), contact, backbone) if contact.accepted else None
    return free, contact.sunk, None


def _grasp(
    target: SearchTarget, candidate: Candidate, model: GraspModel, free: _Free, family: int, settings: SearchSettings
) -> tuple[Grasp, float]:
    """The grasp of a free configuration, with its quality but the hull
    (:mod:`ranking` computes the hulls the answer needs) and its hold's first step
    (:func:`holding.hold_bound`), and the milliseconds of that step."""
    robot, contact = target.robot, free.contact
    wrap = wrapped_angle(robot, model, candidate.circle.radius, free.config)
    parts = quality_parts(
        contact.contact_points,
        contact.contact_normals,
        target.centre,
        mu=settings.friction,
        length=target.length,
        gravity=settings.gravity,
        wrap_angle=wrap,
        contact_length_cm=contact.contact_length,
    )
    frames = frames_from_config(free.config)  # for the check and the hold: computed once
    residual = check_configuration(free.config, robot, model, candidate.circle, frames).residual
    world = target.obstacles
    gap = None if world is None else world.clearance_cm(backbone_points(free.config, SAMPLES_PER_SECTION), robot.width)
    started = time.process_time()  # CPU time: the measure of its share of the search, whatever the load
    hold = hold_bound(
        free.config, robot, target.object_model, target.centre, settings.friction, np.asarray(settings.gravity),
        target.length, contact, pyramids=parts.pyramids, frames=frames,
    )  # fmt: skip
    hold_cpu_ms = (time.process_time() - started) * 1e3
    grasp = Grasp(
        model,
        candidate.circle,
        free.config,
        residual,
        wrap,
        contact.clearance,
        contact.contact_length,
        contact.penetration,
        candidate.plane_normal,
        parts,
        family,
        candidate.plane,
        contact.contact_points,
        obstacle_clearance=gap,
        hold=hold,
        weight_N=settings.weight_N,
        safety=settings.safety,
    )
    return grasp, hold_cpu_ms


def _polished(
    target: SearchTarget, candidate: Candidate, model: GraspModel, free: _Free, objective: str
) -> _Free | None:
    """The free configuration polished by one IPOPT call under the
    objective, if the answer is verified and free."""
    nlp = cached_nlp(target.robot, model, objective)
    bounds = nlp.bounds(candidate.circle)
    if bounds is None:
        return None
    out = nlp.solve(candidate.circle, fit_to_bounds(free.config, *bounds), bounds)
    if not out.success or not check_configuration(out.config, target.robot, model, candidate.circle).accepted:
        return None
    return _free(target, model, out.config)[0]


class _FamilyTrial:
    """The trial of one family's members against the object (:func:`_free_members`).

    The members are tried safest first until one is free (every member, if need be: the
    family is rejected only when none is), then up to ``settings.tighten`` more in most
    estimated contact.  Without obstacles (checked first: a blocked member is counted so,
    not as sinking), a run of members the family's witnesses prove sinking in the section
    the exact check tests first is rejected there at once, as :meth:`Witnesses.sunk` rejects
    each (no witness is added in between): such a run needs only that section's backbones
    (a "lead" watch), the exact check all of them.  Counts go to ``found``.
    """

    def __init__(
        self, target: SearchTarget, model: GraspModel, configs: np.ndarray, settings: SearchSettings,
        found: CircleSearch,
    ) -> None:  # fmt: skip
        self.target, self.model, self.configs, self.settings, self.found = target, model, configs, settings, found
        self.screen = _screen(target, configs)
        found.discarded += int(np.any(self.screen.sinks, axis=1).sum())
        found.penetrating.update(int(i) + 1 for i in np.nonzero(self.screen.sinks)[1])
        self.tried: set[int] = set()
        self.free: list[_Free] = []
        self.witnesses = Witnesses(target.robot.width, target.robot.delta)
        # member -> its (n, m, 3) backbone and the floors of its samples' distances, in batches
        self.backbones: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self.first_section = section_order(len(configs[0]), model.first_on_circle)[0] if len(configs) else 0
        self.bulk = BULK_CERTIFY and target.obstacles is None
        self.batches = {"full": 0, "lead": 0}  # batches made of each kind

    def run(self) -> list[_Free]:
        """The family's free members (see the class docstring)."""
        safest = [int(i) for i in self.screen.safest]
        position = 0
        while position < len(safest) and not self.free:
            if self.bulk:
                position += self.certify_run(safest, position)
                if position == len(safest):
                    break
            self.attempt(safest, position)
            position += 1
        if self.free:
            tightest = [int(i) for i in self.screen.tightest if int(i) not in self.tried][: self.settings.tighten]
            for position in range(len(tightest)):
                self.attempt(tightest, position)
                if len(self.free) > self.settings.free_per_family:
                    break
        self.found.checked -= self.witnesses.certified
        self.found.certified += self.witnesses.certified
        return self.free

    def batch_after(self, order: list[int], position: int, kind: str, made: Callable[[int], bool]) -> list[int]:
        """The member at ``position`` and the next ones of ``order`` that ``made`` says are not
        computed yet: as many as this kind's next batch holds (each twice the last, to
        BACKBONE_BATCH_MAX: a family found free in a try or two computes a few, one rejected
        whole a few batches; the exact check's a constant CHECK_BATCH where runs are
        certified: its members are the few the runs stop at)."""
        doubling = kind == "lead" or not self.bulk
        size = min(BACKBONE_BATCH << self.batches[kind], BACKBONE_BATCH_MAX) if doubling else CHECK_BATCH
        self.batches[kind] += 1
        return [m for m in order[position : position + size] if not made(m)]

    def prepare(self, order: list[int], position: int) -> None:
        """Every section's backbone of the member at ``position`` and the next ones, for the exact check."""
        if order[position] in self.backbones:
            return
        batch = self.batch_after(order, position, "full", self.backbones.__contains__)
        bones = backbone_points(self.configs[batch], SAMPLES_PER_SECTION, self.screen.frames.take(batch))
        floors = self.target.object_model.distance_floor(bones)
        self.backbones.update(zip(batch, zip(bones, floors)))
        self.witnesses.watch(batch, bones, floors, self.configs[batch])

    def lead(self, order: list[int], position: int) -> None:
        """The first section's backbone of the member at ``position`` and the next ones, watched."""
        batch = self.batch_after(order, position, "lead", self.witnesses.watched)
        at = self.first_section
        one = slice(at, at + 1)
        frames = self.screen.frames.take(batch)
        frames = Frames(frames.points[:, at : at + 2], frames.section_frames[:, one], frames.tip_frames[:, at : at + 2])
        bones = backbone_points(self.configs[batch][:, one], SAMPLES_PER_SECTION, frames)  # (k, 1, m, 3)
        floors = self.target.object_model.distance_floor(bones)
        self.witnesses.watch(batch, bones, floors, self.configs[batch][:, one], (at,))

    def attempt(self, order: list[int], position: int) -> None:
        """The exact check of the member at ``position``, counted."""
        index, found = order[position], self.found
        self.prepare(order, position)
        self.tried.add(index)
        found.checked += 1
        member, sunk, blocker = _free(
            self.target, self.model, self.configs[index], *self.backbones[index], self.witnesses, index
        )
        if sunk is not None:
            found.penetrating[sunk + 1] += 1
        if blocker is not None:
            found.blocked[blocker] += 1
        if member is not None:
            self.free.append(member)

    def certify_run(self, order: list[int], position: int) -> int:
        """The members from ``position`` on the witnesses prove sinking in the first section,
        up to the first they do not: rejected, and counted (how many)."""
        witnesses, count = self.witnesses, 0
        while position + count < len(order) and witnesses.count:  # none yet: none proved
            at = position + count
            if not witnesses.watched(order[at]):
                self.lead(order, at)
            end = at + 1
            while end < min(len(order), at + BACKBONE_BATCH_MAX) and witnesses.watched(order[end]):
                end += 1
            proved = witnesses.proved_in(order[at:end], self.first_section)
            count += end - at if proved.all() else int(np.argmin(proved))
            if not proved.all():
                break
        self.tried.update(order[position : position + count])
        self.found.certified += count  # no exact check made: not in found.checked
        self.found.penetrating[self.first_section + 1] += count
        return count


def _free_members(
    target: SearchTarget, model: GraspModel, configs: np.ndarray, settings: SearchSettings, found: CircleSearch
) -> list[_Free]:
    """A family's free members: first one found by trying its members safest
    first (every member, if need be: the family is rejected only when none is
    free), then up to ``settings.tighten`` more tries of the members in most
    estimated contact, for the grasps that touch the object most
    (:class:`_FamilyTrial`).  Counts go to ``found``."""
    return _FamilyTrial(target, model, configs, settings, found).run()


def search_circle(
    target: SearchTarget, candidate: Candidate, model_number: int, settings: SearchSettings
) -> CircleSearch:
    """Search one (circle, model) pair (see the module docstring)."""
    robot = target.robot
    model = GraspModel(model_number, robot.n_sections)
    problem = Problem(robot, model, candidate.circle, name="circle")
    members, families, source = _members(problem, settings)
    found = CircleSearch(candidate.plane, model_number, source, families=families, tried=len(members))
    by_family: dict[int, list[np.ndarray]] = {}
    for config, fam in members:
        by_family.setdefault(fam, []).append(config)
    for fam in sorted(by_family):
        free = _free_members(target, model, np.array(by_family[fam]), settings, found)
        found.free += len(free)
        if not free:
            continue
        best = min(free, key=lambda f: f.proxy)  # the most contact first
        if len(best.contact.contact_points) == 0:
            found.touchless += 1  # no member touches: not a grasp
            continue
        # max-wrap's optimum on an exact member differs only in its tie-break (a tighter approach),
        # which the choice by contact already makes; min-s1 moves the member: polish it.
        if settings.method == "nlp" and settings.objective not in ("feasible", "max-wrap"):
            polished = _polished(target, candidate, model, best, settings.objective)
            if polished is not None and polished.proxy < best.proxy:
                best = polished
                found.polished += 1
        grasp, hold_cpu_ms = _grasp(target, candidate, model, best.completed(target, model), fam, settings)
        found.grasps.append(grasp)
        found.hold_cpu_ms += hold_cpu_ms
    return found
