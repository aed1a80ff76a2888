"""Grasp quality of a contact set: friction-cone wrench-space analysis.

The metrics GraspIt! ranks rigid-hand grasps by, applied to the contacts of
a whole-arm wrap.  The caller gives points on the object's surface where the
arm touches it and the object's *outward* unit normals there; the arm pushes
along ``-normal``, into the object.

Conventions (after graspit-simulator/graspit: ``src/contact/contact.cpp``
``wrenchFromFrictionEdge`` / ``setUpFrictionEllipsoid``,
``src/contact/pointContact.cpp`` ``setUpFrictionEdges``, ``src/gws.cpp``
``L1GWS::build`` / ``buildHyperplanesFromWrenches`` /
``computeHyperplaneMetrics``, ``src/quality/qualEpsilon.cpp``,
``src/quality/qualVolume.cpp``, ``src/body.cpp``
``computeDefaultMaxRadius``):

- **Friction cones** are pyramids of ``edges`` (GraspIt: 8) edge vectors of
  unit normal force, ``-n + mu (cos a t1 + sin a t2)`` with ``a = 2 pi k /
  edges``, ``k = 0 .. edges-1``: a point contact with Coulomb friction and
  no torsional friction (GraspIt's point contact leaves the torsional
  component zero too).  The pyramid is inscribed in the circular cone, so
  along a direction between two edges it reaches only ``mu cos(pi/edges)``
  of tangential force: where its first edge points matters.  GraspIt takes
  its contact frame's x axis; here ``t1`` is the direction the contact
  sequence runs in (central differences of the points, projected into the
  tangent plane, `tangents_from_points`): along a wrapped arm, an edge along
  the arm's backbone.  It turns with the object, so the metrics do not depend
  on the object's pose.
- **Torque scale**: torques are taken about the centre of mass and divided
  by a characteristic length (GraspIt: the object's ``maxRadius``, the
  largest distance from the centre of mass to a vertex of the object,
  `characteristic_length`), so forces and torques are both dimensionless and
  of one size.  `grasp_quality` without ``length`` uses the largest distance
  from the centre of mass to the contact points, a lower bound of the
  object's (pass ``characteristic_length(mesh.vertices, centre)`` for
  GraspIt's exact convention).
- **The grasp wrench space** is GraspIt's L1 GWS: the convex hull of all
  contacts' primitive wrenches (its qhull call, here ``scipy.spatial
  .ConvexHull``), the wrenches the contacts can resist with a *total* normal
  force of at most 1.  ``epsilon`` (Ferrari-Canny) is the distance from the
  origin to the nearest facet of the hull, 0 when the origin is not strictly
  inside (no force closure); ``volume`` is the hull's 6-D volume.  A wrench
  set of rank < 6 (no friction, a single contact, contacts whose wrenches
  lie in a subspace) gives 0 for both (its hull has no interior: no force
  closure).  A full-dimensional set qhull cannot hull (GraspIt reports a
  failed build) gives None for both, logged as a warning: not computed,
  null in the JSON, and ranked below every computed epsilon; where the
  support function already proves the origin outside the hull, epsilon is
  still 0 and only the volume is None.
- **Load margin** (not in GraspIt, which only shifts its hull by a gravity
  direction): how many times a load wrench, by default the object's weight,
  the contacts can hold per unit of total normal force; a linear program
  (`load_margin`).  It ranks grasps that are not force-closed but still carry
  the object, which epsilon leaves at 0 alike.
- **Capstan ratio** ``exp(mu theta)``: the holding ratio of a rope wrapped
  ``theta`` around a post, the continuum arm's own mechanism of holding.

Cost.  qhull's 6-D hull has a number of facets that grows about like the
cube of the number of wrenches (about 5,000 facets for 8 contacts x 8
edges, 110,000 for 32 contacts, over 5 million for 142), so `grasp_quality`
hulls at most ``max_contacts`` contacts chosen evenly along the sequence,
both ends kept (the ends of a wrap decide force closure, so the threshold
below does not move with it); the load-margin LP (6 rows) takes them all.
Measured on a 2-core machine (``benchmarks/bench_quality.py``), mu = 0.5:
hulling all contacts of a 200-degree wrap of a 22.5 cm circle costs 1.2 s
for 32 contacts, 4.7 s for 48, 14 s for 64, 208 s for 128.  Against a
24-contact hull, epsilon from 8 hulled contacts is within 1 % on planar arcs
of 136 to 300 degrees and within 1.5 % on helices and on a small circle of a sphere (4
contacts: up to 48 % low; 6: up to 17 %); 12 or 16 contacts gain under 1 %
for 2.5 to 6 times the time, and the subsets are not nested, so that 10
can be worse than 8 (a helix: 5 % low).  The volume converges more slowly
(8 contacts: 3 to 30 % low).  Hence ``MAX_CONTACTS = 8``: a
`grasp_quality` call takes 23 to 25 ms for 32, 64 or 128 contacts (the hull
about 19 ms, the LP 2 to 5 ms; twice that with the other core busy).  A few
milliseconds would allow 4 contacts, too few.

A planar arc (contacts every 1 cm on a 22.5 cm circle, centre of mass at its
centre, characteristic length the radius, mu = 0.5) is force-closed from
126.87 degrees of wrap on, ``pi - 2 atan(mu)``: the two end contacts' cones
then hold the chord between them (an arc under pi is force-closed with
friction).  Epsilon is 0 at 110 degrees and 0.0190 at 136 (all 54 contacts
hulled: 0.0192).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .wrenches import (
    EDGES,
    as_edges,
    as_friction,
    as_points,
    as_unit_normals,
    as_vector,
    primitive_wrenches,
    tangents_from_points,
)
from .wrenchspace import epsilon_volume, load_wrench, margin_lp

MAX_CONTACTS = 8
"""Contacts hulled by `grasp_quality` at most (see the module docstring)."""


def capstan_ratio(mu: float, theta: float) -> float:
    """The capstan equation's holding ratio ``exp(mu theta)``.

    A rope wrapped ``theta`` round a post with friction ``mu`` holds a load
    ``exp(mu theta)`` times the tension at its free end.

    Parameters
    ----------
    mu : float
        Friction coefficient, >= 0.
    theta : float
        Wrapped angle, rad, >= 0.

    Returns
    -------
    float
        >= 1.
    """
    mu = as_friction(mu)
    angle = float(theta)
    if not (math.isfinite(angle) and angle >= 0):
        raise ValueError(f"wrap angle theta must be a finite number >= 0 (rad), got {theta}")
    if mu * angle > 700.0:
        raise ValueError(f"capstan ratio exp(mu theta) overflows for mu theta = {mu * angle:.4g}")
    return math.exp(mu * angle)


@dataclass(frozen=True)
class GraspQuality:
    """Quality of one grasp's contact set.

    Attributes
    ----------
    force_closure : bool or None
        The contacts resist every wrench: ``epsilon > 0``; None when epsilon is.
    epsilon : float or None
        Ferrari-Canny epsilon of the L1 GWS, dimensionless (torques divided
        by the characteristic length); 0 without force closure; None when
        not computed (qhull failed: :func:`wrenchspace.epsilon_volume`).
    volume : float or None
        6-D volume of the L1 GWS, dimensionless; None when not computed.
    load_margin : float
        Multiples of the load (the weight) held per unit of total normal
        force, dimensionless (`load_margin`).
    capstan_ratio : float
        ``exp(mu * wrap angle)``, dimensionless.
    contact_length_cm : float
        Length of arm in contact, cm, as given by the caller.
    contact_points : int
        Contacts given (the hull uses at most ``max_contacts`` of them).
    """

    force_closure: bool | None
    epsilon: float | None
    volume: float | None
    load_margin: float
    capstan_ratio: float
    contact_length_cm: float
    contact_points: int

    def __post_init__(self) -> None:
        for name in ("epsilon", "volume", "load_margin", "capstan_ratio", "contact_length_cm"):
            if name in ("epsilon", "volume") and getattr(self, name) is None:
                continue  # not computed
            value = float(getattr(self, name))
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"GraspQuality.{name} must be a finite number >= 0, got {getattr(self, name)}")
            object.__setattr__(self, name, value)
        count = self.contact_points
        if isinstance(count, bool) or int(count) != count or count < 0:
            raise ValueError(f"GraspQuality.contact_points must be an integer >= 0, got {count}")
        object.__setattr__(self, "contact_points", int(count))
        if self.epsilon is None:
            if self.force_closure is not None:
                raise ValueError("GraspQuality.force_closure must be None when epsilon is (not computed)")
            return
        if self.force_closure is None or bool(self.force_closure) != (self.epsilon > 0):
            raise ValueError("GraspQuality.force_closure must be true exactly when epsilon > 0")
        object.__setattr__(self, "force_closure", bool(self.force_closure))

    def to_dict(self) -> dict:
        """JSON-ready: the seven fields, plain bool, float and int (None, JSON
        null, for epsilon, volume and force_closure when not computed)."""
        return {
            "force_closure": self.force_closure,
            "epsilon": self.epsilon,
            "volume": self.volume,
            "load_margin": self.load_margin,
            "capstan_ratio": self.capstan_ratio,
            "contact_length_cm": self.contact_length_cm,
            "contact_points": self.contact_points,
        }


def even_indices(count: int, limit: int) -> np.ndarray:
    """At most ``limit`` indices spread evenly over ``range(count)``, both ends
    included when ``limit >= 2``.

    Returns
    -------
    (min(count, limit),) int
        Increasing.
    """
    if count <= limit:
        return np.arange(count)
    # Steps of (count - 1) / (limit - 1) > 1 round to distinct indices.
    return np.round(np.linspace(0, count - 1, limit)).astype(int)


def _checked(contact_length_cm: float, max_contacts: int) -> float:
    """The contact length as a float, after checking it and ``max_contacts``."""
    if isinstance(max_contacts, bool) or int(max_contacts) != max_contacts or max_contacts < 2:
        raise ValueError(f"max_contacts must be an integer >= 2, got {max_contacts}")
    contact_length = float(contact_length_cm)
    if not (math.isfinite(contact_length) and contact_length >= 0):
        raise ValueError(f"contact_length_cm must be a finite number >= 0, got {contact_length_cm}")
    return contact_length


def _torque_scale(points: np.ndarray, centre: np.ndarray, length: float | None) -> float:
    """The characteristic length (cm): ``length``, or by default the largest
    distance from the centre to a contact."""
    if length is None:
        reach = float(np.max(np.linalg.norm(points - centre, axis=1))) if len(points) else 0.0
        # Every contact at the centre has no lever arm: torques are 0 whatever
        # the scale, and the flat set gives zeros.
        return reach if reach > 0 else 1.0
    scale = float(length)
    if not (math.isfinite(scale) and scale > 0):
        raise ValueError(f"characteristic length must be a positive number (cm), got {length}")
    return scale


def _bound_directions(count: int = 244, seed: int = 0) -> np.ndarray:
    """Unit directions of the wrench space for :data:`BOUND_DIRECTIONS`:
    the 12 axis directions and ``count`` seeded random ones, (12 + count, 6)."""
    random = np.random.default_rng(seed).normal(size=(count, 6))
    directions = np.concatenate([np.eye(6), -np.eye(6), random])
    return directions / np.linalg.norm(directions, axis=1, keepdims=True)


#: The support function of a wrench set in these directions bounds its
#: epsilon from above (epsilon is its smallest value over all directions),
#: and one negative value proves the origin outside the hull (epsilon 0).
BOUND_DIRECTIONS = _bound_directions()
#: What qhull's joggle can move epsilon by (about 1e-9), with a wide margin.
BOUND_SLACK = 1e-6


@dataclass(frozen=True)
class QualityParts:
    """A grasp's quality but its wrench-space hull (epsilon and volume, the
    costly part: about 7 ms), with bounds on epsilon, so that a ranking can
    leave out the hulls that cannot change it (:mod:`ranking`).

    Attributes
    ----------
    wrenches : (k, 6) float
        The primitive wrenches to hull (at most ``max_contacts`` contacts').
    epsilon_bound : float
        Epsilon is at most this.
    epsilon_is_zero : bool
        The origin lies outside the hull by more than the joggle: epsilon is 0.
    pyramids : (m, 6) float
        Every contact's primitive wrenches, for the load margin's LP.
    load : (6,) float
        The load wrench (the weight's direction, no torque).
    capstan_ratio, contact_length_cm : float
    contact_points : int
        As in :class:`GraspQuality`.

    The load margin (:attr:`load_margin`) is solved on first use: the ranking needs it only
    where epsilons tie, and the answer's grasps print it (an LP of 2-3 ms a grasp).
    """

    wrenches: np.ndarray
    epsilon_bound: float
    epsilon_is_zero: bool
    pyramids: np.ndarray
    load: np.ndarray
    capstan_ratio: float
    contact_length_cm: float
    contact_points: int
    _margin: list = field(default_factory=list, init=False, repr=False, compare=False)  # the margin, once solved

    @property
    def load_margin(self) -> float:
        """As in :class:`GraspQuality` (:func:`wrenchspace.margin_lp` of :attr:`pyramids`, kept)."""
        if not self._margin:
            self._margin.append(margin_lp(self.pyramids, self.load) if len(self.pyramids) else 0.0)
        return self._margin[0]

    def complete(self, hull: tuple[float | None, float | None] | None = None) -> GraspQuality:
        """The whole quality, with ``hull`` = :func:`wrenchspace.epsilon_volume`
        of :attr:`wrenches` when the caller computed it (elsewhere), or computed here."""
        if self.contact_points == 0:
            return GraspQuality(False, 0.0, 0.0, 0.0, 0.0, 0.0, 0)
        epsilon, volume = epsilon_volume(self.wrenches) if hull is None else hull
        if epsilon is None and self.epsilon_is_zero:
            epsilon = 0.0  # the support function proved the origin outside: only the volume is unknown
        return GraspQuality(
            None if epsilon is None else epsilon > 0,
            epsilon,
            volume,
            self.load_margin,
            self.capstan_ratio,
            self.contact_length_cm,
            self.contact_points,
        )


def quality_parts(
    points,
    normals,
    centre,
    mu: float = 0.5,
    length: float | None = None,
    gravity=(0.0, 0.0, -1.0),
    wrap_angle: float = 0.0,
    contact_length_cm: float = 0.0,
    edges: int = EDGES,
    max_contacts: int = MAX_CONTACTS,
) -> QualityParts:
    """:func:`grasp_quality` but the hull: the same parameters."""
    points = as_points("points", points)
    normals = as_unit_normals(normals, len(points))
    centre = as_vector("centre", centre)
    mu, edges, wrench = as_friction(mu), as_edges(edges), load_wrench(gravity, None)
    contact_length = _checked(contact_length_cm, max_contacts)
    ratio = capstan_ratio(mu, wrap_angle)
    scale = _torque_scale(points, centre, length)
    if len(points) == 0:
        return QualityParts(np.zeros((0, 6)), 0.0, True, np.zeros((0, 6)), wrench, 0.0, 0.0, 0)

    tangents = tangents_from_points(points, normals)
    primitives = primitive_wrenches(points, normals, centre, mu, scale, edges, tangents)
    hulled = primitives[even_indices(len(points), int(max_contacts))].reshape(-1, 6)
    # The LP is cheap (6 rows), so it sees every contact.  The weight has no
    # torque, so dividing the torque rows by the length changes nothing.
    support = float(np.min(np.max(hulled @ BOUND_DIRECTIONS.T, axis=0)))
    return QualityParts(
        hulled, max(support, 0.0) + BOUND_SLACK, support < -BOUND_SLACK, primitives.reshape(-1, 6), wrench, ratio,
        contact_length, len(points),
    )  # fmt: skip


def grasp_quality(
    points,
    normals,
    centre,
    mu: float = 0.5,
    length: float | None = None,
    gravity=(0.0, 0.0, -1.0),
    wrap_angle: float = 0.0,
    contact_length_cm: float = 0.0,
    edges: int = EDGES,
    max_contacts: int = MAX_CONTACTS,
) -> GraspQuality:
    """Every quality figure of a contact set.

    Parameters
    ----------
    points : (M, 3) float
        Contact points on the object's surface, cm, in sequence order along
        the arm.
    normals : (M, 3) float
        The object's outward unit normals there.
    centre : (3,) float
        The object's centre of mass, cm.
    mu : float
        Friction coefficient, >= 0.
    length : float, optional
        Characteristic length for the torques, cm; default the largest
        distance from ``centre`` to a contact point (GraspIt's convention:
        `wrenches.characteristic_length` of the mesh's vertices).
    gravity : (3,) float
        Direction of gravity, for `load_margin`.
    wrap_angle : float
        Angle the arm wraps round the object, rad, for `capstan_ratio`.
    contact_length_cm : float
        Length of arm in contact, cm, passed through.
    edges : int
        Friction-pyramid edges per contact.
    max_contacts : int
        Contacts hulled at most (>= 2, evenly along the sequence; the load
        margin uses all).

    Returns
    -------
    GraspQuality
        All zeros (and ``contact_points = 0``) without contacts: a grasp that
        touches nothing holds nothing.
    """
    parts = quality_parts(
        points, normals, centre, mu, length, gravity, wrap_angle, contact_length_cm, edges, max_contacts
    )
    return parts.complete()
