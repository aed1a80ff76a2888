"""Grasps of an object and their ranking: value types with their output.

A :class:`Grasp` is a verified, penetration-free configuration on one of
the object's circles, with its contact figures and its grasp quality
(:mod:`quality`); a :class:`GraspResult` is the ranked answer for an object
with what the search counted.  Grasps are ranked by :func:`rank_key`: the
Ferrari-Canny epsilon first, the load margin between grasps that are not
force-closed, then the wrap angle and the contact length, and last the
plane, model and family indices, so that the order is total and the same
however the search was run.
"""

from __future__ import annotations

import json
import numbers
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..core.circle import ObjectCircle
from ..core.errors import InputError
from ..core.models import GraspModel
from ..core.robot import Robot
from ..core.stats import Stats
from ..objects.crosssections import CutReport
from ..objects.loading import GraspObject
from ..objects.mass import GRAVITY_M_S2, ObjectMass
from ..solving.results import finite_or_none, without_timing
from ..viz.plot import grasp_figure, plot_grasp
from ..viz.scene import write_scene
from .holding import Hold
from .quality import GraspQuality, QualityParts
from .rodstatics import arm_limits


@dataclass
class Grasp:
    """One verified grasp of an object.

    Attributes
    ----------
    model : GraspModel
    circle : ObjectCircle
    config : (n, 3) float
    residual : float
        Model conditions, cm (numpy re-check).
    wrap_angle : float
        On-circle arc length over the circle's radius, rad.
    clearance, contact_length : float
        cm (see :class:`collision.ContactReport`).
    penetration : (n,) float
        Depth of each section into the object, cm.
    plane_normal : (3,) float
    parts : QualityParts
        Its quality but the wrench-space hull; :attr:`quality` is the whole,
        the hull computed on first use (or given by :meth:`set_hull`).
    family : int
        The configuration's family on its circle.
    plane : int
        Index of the cutting plane (:class:`crosssections.Candidate`).
    contact_points : (k, 3) float
        Where the arm touches the object, cm (for pictures).
    obstacle_clearance : float or None
        Distance of the whole tube (radius w/2) to the nearest obstacle, cm; None without
        obstacles (and then left out of the JSON).
    hold : Hold or None
        What it can hold (:mod:`holding`), whatever the weight; None: not analysed.
    weight_N, safety : float
        The object's weight (N; 0 weightless) and the safety factor it must be held with:
        they make :attr:`holds` and :attr:`safety_factor` from ``hold``.
    """

    model: GraspModel
    circle: ObjectCircle
    config: np.ndarray
    residual: float
    wrap_angle: float
    clearance: float
    contact_length: float
    penetration: np.ndarray
    plane_normal: np.ndarray
    parts: QualityParts
    family: int = 0
    plane: int = 0
    contact_points: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    obstacle_clearance: float | None = None
    hold: Hold | None = None
    weight_N: float = 0.0
    safety: float = 2.0
    _quality: GraspQuality | None = field(default=None, init=False, repr=False, compare=False)

    def evaluated_hold(self) -> Hold | None:
        """Its hold, evaluated on first use (:meth:`holding.Hold.evaluated`, kept)."""
        if self.hold is not None and not self.hold.evaluated_:
            self.hold = self.hold.evaluated()
        return self.hold

    @property
    def holds(self) -> bool:
        """Whether it holds the object (:meth:`holding.Hold.holds`; not analysed: weightless only)."""
        hold = self.evaluated_hold() if self.weight_N else self.hold
        return hold.holds(self.weight_N, self.safety) if hold is not None else self.weight_N == 0

    @property
    def safety_factor(self) -> float | None:
        """Payload over weight (:meth:`holding.Hold.safety_factor`); None weightless or not analysed."""
        hold = self.evaluated_hold()
        return None if hold is None else hold.safety_factor(self.weight_N)

    def holding(self) -> dict[str, Any]:
        """The holding fields of its quality (:meth:`holding.Hold.to_dict`; all None but
        ``holds`` when not analysed)."""
        hold = self.evaluated_hold()
        if hold is None:
            keys = ("required_squeeze_N", "disturbance_N", "epsilon_cone", "payload_N", "safety_factor")
            return {**dict.fromkeys(keys), "holds": self.holds, "binding_limit": None}
        self.hold = hold.squeezed()
        return self.hold.to_dict(self.weight_N, self.safety)

    @property
    def quality(self) -> GraspQuality:
        """The grasp's quality (:mod:`quality`), its hull computed on first use."""
        if self._quality is None:
            self._quality = self.parts.complete()
        return self._quality

    def set_hull(self, hull: tuple[float | None, float | None]) -> None:
        """Complete the quality with a hull computed elsewhere
        (:func:`wrenchspace.epsilon_volume` of ``parts.wrenches``)."""
        self._quality = self.parts.complete(hull)

    @property
    def hulled(self) -> bool:
        """Whether the quality is complete (its hull computed)."""
        return self._quality is not None

    def to_dict(self) -> dict[str, Any]:
        out = {
            "model": self.model.number,
            "circle": self.circle.to_dict(),
            "config": [[float(v) for v in row] for row in self.config],
            "residual": self.residual,
            "wrap_angle_rad": self.wrap_angle,
            "clearance": finite_or_none(self.clearance),  # null: no section before the circle to measure
            "contact_length_cm": self.contact_length,
            "penetration_cm": [float(p) for p in self.penetration],
            "plane_normal": [float(v) for v in self.plane_normal],
            "plane": self.plane,
            "family": self.family,
        }
        if self.obstacle_clearance is not None:
            out["obstacle_clearance_cm"] = finite_or_none(self.obstacle_clearance)
        out["quality"] = {**self.quality.to_dict(), **self.holding()}  # last, as before the world's key
        return out


def hold_key(grasp: Grasp) -> tuple:
    """The ranking's first part (:meth:`holding.Hold.rank`): grasps that hold first, then the
    safety factor to :data:`holding.SAFETY_DIGITS` significant digits, descending (a tie for
    a weightless object)."""
    if grasp.hold is None:
        return (not grasp.holds, 0.0)
    if grasp.weight_N == 0:
        return grasp.hold.bound_rank(0.0, grasp.safety)  # a weightless object: a tie, nothing to evaluate
    hold = grasp.evaluated_hold()
    assert hold is not None
    return hold.rank(grasp.weight_N, grasp.safety)


def hold_bound_key(grasp: Grasp) -> tuple:
    """:func:`hold_key` of the hold's first step (:meth:`holding.Hold.bound_rank`): never
    after the grasp's key, known without evaluating it."""
    if grasp.hold is None:
        return (not grasp.holds, 0.0)
    return grasp.hold.bound_rank(grasp.weight_N, grasp.safety)


def epsilon_key(epsilon: float | None) -> tuple[bool, float]:
    """Epsilon's part of :func:`rank_key` (smaller first): a computed epsilon
    descending, rounded to 1e-9; an epsilon not computed (None: qhull failed)
    is unknown, and ranks below every computed one, 0 included, so that a
    grasp whose quality was measured comes first and the order stays total."""
    return (True, 0.0) if epsilon is None else (False, -round(epsilon, 9))


#: rank_key's default: the grasp's epsilon is read from its quality.
_FROM_QUALITY: Any = object()


def rank_key(grasp: Grasp, epsilon: float | None = _FROM_QUALITY) -> tuple:
    """The ranking's sort key (smaller first): :func:`hold_key` (holding grasps
    first, by safety factor), then epsilon (:func:`epsilon_key`: not computed
    last), then load margin (it only matters where epsilon ties: at 0, no force
    closure), wrap angle and contact length, all descending; then plane, model,
    family and the configuration itself, so that no two grasps tie.  Figures
    are rounded to 1e-9 so that round-off cannot reorder equal grasps.
    ``epsilon``: the grasp's, when known without its quality (:mod:`ranking`;
    None: not computed)."""
    return (
        *hold_key(grasp),
        epsilon_key(grasp.quality.epsilon if epsilon is _FROM_QUALITY else epsilon),
        -round(grasp.parts.load_margin, 9),
        -round(grasp.wrap_angle, 9),
        -round(grasp.contact_length, 9),
        grasp.plane,
        grasp.model.number,
        grasp.family,
        tuple(np.round(grasp.config, 9).ravel()),
    )


@dataclass
class GraspResult:
    """Grasps of one object, ranked, and what the search counted.

    Attributes
    ----------
    status : str
        ``"ok"`` when some grasp holds the object (every penetration-free wrap
        holds a weightless one); ``"infeasible"`` when the whole search found
        nothing or no grasp holds (then ``reason`` says which stage eliminated
        everything, or the best safety factor and the limit that binds);
        ``"partial"`` when ``max_solves`` or the time limit cut it short.
    object : GraspObject
    robot : Robot
    grasps : list of Grasp
        Best first (:func:`rank_key`).
    report : CutReport
    stats : Stats
        Counts of each stage (:class:`stats.GraspStats`: pairs, screened, searched, families,
        free members, ...; read like a dict, ``stats["searched"]``).
    seconds : float
    reason : str or None
        Why nothing was found or holds, in words with numbers; None otherwise.
    mass : ObjectMass or None
        The object's mass and weight (:mod:`objects.mass`); None: weightless, not given.
    safety : float
        The safety factor a grasp had to reach to hold.
    friction : float
        The friction coefficient mu the holding was judged with.
    gravity : (3,) float
        The unit direction of gravity in the base frame the holding was judged with.
    """

    status: str
    object: GraspObject
    robot: Robot
    grasps: list[Grasp]
    report: CutReport
    stats: Stats = field(default_factory=Stats)
    seconds: float = 0.0
    reason: str | None = None
    mass: ObjectMass | None = None
    safety: float = 2.0
    friction: float = 0.5
    gravity: tuple[float, float, float] = (0.0, 0.0, -1.0)

    def to_dict(self, timing: bool = True) -> dict[str, Any]:
        mass = self.mass if self.mass is not None else ObjectMass(0.0, 0.0, "given")
        out = {
            "status": self.status,
            "reason": self.reason,
            "object": self.object.name,
            **({"obstacles": [o.name for o in self.object.obstacles]} if self.object.obstacles else {}),
            **mass.to_dict(),
            "g_m_s2": GRAVITY_M_S2,
            "safety": self.safety,
            "friction": self.friction,
            "gravity": [float(g) for g in self.gravity],
            "limits": arm_limits(self.robot),
            "width": self.robot.width,
            "delta": self.robot.delta,
            "point": [float(v) for v in self.object.point],
            "point_source": self.object.point_source,
            "warnings": self.object.warnings,
            "seconds": round(self.seconds, 4),
            "planes": self.report.planes,
            "empty_cuts": self.report.empty,
            "out_of_reach": self.report.out_of_reach,
            "unsuitable": self.report.unsuitable,
            "suitable_per_model": {str(k): v for k, v in sorted(self.report.suitable.items())},
            "stats": self.stats.to_dict(),
            "grasps": [g.to_dict() for g in self.grasps],
        }
        return out if timing else without_timing(out)

    def to_json(self, timing: bool = True) -> str:
        return json.dumps(self.to_dict(timing), indent=2, allow_nan=False)

    def plot(self, path: str | Path, index: int = 0, contacts: bool | np.ndarray = True) -> Path:
        """Write a PNG of grasp ``index`` (0 = best; an InputError past the last) in two
        projections with its contact points (:func:`plot.plot_grasp`).  No grasp: the
        object, the base and, for scale, the arm held straight up.

        Parameters
        ----------
        path : str or Path
        index : int
        contacts : bool or (k, 3) float
            True: the grasp's contact samples (:attr:`Grasp.contact_points`) as dots;
            False: none; points (cm, base frame): these instead (measured ones, say).
        """
        return plot_grasp(path=path, **self._picture(index, contacts))

    def figure(self, index: int = 0, contacts: bool | np.ndarray = True) -> Any:
        """The matplotlib figure :meth:`plot` writes (for inspection)."""
        return grasp_figure(**self._picture(index, contacts))

    def _picture(self, index: int, contacts: bool | np.ndarray) -> dict[str, Any]:
        """The arguments of :func:`plot.grasp_figure` for grasp ``index``."""
        if isinstance(contacts, (bool, np.bool_)):
            points = None
        else:
            points = np.asarray(contacts, dtype=float)
            if points.ndim != 2 or points.shape[1] != 3 or not np.all(np.isfinite(points)):
                raise InputError(f"contacts must be (k, 3) finite points in cm, got shape {points.shape}")
        world = {"obstacles": [o.mesh for o in self.object.obstacles]} if self.object.obstacles else {}
        if not self.grasps:
            title = f"{self.object.name}: no grasp"
            mesh, reach = self.object.mesh, self.robot.reach
            return dict(mesh=mesh, circle=None, config=None, title=title, contacts=points, reach=reach, **world)
        index = self.grasp_index(index)
        grasp = self.grasps[index]
        q = grasp.quality
        title = (
            f"{self.object.name}: grasp {index} of {len(self.grasps)}, model {grasp.model.number}, "
            f"epsilon {_figure(q.epsilon, '.3f')}, {q.contact_points} contacts"
        )
        if points is None and contacts:
            points = grasp.contact_points
        return dict(
            mesh=self.object.mesh, circle=grasp.circle, config=grasp.config, title=title, contacts=points, **world
        )

    def grasp_index(self, index: Any) -> int:
        """``index`` as the index of one of its grasps (an int in [0, len(grasps))); an InputError
        naming the count otherwise (pictures, scenes, the approach, the simulation ask it)."""
        if isinstance(index, bool) or not isinstance(index, numbers.Integral) or not 0 <= index < len(self.grasps):
            raise InputError(
                f"grasp index {index!r} is out of range: {self.object.name} has {len(self.grasps)} grasp(s)"
            )
        return int(index)

    def scene(self, path: str | Path, index: int = 0) -> Path:
        """Write grasp ``index`` (0 = best) as a 3-D scene, ``.glb`` or ``.html``
        (:func:`scene.write_scene`): the object, the arm's tube per section, the object
        circle and the contact points.  No grasp: the object and the base."""
        grasp = self.grasps[self.grasp_index(index)] if self.grasps else None
        return write_scene(
            path,
            self.object.mesh,
            None if grasp is None else grasp.config,
            self.robot,
            None if grasp is None else grasp.circle,
            contacts=None if grasp is None else grasp.contact_points,
            name=self.object.name,
            obstacles=[(o.name, o.mesh) for o in self.object.obstacles],
        )

    def simulate(self, index: int = 0, **options: Any) -> Any:
        """Simulate grasp ``index`` (0 = best) holding the object in PyElastica: does it stay, and with
        what contact force (:func:`physics.check.simulate_grasp`; ``options``: ``mass_kg``,
        ``friction``, ``gravity``, ``squeeze_N`` or ``tighten``, ``settings``). Needs the ``[physics]``
        extra.

        Returns
        -------
        physics.check.GraspCheck
        """
        # deferred: the physics layer sits above this one and imports PyElastica (ignore_imports in pyproject.toml)
        from ..physics.check import simulate_grasp

        return simulate_grasp(self, index, **options)

    def table(self) -> str:
        """The result as a table: a head line (the reason when infeasible), the object's
        weight and the arm's limits' source, then one row per grasp."""
        r = self.report
        planes = f"{r.planes} plane" if r.planes == 1 else f"{r.planes} planes"
        head = (
            f"{self.object.name}: {self.status}, {len(self.grasps)} grasp(s); {planes}, "
            f"suitable per model {dict(sorted(r.suitable.items()))}; "
            f"{self.stats.get('searched', 0)} of {self.stats.get('screened', 0)} screened circles searched, "
            f"{self.stats.get('free_members', 0)} penetration-free members; {self.seconds:.2f} s"
        )
        lines = [f"{self.object.name}: {self.status}: {self.reason}" if self.reason else head]
        if self.reason:
            lines.append(head)
        lines += self._world_line()
        lines.append(self.weight_line())
        if self.grasps:
            lines.append(
                f"{'#':>3} {'model':>5} {'radius':>7} {'wrap_rad':>8} {'epsilon':>8} {'load':>6} "
                f"{'contact_cm':>10} {'clear_cm':>8} {'squeeze_N':>9} {'payload_N':>9} {'safety':>7} holds  config"
            )
        for i, g in enumerate(self.grasps):
            cfg = " / ".join(f"{k:.4f},{s:.1f},{p:+.2f}" for k, s, p in g.config)
            hold = g.holding()
            lines.append(
                f"{i:>3} {g.model.number:>5} {g.circle.radius:>7.2f} {g.wrap_angle:>8.3f} "
                f"{_figure(g.quality.epsilon, '>8.4f')} {g.quality.load_margin:>6.3f} {g.contact_length:>10.1f} "
                f"{g.clearance:>8.2f} {_figure(hold['required_squeeze_N'], '>9.1f')} "
                f"{_figure(hold['payload_N'], '>9.1f')} {_figure(hold['safety_factor'], '>7.2f')} "
                f"{'yes' if hold['holds'] else 'no':>5}  {cfg}"
            )
        return "\n".join(lines)

    def weight_line(self) -> str:
        """The object's weight, how it was found, the friction coefficient, gravity's direction and the
        arm's limits' source, in a line."""
        mass = self.mass if self.mass is not None else ObjectMass(0.0, 0.0, "given")
        how = "given" if mass.source == "given" else f"{mass.density_kg_m3:g} kg/m^3 x {mass.source.split(' x ')[1]}"
        weight = "weightless" if mass.weightless else f"{mass.mass_kg:.4g} kg ({how}), weight {mass.weight_N:.4g} N"
        down = ", ".join(f"{g + 0.0:.4g}" for g in self.gravity)  # + 0.0: no "-0"
        return (
            f"object {weight}, safety factor {self.safety:g}, mu {self.friction:g}, gravity ({down}); "
            f"arm limits: {self.robot.limits_source}"
        )

    def _world_line(self) -> list[str]:
        """The table's line on the obstacles (none without): their names, what they blocked, the
        grasps' nearest clearance to them."""
        if not self.object.obstacles:
            return []
        blocked = sum(self.stats.get("blocked_members", {}).values())
        gaps = [g.obstacle_clearance for g in self.grasps if g.obstacle_clearance is not None]
        nearest = f"; the grasps clear them by {min(gaps):.2f} cm or more" if gaps else ""
        return [
            f"obstacles: {', '.join(o.name for o in self.object.obstacles)}; {self.stats.get('walled_pairs', 0)} "
            f"circle(s) walled, {blocked} configurations blocked{nearest}"
        ]


def _figure(value: float | None, spec: str) -> str:
    """``value`` formatted by ``spec``, or "n/a" (as wide) when not computed."""
    if value is None:
        width = "".join(ch for ch in spec.split(".")[0] if ch.isdigit())
        return f"{'n/a':>{width or 0}}"
    return format(value, spec)
