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
  lie in a subspace) or one qhull cannot hull gives 0 for both, where
  GraspIt reports a failed build.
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

import logging
import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linprog
from scipy.spatial import ConvexHull

EDGES = 8
"""Friction-pyramid edges per contact (GraspIt's point contact)."""

MAX_CONTACTS = 8
"""Contacts hulled by `grasp_quality` at most (see the module docstring)."""

FORCE_CLOSURE_TOL = 1e-9
"""Epsilon at or below this (dimensionless wrench units, primitives of size
about 1) is taken as 0: the origin on the hull's boundary to round-off."""

_log = logging.getLogger("octgrasp_nlp")

_UNIT_TOL = 1e-6  # normals must be unit to this, or the caller passed something else
_RANK_TOL = 1e-10  # relative singular value below which a wrench set is flat
_PARALLEL_SIN = 1e-6  # a sequence direction this close to the normal gives no tangent


def _points(name: str, value, rows: int | None = None) -> np.ndarray:
    array = np.asarray(value, dtype=float)
    if array.ndim != 2 or array.shape[1] != 3:
        raise ValueError(f"{name} must be an (M, 3) array, got shape {array.shape}")
    if rows is not None and array.shape[0] != rows:
        raise ValueError(f"{name} must have one row per contact ({rows}), got {array.shape[0]}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite")
    return array


def _vector(name: str, value) -> np.ndarray:
    array = np.asarray(value, dtype=float).reshape(-1)
    if array.shape != (3,):
        raise ValueError(f"{name} must be a 3-vector, got {np.shape(value)}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite")
    return array


def _unit_normals(normals, rows: int | None = None) -> np.ndarray:
    array = _points("normals", normals, rows)
    norms = np.linalg.norm(array, axis=1)
    if array.size and np.max(np.abs(norms - 1.0)) > _UNIT_TOL:
        raise ValueError(f"normals must be unit vectors, got lengths from {norms.min():.6g} to {norms.max():.6g}")
    # Exactly unit, so that every primitive's normal force is exactly 1.
    return array / norms[:, None] if array.size else array


def _friction(mu) -> float:
    value = float(mu)
    if not (math.isfinite(value) and value >= 0):
        raise ValueError(f"friction coefficient mu must be a finite number >= 0, got {mu}")
    return value


def _edges(edges) -> int:
    if isinstance(edges, bool) or int(edges) != edges or edges < 3:
        raise ValueError(f"edges must be an integer >= 3 (a pyramid round the normal), got {edges}")
    return int(edges)


def _helper_tangents(normals: np.ndarray) -> np.ndarray:
    """A unit tangent per normal from the world axis least aligned with it.

    Fixed to the world frame, so metrics built on it turn with the pyramid
    when the object turns; only used where nothing better is known.
    """
    axes = np.eye(3)[np.argmin(np.abs(normals), axis=1)]
    tangents = np.cross(normals, axes)
    return tangents / np.linalg.norm(tangents, axis=1, keepdims=True)


def _in_tangent_plane(tangents: np.ndarray, normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Tangents projected off the normals and normalised; and which are usable
    (not within ``_PARALLEL_SIN`` of the normal, nor zero)."""
    raw = np.linalg.norm(tangents, axis=1)
    projected = tangents - np.sum(tangents * normals, axis=1, keepdims=True) * normals
    length = np.linalg.norm(projected, axis=1)
    usable = length > _PARALLEL_SIN * raw
    unit = np.where(usable[:, None], projected / np.where(usable, length, 1.0)[:, None], 0.0)
    return unit, usable


def tangents_from_points(points, normals) -> np.ndarray:
    """First friction-edge directions along a contact sequence.

    The direction the sequence runs in at each contact (central differences,
    one-sided at the ends), projected into the contact's tangent plane: along
    a wrapped arm, the backbone's direction.  Where it is undefined (a single
    contact, coincident neighbours, a step along the normal) the world axis
    least aligned with the normal gives it.

    Parameters
    ----------
    points : (M, 3) float
        Contact points, cm, in sequence order (along the arm).
    normals : (M, 3) float
        Outward unit normals of the object there.

    Returns
    -------
    (M, 3) float
        Unit tangents, orthogonal to the normals.
    """
    points = _points("points", points)
    normals = _unit_normals(normals, len(points))
    if len(points) == 0:
        return np.zeros((0, 3))
    steps = np.zeros_like(points)
    if len(points) > 1:
        steps[1:-1] = points[2:] - points[:-2]
        steps[0] = points[1] - points[0]
        steps[-1] = points[-1] - points[-2]
    tangents, usable = _in_tangent_plane(steps, normals)
    tangents[~usable] = _helper_tangents(normals[~usable])
    return tangents


def friction_edges(normals, mu: float, edges: int = EDGES, tangents=None) -> np.ndarray:
    """Friction cones as pyramids of contact forces of unit normal force.

    Parameters
    ----------
    normals : (M, 3) float
        Outward unit normals of the object at the contacts.
    mu : float
        Coulomb friction coefficient, >= 0.
    edges : int
        Edges per pyramid, >= 3 (GraspIt: 8).
    tangents : (M, 3) float, optional
        Direction of each pyramid's first edge (projected into the tangent
        plane).  Default: the world axis least aligned with the normal, which
        does not turn with the object; `primitive_wrenches` defaults to the
        contact sequence's direction instead.

    Returns
    -------
    (M, edges, 3) float
        Force ``-n + mu (cos a t1 + sin a t2)``, ``a = 2 pi k / edges``: the
        force the arm applies to the object, normal component 1 (into the
        object), tangential ``mu``.
    """
    normals = _unit_normals(normals)
    mu = _friction(mu)
    edges = _edges(edges)
    if tangents is None:
        t1 = _helper_tangents(normals) if len(normals) else np.zeros((0, 3))
    else:
        t1, usable = _in_tangent_plane(_points("tangents", tangents, len(normals)), normals)
        if not np.all(usable):
            raise ValueError(f"tangents must not be zero or parallel to the normal (contact {np.argmin(usable)})")
    t2 = np.cross(normals, t1)
    angles = 2.0 * np.pi * np.arange(edges) / edges
    tangential = np.cos(angles)[None, :, None] * t1[:, None, :] + np.sin(angles)[None, :, None] * t2[:, None, :]
    return -normals[:, None, :] + mu * tangential


def characteristic_length(vertices, centre) -> float:
    """GraspIt's torque scale: the largest distance from the centre of mass
    to the object's vertices.

    Parameters
    ----------
    vertices : (N, 3) float
        Object vertices, cm (or contact points, for a lower bound).
    centre : (3,) float
        Centre of mass, cm.

    Returns
    -------
    float
        cm, > 0.
    """
    vertices = _points("vertices", vertices)
    centre = _vector("centre", centre)
    if len(vertices) == 0:
        raise ValueError("characteristic_length needs at least one vertex")
    length = float(np.max(np.linalg.norm(vertices - centre, axis=1)))
    if not length > 0:
        raise ValueError("characteristic_length: every vertex is at the centre of mass")
    return length


def primitive_wrenches(
    points, normals, centre, mu: float, length: float, edges: int = EDGES, tangents=None
) -> np.ndarray:
    """The wrenches of the friction pyramids' edges on the object.

    Parameters
    ----------
    points : (M, 3) float
        Contact points on the object's surface, cm, in sequence order.
    normals : (M, 3) float
        Outward unit normals there.
    centre : (3,) float
        Centre of mass, cm: the torques' reference point.
    mu : float
        Friction coefficient, >= 0.
    length : float
        Characteristic length, cm, > 0 (`characteristic_length`).
    edges : int
        Edges per pyramid.
    tangents : (M, 3) float, optional
        First edge directions; default `tangents_from_points`.

    Returns
    -------
    (M, edges, 6) float
        ``[force, torque / length]`` per edge, dimensionless: force of unit
        normal component, torque ``(p - centre) x force`` about the centre of
        mass divided by ``length``.  ``reshape(-1, 6)`` gives the L1 GWS's
        points.
    """
    points = _points("points", points)
    normals = _unit_normals(normals, len(points))
    centre = _vector("centre", centre)
    scale = float(length)
    if not (math.isfinite(scale) and scale > 0):
        raise ValueError(f"characteristic length must be a positive number (cm), got {length}")
    if tangents is None:
        tangents = tangents_from_points(points, normals)
    forces = friction_edges(normals, mu, edges, tangents)
    torques = np.cross((points - centre)[:, None, :], forces) / scale
    return np.concatenate([forces, torques], axis=2)


def _hull(wrenches: np.ndarray) -> ConvexHull | None:
    """qhull's hull of a full-dimensional set, or None if qhull gives up.

    First "Qx Q12": exact pre-merges (scipy's default in 5-D and up), and
    wide merges allowed: the pyramids of neighbouring contacts along an arc
    are nearly parallel, and qhull otherwise stops on a duplicated ridge now
    and then (seen on a 127-degree arc of 51 contacts, and not on every run:
    qhull's random state carries over between calls).  Then "QJ", GraspIt's
    joggled input, which always gives a simplicial hull but moves epsilon by
    up to ~1e-9, so it is only the fallback.  Never "Qbb": scipy then rescales
    the input in place and returns facets in the rescaled coordinates.
    """
    for options in ("Qx Q12", "QJ"):
        try:
            return ConvexHull(wrenches.copy(), qhull_options=options)
        except RuntimeError:  # scipy.spatial.QhullError is a RuntimeError
            continue
    return None


def epsilon_volume(wrenches) -> tuple[float, float]:
    """Ferrari-Canny epsilon and volume of the convex hull of a wrench set.

    Parameters
    ----------
    wrenches : (N, 6) float
        Points of the wrench space (dimensionless).

    Returns
    -------
    epsilon : float
        Radius of the largest origin-centred ball inside the hull: the
        distance from the origin to the nearest facet; 0 when the origin is
        outside, on the boundary, or within `FORCE_CLOSURE_TOL` of it.
    volume : float
        The hull's 6-D volume; 0 for a set that spans less than 6 dimensions.
    """
    wrenches = np.asarray(wrenches, dtype=float)
    if wrenches.ndim != 2 or wrenches.shape[1] != 6:
        raise ValueError(f"wrenches must be an (N, 6) array, got shape {wrenches.shape}")
    if not np.all(np.isfinite(wrenches)):
        raise ValueError("wrenches must be finite")
    if len(wrenches) < 7:
        return 0.0, 0.0  # fewer than a 6-simplex's vertices: flat
    # Flat sets (mu = 0, one contact, wrenches in a subspace) would make qhull
    # fail or, worse, joggle them into a sliver with a meaningless epsilon.
    singular = np.linalg.svd(wrenches - wrenches.mean(axis=0), compute_uv=False)
    if singular[-1] <= _RANK_TOL * max(singular[0], 1.0):
        return 0.0, 0.0
    hull = _hull(wrenches)
    if hull is None:
        return 0.0, 0.0
    # Facets n.x + b <= 0 inside, |n| = 1: -b is the origin's distance to each.
    nearest = float(np.min(-hull.equations[:, -1]))
    epsilon = nearest if nearest > FORCE_CLOSURE_TOL else 0.0
    return epsilon, float(hull.volume)


def load_margin(
    points,
    normals,
    centre,
    mu: float,
    gravity=(0.0, 0.0, -1.0),
    load=None,
    edges: int = EDGES,
    tangents=None,
) -> float:
    """How many times a load the contacts hold per unit of total normal force.

    The linear program: primitive-wrench coefficients ``c >= 0`` (each
    primitive has normal force 1, so ``c`` are normal forces) and a multiple
    ``t >= 0`` of the load; maximise ``t`` subject to ``sum_j c_j w_j + t L =
    0`` (all six components: the contacts cancel ``t`` loads) and ``sum_j c_j
    <= 1`` (total normal force at most 1, in the load's unit).  ``t`` is then
    dimensionless: with a squeeze of total normal force ``N`` the grasp holds
    ``t N`` of that load.

    The budget bounds the LP for any non-zero load: ``t |L| = |sum c_j w_j|
    <= max_j |w_j|``; that bound is given to the solver as ``t``'s upper
    bound, so it never reports an unbounded problem.  A zero load (nothing to
    hold) is rejected.  ``t = 0`` is always feasible (no force, no load), so 0
    means the contacts cannot oppose the load at all; values within the
    solver's tolerance of 0 (1e-9) are returned as 0.

    Parameters
    ----------
    points : (M, 3) float
        Contact points, cm, in sequence order.
    normals : (M, 3) float
        Outward unit normals there.
    centre : (3,) float
        Centre of mass, cm.
    mu : float
        Friction coefficient, >= 0.
    gravity : (3,) float
        Direction of gravity (normalised); the default load is the object's
        weight: force along it, no torque about the centre of mass.
    load : (6,) float, optional
        Any other load wrench ``[force, torque about the centre in cm x
        force]``, in place of the weight.
    edges : int
        Edges per friction pyramid.
    tangents : (M, 3) float, optional
        First edge directions; default `tangents_from_points`.

    Returns
    -------
    float
        ``t``, >= 0; 0 with no contacts.
    """
    points = _points("points", points)
    normals = _unit_normals(normals, len(points))
    centre = _vector("centre", centre)
    mu = _friction(mu)
    edges = _edges(edges)
    wrench = _load_wrench(gravity, load)
    if len(points) == 0:
        return 0.0
    # Torques in cm x force, unscaled: the load's torque is in those units and
    # the equalities do not care about a common row scale.
    primitives = primitive_wrenches(points, normals, centre, mu, 1.0, edges, tangents).reshape(-1, 6)
    return _load_margin_lp(primitives, wrench)


def _load_wrench(gravity, load) -> np.ndarray:
    if load is not None:
        wrench = np.asarray(load, dtype=float).reshape(-1)
        if wrench.shape != (6,) or not np.all(np.isfinite(wrench)):
            raise ValueError(f"load must be a finite 6-vector [force, torque], got {np.shape(load)}")
        if not np.linalg.norm(wrench) > 0:
            raise ValueError("load must not be the zero wrench")
        return wrench
    direction = _vector("gravity", gravity)
    norm = float(np.linalg.norm(direction))
    if not norm > 0:
        raise ValueError("gravity must not be the zero vector")
    return np.concatenate([direction / norm, np.zeros(3)])


def _load_margin_lp(primitives: np.ndarray, load: np.ndarray) -> float:
    """``max t`` over ``c >= 0, sum c <= 1, primitives.T c + t load = 0``."""
    count = len(primitives)
    cost = np.zeros(count + 1)
    cost[-1] = -1.0
    a_eq = np.hstack([primitives.T, load[:, None]])
    a_ub = np.concatenate([np.ones(count), [0.0]])[None, :]
    t_max = float(np.max(np.linalg.norm(primitives, axis=1))) / float(np.linalg.norm(load))
    bounds = [(0.0, None)] * count + [(0.0, t_max)]
    result = linprog(cost, A_ub=a_ub, b_ub=[1.0], A_eq=a_eq, b_eq=np.zeros(6), bounds=bounds, method="highs")
    if result.status != 0:
        # The LP is feasible (c = 0, t = 0) and bounded by construction; a
        # solver failure (iteration limit, numerical trouble) claims nothing.
        _log.warning("load margin LP failed (HiGHS status %d: %s); reporting 0", result.status, result.message)
        return 0.0
    margin = float(result.x[-1])
    return margin if margin > 1e-9 else 0.0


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
    mu = _friction(mu)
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
    force_closure : bool
        The contacts resist every wrench: ``epsilon > 0``.
    epsilon : float
        Ferrari-Canny epsilon of the L1 GWS, dimensionless (torques divided
        by the characteristic length); 0 without force closure.
    volume : float
        6-D volume of the L1 GWS, dimensionless.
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

    force_closure: bool
    epsilon: float
    volume: float
    load_margin: float
    capstan_ratio: float
    contact_length_cm: float
    contact_points: int

    def __post_init__(self) -> None:
        for name in ("epsilon", "volume", "load_margin", "capstan_ratio", "contact_length_cm"):
            value = float(getattr(self, name))
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"GraspQuality.{name} must be a finite number >= 0, got {getattr(self, name)}")
            object.__setattr__(self, name, value)
        count = self.contact_points
        if isinstance(count, bool) or int(count) != count or count < 0:
            raise ValueError(f"GraspQuality.contact_points must be an integer >= 0, got {count}")
        object.__setattr__(self, "contact_points", int(count))
        if bool(self.force_closure) != (self.epsilon > 0):
            raise ValueError("GraspQuality.force_closure must be true exactly when epsilon > 0")
        object.__setattr__(self, "force_closure", bool(self.force_closure))

    def to_dict(self) -> dict:
        """JSON-ready: the seven fields, plain bool, float and int."""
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
        distance from ``centre`` to a contact point
        (`characteristic_length`; pass it the mesh's vertices for GraspIt's
        convention).
    gravity : (3,) float
        Direction of gravity, for `load_margin`.
    wrap_angle : float
        Angle the arm wraps round the object, rad, for `capstan_ratio`.
    contact_length_cm : float
        Length of arm in contact, cm, passed through.
    edges : int
        Friction-pyramid edges per contact.
    max_contacts : int
        Contacts hulled at most, >= 2, chosen evenly along the sequence
        (`even_indices`); tangents and the load margin use all of them.

    Returns
    -------
    GraspQuality
        All zeros (and ``contact_points = 0``) without contacts: a grasp that
        touches nothing holds nothing.
    """
    points = _points("points", points)
    normals = _unit_normals(normals, len(points))
    centre = _vector("centre", centre)
    mu = _friction(mu)
    edges = _edges(edges)
    wrench = _load_wrench(gravity, None)
    if isinstance(max_contacts, bool) or int(max_contacts) != max_contacts or max_contacts < 2:
        raise ValueError(f"max_contacts must be an integer >= 2, got {max_contacts}")
    contact_length = float(contact_length_cm)
    if not (math.isfinite(contact_length) and contact_length >= 0):
        raise ValueError(f"contact_length_cm must be a finite number >= 0, got {contact_length_cm}")
    ratio = capstan_ratio(mu, wrap_angle)
    if length is None:
        reach = float(np.max(np.linalg.norm(points - centre, axis=1))) if len(points) else 0.0
        # Every contact at the centre has no lever arm: torques are 0 whatever
        # the scale, and the flat set gives zeros below.
        scale = reach if reach > 0 else 1.0
    else:
        scale = float(length)
        if not (math.isfinite(scale) and scale > 0):
            raise ValueError(f"characteristic length must be a positive number (cm), got {length}")
    if len(points) == 0:
        return GraspQuality(False, 0.0, 0.0, 0.0, 0.0, 0.0, 0)

    tangents = tangents_from_points(points, normals)
    primitives = primitive_wrenches(points, normals, centre, mu, scale, edges, tangents)
    hulled = primitives[even_indices(len(points), int(max_contacts))]
    epsilon, volume = epsilon_volume(hulled.reshape(-1, 6))
    # The LP is cheap (6 rows), so it sees every contact.  The weight has no
    # torque, so dividing the torque rows by the length changes nothing.
    margin = _load_margin_lp(primitives.reshape(-1, 6), wrench)
    return GraspQuality(epsilon > 0, epsilon, volume, margin, ratio, contact_length, len(points))
