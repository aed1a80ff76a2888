"""Is the object where, and of a size, the arm can grasp?  Warnings with numbers and a fix.

Three cheap checks, each with a bound that cannot be wrong, run before the cuts and
reported in the result's ``warnings`` (and by the CLI on stderr), and one on the cuts:

- **size**: every cut through the grasp point lies within ``far``, the largest distance
  from the point to a vertex, so when ``far + (w/2 - delta)`` is below the smallest radius
  the arm wraps (:func:`circle.wrappable_radii`), no cut can be grasped; every cut of a
  closed mesh holds the disc of radius ``inner`` (the point's distance to the surface), so
  when ``inner + (w/2 - delta)`` is above the largest, none can either.  Either way the
  warning says which other unit would make the mesh graspable, if one does ("pass --units m");
- **base**: the arm's base point (0, 0, 0) inside the object or within ``w/2`` of its surface
  (for a mesh that is not closed, where inside cannot be told, inside its convex hull);
- **reach**: the grasp point farther from the base than the arm's total length; when the
  object is also larger than the arm wraps and a smaller unit would make it fit, the warning
  says how tall it is and which unit ("pass --units mm");
- **cuts** (:func:`cut_size_warning`, once the cuts are made): every cut's bounding circle
  larger than any circle the arm wraps, where the bounds above could not tell (a cube's cuts
  through its centre are 1.41 times its inner radius or more).

With a world, :mod:`worldcheck`'s warnings on the support and the obstacles follow them.

:data:`OCTARM_AT` is a placement for the OctArm (``--at 30 37.5 60``): objects of graspable
size whose grasp point is put there have grasps with the default options.
"""

from __future__ import annotations

import math

import numpy as np
import trimesh

from ..core.circle import model_radii
from ..core.limits import MAX_SCALE, MIN_SCALE
from ..core.options import GraspOptions
from ..core.robot import Robot, octarm
from .loading import UNIT_NAMES, UNITS, GraspObject
from .worldcheck import obstacle_warnings, support_warnings

#: cm: where to put a graspable object's grasp point for the OctArm (``--at 30 37.5 60``).  Tried
#: with the default options (256 planes, wrap at least a = 0.7) on eight objects in metres centred
#: at their centre of mass: upright cylinders of radius 10, 12 and 14 cm, 30 cm tall, one tilted by
#: 0.585 rad, spheres of radius 10 and 14 cm, a capsule (radius 11 cm) and a disc (radius 13 cm,
#: 4 cm thick): every one has force-closed grasps here (best epsilon 0.14 to 0.34).  At the centre
#: of the paper's Table I circles, (45, 37.5, 60), every one has grasps too, but the upright
#: cylinders' and the capsule's best hold far worse (epsilon 0.0004 at most).
OCTARM_AT = (30.0, 37.5, 60.0)


def _fmt(value: float) -> str:
    """A length for a message: 3 significant digits below 100, whole numbers above."""
    if abs(value) >= 100:
        return f"{value:.0f}"
    return f"{value:.3g}" if abs(value) >= 1e-3 else f"{value:.2e}"


def _placement_fix(robot: Robot) -> str:
    fix = "move it with --at X Y Z (where its grasp point goes, cm) or --translate X Y Z"
    if robot.sections == octarm().sections:
        fix += f" (for the OctArm, --at {' '.join(f'{v:g}' for v in OCTARM_AT)} suits objects it can wrap)"
    return fix


def _inner_radius(obj: GraspObject) -> float:
    """Distance (cm) from the grasp point to the surface when the point is inside a closed
    mesh, else 0: every cut through the point holds a disc of this radius."""
    mesh = obj.mesh
    if not (mesh.is_watertight and mesh.contains(obj.point[None])[0]):
        return 0.0
    return float(trimesh.proximity.closest_point(mesh, obj.point[None])[1][0])


def _limits(robot: Robot, wrap: float, rule: str) -> tuple[float, int, float, int] | None:
    """The smallest object circle the arm wraps (cm) and its model, the largest and its model;
    None when no model suits any circle."""
    ranges = model_radii(robot, wrap, rule)
    if not ranges:
        return None
    low_model = min(ranges, key=lambda k: ranges[k][0])
    high_model = max(ranges, key=lambda k: ranges[k][1])
    return ranges[low_model][0], low_model, ranges[high_model][1], high_model


def _unit_hint(
    obj: GraspObject, far: float, inner: float, grow: float, radii: tuple[float, float], exact: bool = True
) -> str:
    """ "if it is in metres, pass --units m" for the nearest other unit that brings some cut into
    ``radii`` (cm) and not every cut above it; else the scale (:func:`_scale_hint`, ``exact`` as
    there); "" when none does."""
    # the file's own numbers: along its own axes (the placed mesh turned back by the pose's
    # rotation), in its units, before the scale
    own = np.ptp(np.asarray(obj.mesh.vertices) @ obj.rotation, axis=0)
    size = " x ".join(_fmt(v) for v in own / 10.0 ** UNITS[obj.units] / obj.scale)
    scaled = f", before the scale {obj.scale:g}" if obj.scale != 1.0 else ""
    said = f"the mesh measures {size} (x, y, z, read as {obj.units}{scaled})"
    for unit in sorted(UNITS, key=lambda u: abs(UNITS[u] - UNITS[obj.units])):
        factor = 10.0 ** (UNITS[unit] - UNITS[obj.units])
        if unit != obj.units and far * factor + grow >= radii[0] and inner * factor + grow <= radii[1]:
            return f"{said}: if it is in {UNIT_NAMES[unit]}, pass --units {unit}"
    hint = _scale_hint(obj, far, inner, grow, radii, exact)
    return f"{said}, and in no other unit ({', '.join(UNITS)}) would it fit{hint}"


def _scale_hint(
    obj: GraspObject, far: float, inner: float, grow: float, radii: tuple[float, float], exact: bool = True
) -> str:
    """ "; --scale 2.47 or more would let its cuts reach that circle": the scale (the present one
    times the factor, 3 digits, rounded away from the limit) at which the size ``far`` (cm) grown by
    ``grow`` reaches the smallest circle ``radii[0]``, or ``inner`` fits in the largest ``radii[1]``;
    "" when it is neither too small nor too large, or the scale would leave the allowed range.
    ``exact`` False: ``inner`` is only a lower bound on the cuts' circles (the disc every cut holds,
    before the cuts): the scale it gives is needed, not enough, and the one at which ``far``, an upper
    bound on every cut's circle, fits is said too (a 3 m cube's disc fits at 0.406, its cuts at 0.287)."""
    if far + grow < radii[0] and far > 0:
        bound, more = obj.scale * (radii[0] - grow) / far, True
    elif inner + grow > radii[1] and inner > 0 and radii[1] > grow:
        bound, more = obj.scale * (radii[1] - grow) / inner, False
    else:
        return ""
    scale = _rounded(bound, up=more or not exact)
    if not MIN_SCALE <= scale <= MAX_SCALE:
        return ""
    if more:
        return f"; --scale {scale:g} or more would let its cuts reach that circle"
    if exact:
        return f"; --scale {scale:g} or less would let its cuts fit in that circle"
    every = _rounded(obj.scale * (radii[1] - grow) / far, up=False)
    enough = f", and at {every:g} or less every cut fits" if MIN_SCALE <= every <= MAX_SCALE else ""
    return f"; --scale {scale:g} or less is needed for a cut to fit in that circle{enough}"


def _rounded(value: float, up: bool) -> float:
    """``value`` to 3 significant digits, rounded up or down."""
    digits = 2 - math.floor(math.log10(value))
    return (math.ceil if up else math.floor)(value * 10.0**digits) / 10.0**digits


def size_warning(
    obj: GraspObject, robot: Robot, wrap: float = GraspOptions.wrap, rule: str = GraspOptions.wrap_rule
) -> str | None:
    """A warning when no cut through the grasp point can suit any model (see the module
    docstring), with the numbers and the unit that would fix it; None otherwise."""
    limits = _limits(robot, wrap, rule)
    if limits is None:
        return f"no grasping model suits any circle at wrap a = {wrap:g}: lower --wrap"
    grow = robot.width / 2 - robot.delta
    r_min, low_model, r_max, high_model = limits
    far = float(np.max(np.linalg.norm(obj.mesh.vertices - obj.point, axis=1)))
    too_small = far + grow < r_min
    # a disc of radius inner fits within every extent: measured where it can matter, here (too
    # large) or in a larger unit the hint may name (a 10 cm cube read as metres is too large)
    inner = _inner_radius(obj) if too_small or float(np.min(obj.mesh.extents)) / 2 + grow > r_max else 0.0
    if too_small:
        said = (
            f"{obj.name} is too small for this arm: every cut through its grasp point fits in a circle of "
            f"radius {_fmt(far)} cm ({_fmt(far + grow)} cm grown by w/2 - delta), below the smallest object "
            f"circle it wraps, {r_min:.2f} cm (Model {low_model}, wrap a = {wrap:g})"
        )
    elif inner + grow > r_max:
        said = (
            f"{obj.name} is too large for this arm: every cut through its grasp point holds a disc of radius "
            f"{_fmt(inner)} cm ({_fmt(inner + grow)} cm grown by w/2 - delta), above the largest object circle "
            f"it wraps, {r_max:.2f} cm (Model {high_model}, wrap a = {wrap:g})"
        )
    else:
        return None
    # before the cuts the disc is a lower bound on their circles (exact only when too small: far is exact)
    return f"{said}; {_unit_hint(obj, far, inner, grow, (r_min, r_max), exact=too_small)}"


def base_warning(obj: GraspObject, robot: Robot) -> str | None:
    """A warning when the arm's base point (0, 0, 0) is inside the object or within ``w/2`` of
    its surface, or, for a mesh that is not closed, inside its convex hull; None otherwise."""
    mesh, half = obj.mesh, robot.width / 2
    lo, hi = mesh.bounds
    if np.linalg.norm(np.clip(np.zeros(3), lo, hi)) > half:
        return None  # the bounding box is already farther than w/2
    origin = np.zeros((1, 3))
    gap = float(trimesh.proximity.closest_point(mesh, origin)[1][0])
    if mesh.is_watertight and mesh.contains(origin)[0]:
        where = "is inside it"
    elif gap < half:
        where = f"is {gap:.2f} cm from its surface, less than w/2 = {half:g} cm"
    elif not mesh.is_watertight and mesh.convex_hull.contains(origin)[0]:
        # inside cannot be told for a mesh that is not closed (trimesh's contains needs it): its hull can
        where = "is inside its convex hull (the mesh is not closed: whether inside the mesh itself cannot be told)"
    else:
        return None
    return f"{obj.name} overlaps the arm's base: the base point (0, 0, 0) {where}; {_placement_fix(robot)}"


def _smaller_unit_hint(obj: GraspObject, robot: Robot, wrap: float, rule: str) -> str:
    """ "it is 310 cm tall: ... if it is in millimetres, pass --units mm (31 cm tall)" when some
    cut may be larger than any circle the arm wraps and a smaller unit brings the object to a
    graspable size (:func:`size_warning`'s bounds); "" otherwise."""
    limits = _limits(robot, wrap, rule)
    if limits is None:
        return ""
    r_min, _, r_max, _ = limits
    grow = robot.width / 2 - robot.delta
    far = float(np.max(np.linalg.norm(obj.mesh.vertices - obj.point, axis=1)))
    if far + grow <= r_max:
        return ""  # its size is not what keeps it away
    inner = _inner_radius(obj)
    tall = float(obj.mesh.extents[2])
    for unit in sorted(UNITS, key=lambda u: abs(UNITS[u] - UNITS[obj.units])):
        factor = 10.0 ** (UNITS[unit] - UNITS[obj.units])
        if factor < 1 and far * factor + grow >= r_min and inner * factor + grow <= r_max:
            return (
                f"{obj.name} is {_fmt(tall)} cm tall as read (in {UNIT_NAMES[obj.units]}), and its cuts may be "
                f"larger than the largest circle the arm wraps, {r_max:.2f} cm: if it is in {UNIT_NAMES[unit]}, "
                f"pass --units {unit} (it is then {_fmt(tall * factor)} cm tall)"
            )
    return ""


def reach_warning(
    obj: GraspObject, robot: Robot, wrap: float = GraspOptions.wrap, rule: str = GraspOptions.wrap_rule
) -> str | None:
    """A warning when the grasp point is farther from the base than the arm's total length
    (with the unit that would make a too large object fit, if one does)."""
    distance = float(np.linalg.norm(obj.point))
    if distance <= robot.reach:
        return None
    said = (
        f"{obj.name}'s grasp point is {_fmt(distance)} cm from the arm's base, beyond the arm's total length "
        f"{robot.reach:g} cm; {_placement_fix(robot)}"
    )
    hint = _smaller_unit_hint(obj, robot, wrap, rule)
    return f"{said}; {hint}" if hint else said


def cut_size_warning(
    obj: GraspObject,
    robot: Robot,
    radius_range: tuple[float, float] | None,
    cuts: int,
    wrap: float = GraspOptions.wrap,
    rule: str = GraspOptions.wrap_rule,
    said: tuple[str, ...] = (),
) -> str | None:
    """A warning when every cut's bounding circle is larger than the largest circle the arm
    wraps, with the numbers and the unit that would fix it, unless :func:`size_warning` has
    said it already (its bounds hold before the cuts; a cube's cuts through its centre are
    1.41 times its inner radius or more, which they cannot see).

    Parameters
    ----------
    radius_range : (float, float) or None
        The smallest and largest bounding radius of the cuts, cm (``CutReport.radius_range``).
    cuts : int
        How many cuts they are (non-empty planes).
    said : tuple of str
        The object's warnings so far.

    Returns
    -------
    str or None
        None when some cut's circle is not above the largest, there is none, no model suits any circle, or
        a size warning is among ``said`` (:func:`size_warning` says those).
    """
    limits = _limits(robot, wrap, rule)
    if radius_range is None or limits is None or any(w.startswith(f"{obj.name} is too ") for w in said):
        return None
    grow = robot.width / 2 - robot.delta
    r_min, _, r_max, high_model = limits
    small, large = radius_range
    if small + grow <= r_max:
        return None
    text = (
        f"{obj.name} is too large for this arm: each of its {cuts} cuts through its grasp point has a bounding "
        f"circle of radius {_fmt(small)} cm or more ({_fmt(small + grow)} cm grown by w/2 - delta), above the "
        f"largest object circle it wraps, {r_max:.2f} cm (Model {high_model}, wrap a = {wrap:g})"
    )
    return f"{text}; {_unit_hint(obj, large, small, grow, (r_min, r_max))}"


def placement_warnings(
    obj: GraspObject, robot: Robot | None = None, wrap: float = GraspOptions.wrap, rule: str = GraspOptions.wrap_rule
) -> list[str]:
    """Every warning of the module docstring that applies, size first.

    Parameters
    ----------
    obj : GraspObject
    robot : Robot, optional
        The OctArm by default.
    wrap, rule : float, str
        The wrap coefficient ``a`` and its rule, as the grasp search uses them.

    Returns
    -------
    list of str
        One line each.
    """
    robot = octarm() if robot is None else robot
    found = [size_warning(obj, robot, wrap, rule), base_warning(obj, robot), reach_warning(obj, robot, wrap, rule)]
    return [w for w in found if w is not None] + support_warnings(obj, robot) + obstacle_warnings(obj)
