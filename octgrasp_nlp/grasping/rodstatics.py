"""Rod statics of the arm in its grasp shape: internal force and moments along the backbone.

The arm is a rod clamped at its base, held in its grasp shape (its
constant-curvature sections, :mod:`kinematics`) by its actuation.  Point loads
act on it where it touches the object (the reactions of the contact forces,
at the contact points on its surface) and its own weight acts along its
backbone (a section's ``mass_per_length_kg_m``, lumped at the samples).
The internal wrench at a cross-section, ``(n(s), m(s))``, is what the part
of the arm beyond it exerts on the part before it: the sum of the loads on
the distal part, and their moment about the backbone point ``r(s)``.  It is
zero beyond the tip and, from the tip down, satisfies at the samples

    n_j = n_{j+1} + F_j,        m_j = m_{j+1} + (r_{j+1} - r_j) x n_{j+1} + sum_i (q_i - r_j) x F_i,

``F_j`` the loads applied at sample j, ``q_i`` their points (the section's
cross-section at a sample takes the loads applied there).  The statics of a
cantilever are determinate: given the loads, the internal wrench is fixed,
and linear in them, so the arm's limits are linear and second-order cone
constraints on the contact forces (:mod:`holding`).

In the backbone frame at s (tangent t) the wrench splits into the axial
force ``n.t`` (tension > 0, compression < 0), the twist ``m.t`` and the
bending moment, the part of m across t; each is checked against its
section's limit (:class:`robot.Section`): ``|bending| <= max_bending_Nm``,
``|m.t| <= max_twist_Nm``, ``n.t <= max_tension_N``, ``-n.t <=
max_compression_N``.  The shear force is not limited.  Lengths are cm in the
package; here they are turned into m, so that moments are N m.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.kinematics import Frames, backbone_at, cross
from ..core.robot import LIMIT_FIELDS, STATICS_FIELDS, Robot
from ..objects.mass import GRAVITY_M_S2
from .conic import ConicProgram

#: The limits' names in answers, in :data:`robot.LIMIT_FIELDS`' order, and their units.
LIMIT_NAMES = ("bending", "twist", "tension", "compression")
LIMIT_UNITS = ("N m", "N m", "N", "N")
M_PER_CM = 0.01


@dataclass(frozen=True)
class ArmSamples:
    """Samples along the backbone, base to tip, at increasing arc lengths.

    Attributes
    ----------
    sigma : (m,) float
        Arc length from the arm's base, cm: from 0 to the tip, every section's base among them.
    points : (m, 3) float
        Backbone points, cm.
    tangents : (m, 3) float
        Unit tangents there.
    section : (m,) int
        The section (0-based) a sample belongs to (a junction: the section it begins; the
        tip: the last).
    arc_cm : (m,) float
        Arc length from that section's base, cm.
    weight_N : (m,) float
        The arm's own weight lumped at each sample (half of each neighbouring
        stretch's), N.
    limits : (m, 4) float
        The section's limits (:data:`LIMIT_NAMES`), inf where unlimited.
    """

    sigma: np.ndarray
    points: np.ndarray
    tangents: np.ndarray
    section: np.ndarray
    arc_cm: np.ndarray
    weight_N: np.ndarray
    limits: np.ndarray

    @property
    def count(self) -> int:
        return len(self.points)

    def cross_basis(self) -> np.ndarray:
        """(m, 2, 3) float: two unit vectors across each tangent (the bending moment's axes)."""
        t = self.tangents
        helper = np.eye(3)[np.argmin(np.abs(t), axis=1)]
        u = cross(t, helper)
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        return np.stack([u, cross(t, u)], axis=1)


def arm_limits(robot: Robot) -> dict:
    """The arm's limits as the answers give them: their source in words and each section's
    (:data:`robot.STATICS_FIELDS`; None: unlimited)."""
    return {
        "source": robot.limits_source,
        "sections": [{k: getattr(s, k) for k in STATICS_FIELDS} for s in robot.sections],
    }


def section_of(config: np.ndarray, sigma: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The section (0-based) and the arc length in it (cm) of arc lengths ``sigma`` from the
    arm's base (cm): a junction belongs to the section it begins, the tip to the last."""
    starts = np.concatenate([[0.0], np.cumsum(config[:, 1])[:-1]])
    section = np.clip(np.searchsorted(starts, sigma, side="right") - 1, 0, len(config) - 1)
    return section, np.clip(sigma - starts[section], 0.0, config[section, 1])


def arm_grid(config: np.ndarray, per_section: int) -> np.ndarray:
    """Arc lengths from the base (cm): each section's base and ``per_section - 1`` points after
    it, evenly, then the tip."""
    starts = np.concatenate([[0.0], np.cumsum(config[:, 1])])
    fractions = np.arange(per_section) / per_section
    return np.concatenate([starts[i] + fractions * s for i, s in enumerate(config[:, 1])] + [starts[-1:]])


def arm_samples(config: np.ndarray, robot: Robot, sigma: np.ndarray, frames: Frames | None = None) -> ArmSamples:
    """The backbone samples of a configuration at arc lengths ``sigma`` (see :class:`ArmSamples`).

    Parameters
    ----------
    config : (n, 3) float
    robot : Robot
        Its sections' limits and masses per length.
    sigma : (m,) float
        Increasing arc lengths from the base, cm, with every section's base (:func:`arm_grid`)
        and the tip among them.
    frames : Frames, optional
        :func:`kinematics.frames_from_config` of ``config``, when the caller has it.
    """
    config = np.asarray(config, dtype=float)
    sigma = np.asarray(sigma, dtype=float)
    section, arc = section_of(config, sigma)
    points, tangents = backbone_at(config, section, arc, frames)
    # the stretch from sample j to j + 1 is section[j]'s: half of its weight to each end
    stretch = np.diff(sigma) * M_PER_CM
    mass = np.array([s.mass_per_length_kg_m for s in robot.sections])[section[:-1]] * stretch
    weight = np.zeros(len(points))
    weight[:-1] += 0.5 * mass * GRAVITY_M_S2
    weight[1:] += 0.5 * mass * GRAVITY_M_S2
    table = np.array(
        [[np.inf if getattr(s, k) is None else getattr(s, k) for k in LIMIT_FIELDS] for s in robot.sections]
    )
    return ArmSamples(sigma, points, tangents, section, arc, weight, table[section])


def skew(v: np.ndarray) -> np.ndarray:
    """(..., 3, 3) cross-product matrices of (..., 3) vectors: ``skew(a) @ b = a x b``."""
    out = np.zeros(v.shape[:-1] + (3, 3))
    out[..., 0, 1], out[..., 0, 2], out[..., 1, 2] = -v[..., 2], v[..., 1], -v[..., 0]
    out[..., 1, 0], out[..., 2, 0], out[..., 2, 1] = v[..., 2], -v[..., 1], v[..., 0]
    return out


def internal_wrench(
    arm: ArmSamples, at: np.ndarray, points: np.ndarray, loads: np.ndarray, gravity: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The internal force and moment at every sample, from point loads and the arm's weight.

    Parameters
    ----------
    arm : ArmSamples
    at : (k,) int
        The sample each load acts at.
    points : (k, 3) float
        Where it acts, cm (on the arm's surface, beside its sample).
    loads : (k, 3) float
        The loads on the arm, N.
    gravity : (3,) float
        Unit direction of gravity.

    Returns
    -------
    force : (m, 3) float
        ``n_j``, N.
    moment : (m, 3) float
        ``m_j`` about the backbone point, N m.
    """
    applied = np.outer(arm.weight_N, gravity)
    np.add.at(applied, at, loads)
    torque = np.zeros((arm.count, 3))
    np.add.at(torque, at, cross((points - arm.points[at]) * M_PER_CM, loads))
    # n_j = sum_{l >= j} F_l;  m_j = sum_{l >= j} (r_l - r_j) x F_l + torque_l
    points_m = arm.points * M_PER_CM
    force = np.cumsum(applied[::-1], axis=0)[::-1]
    first = np.cumsum((cross(points_m, applied) + torque)[::-1], axis=0)[::-1]
    return force, first - cross(points_m, force)


def utilisation(arm: ArmSamples, force: np.ndarray, moment: np.ndarray) -> np.ndarray:
    """(m, 4) float: each limit's load over its value at every sample (0 where
    unlimited), in :data:`LIMIT_NAMES`' order; <= 1 within the limits."""
    axial = np.sum(force * arm.tangents, axis=1)
    twist = np.sum(moment * arm.tangents, axis=1)
    bending = np.linalg.norm(moment - twist[:, None] * arm.tangents, axis=1)
    demand = np.stack([bending, np.abs(twist), np.maximum(axial, 0.0), np.maximum(-axial, 0.0)], axis=1)
    return demand / arm.limits  # x / inf = 0


@dataclass(frozen=True)
class BindingLimit:
    """The limit nearest to (or past) its value, and where.

    Attributes
    ----------
    limit : str
        One of :data:`LIMIT_NAMES`, or ``"friction"`` (the contacts cannot
        hold the weight along gravity at any squeeze: no limit is reached), or
        ``"solver"`` (the payload program's solver stopped without an answer at
        every setting of :data:`conic.ATTEMPTS`: the payload is unknown, and
        taken as 0, which claims no limit).
    section : int or None
        1-based.
    s_cm : float or None
        Arc length from that section's base, cm.
    value, maximum : float or None
        The load there and the limit (N m or N, :attr:`unit`).
    unit : str or None
    """

    limit: str
    section: int | None = None
    s_cm: float | None = None
    value: float | None = None
    maximum: float | None = None
    unit: str | None = None

    def to_dict(self) -> dict:
        return {
            "limit": self.limit,
            "section": self.section,
            "s_cm": self.s_cm,
            "value": self.value,
            "max": self.maximum,
            "unit": self.unit,
        }

    def words(self) -> str:
        """The limit in words: ``"the bending moment of section 1 at s = 0.0 cm (15.6 N m)"``."""
        if self.limit == "friction":
            return "friction: the contacts cannot hold the weight along gravity at any squeeze"
        if self.limit == "solver":
            return (
                "its solver: Clarabel stopped without an answer at every setting (the payload is unknown, taken as 0)"
            )
        what = {"bending": "bending moment", "twist": "twisting moment"}.get(self.limit, self.limit)
        return f"the {what} of section {self.section} at s = {self.s_cm:.1f} cm ({self.maximum:g} {self.unit})"


def binding_limit(arm: ArmSamples, force: np.ndarray, moment: np.ndarray) -> BindingLimit | None:
    """The most used limit (:func:`utilisation`; the first from the base and in
    :data:`LIMIT_NAMES`' order among equals to 1e-6); None when nothing is limited."""
    use = utilisation(arm, force, moment)
    if not np.any(np.isfinite(arm.limits)):
        return None
    flat = np.round(use, 6).ravel()
    j, k = divmod(int(np.argmax(flat)), use.shape[1])
    value = float(use[j, k] * arm.limits[j, k])
    return BindingLimit(
        LIMIT_NAMES[k], int(arm.section[j]) + 1, float(arm.arc_cm[j]), value, float(arm.limits[j, k]), LIMIT_UNITS[k]
    )


def own_weight_wrench(arm: ArmSamples, gravity: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The internal wrench of the arm's own weight alone at every sample: (m, 3) force, N,
    and (m, 3) moment, N m (``m_j = sum_{l >= j} (r_l - r_j) x w_l g``)."""
    weight = np.outer(arm.weight_N, gravity)
    points_m = arm.points * M_PER_CM
    beyond = np.cumsum(weight[::-1], axis=0)[::-1]
    first = np.cumsum(cross(points_m, weight)[::-1], axis=0)[::-1]
    return beyond, first - cross(points_m, beyond)


def weight_interval(arm: ArmSamples, upto: int, centre: np.ndarray, gravity: np.ndarray) -> tuple[float, float]:
    """The weights W (N) the samples before ``upto`` (the first contact) allow within their
    limits: ``(lo, hi)``, ``lo > hi`` when none (the arm's own weight breaks a limit there),
    hi inf when nothing there limits it; W >= 0.  There the arm beyond and the object it
    holds are one body: the internal wrench is the object's weight W at its centre of mass
    ``centre`` (cm) and the arm's own weight beyond, whatever the contact forces, so each
    limit is linear or quadratic in W."""
    lo, hi = 0.0, np.inf
    if upto <= 0:
        return lo, hi
    own_f, own_m = (part[:upto] for part in own_weight_wrench(arm, gravity))
    per_m = cross((centre - arm.points[:upto]) * M_PER_CM, gravity)
    t, limits = arm.tangents[:upto], arm.limits[:upto]
    per_mt, own_mt = np.einsum("ij,ij->i", per_m, t), np.einsum("ij,ij->i", own_m, t)
    per_ft, own_ft = t @ gravity, np.einsum("ij,ij->i", own_f, t)
    # every linear limit at once: slope W + offset <= limit (twist both ways, tension, compression)
    slope = np.concatenate([per_mt, -per_mt, per_ft, -per_ft])
    room = np.concatenate([limits[:, 1], limits[:, 1], limits[:, 2], limits[:, 3]]) - np.concatenate(
        [own_mt, -own_mt, own_ft, -own_ft]
    )
    if np.any((slope == 0) & (room < 0)):
        return 1.0, 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        bound = room / slope
    hi = min(hi, float(np.min(bound[slope > 0], initial=np.inf)))
    lo = max(lo, float(np.max(bound[slope < 0], initial=-np.inf)))
    # bending: |u W + v| <= M, u and v the parts across the tangent: a W^2 + b W + c <= 0
    finite = np.isfinite(limits[:, 0])
    u = (per_m - per_mt[:, None] * t)[finite]
    v = (own_m - own_mt[:, None] * t)[finite]
    qa, qb = np.einsum("ij,ij->i", u, u), 2 * np.einsum("ij,ij->i", u, v)
    qc = np.einsum("ij,ij->i", v, v) - limits[finite, 0] ** 2
    flat = qa <= 1e-300  # no lever on W: the own weight alone decides
    disc = qb * qb - 4 * qa * qc
    if np.any(flat & (qc > 0)) or np.any(~flat & (disc < 0)):
        return 1.0, 0.0
    a2, root = qa[~flat], np.sqrt(disc[~flat])
    lo = max(lo, float(np.max((-qb[~flat] - root) / (2 * a2), initial=-np.inf)))
    hi = min(hi, float(np.min((-qb[~flat] + root) / (2 * a2), initial=np.inf)))
    return lo, hi


def node_count(at: np.ndarray) -> int:
    """How many load nodes :func:`add_statics` adds (six variables each): the samples loaded."""
    return len(np.unique(at))


def add_statics(
    program: ConicProgram, arm: ArmSamples, at: np.ndarray, points: np.ndarray, loads: np.ndarray, first: int,
    gravity: np.ndarray, start: int = 0,
) -> bool:  # fmt: skip
    """Add the arm's limits at its samples from ``start`` on to a program whose contact
    loads on the arm are linear in its variables.

    The internal wrench splits into the own weight's (:func:`own_weight_wrench`: constants)
    and the contact loads' ``(n~, m~)``.  The latter changes only at the loaded samples (the
    nodes): the program's variables ``first .. first + 6 K`` are ``(n~, m~)`` at the K nodes,
    tied by ``n~_a = n~_b + sum F_i``, ``m~_a = m~_b + (r_b - r_a) x n~_b + sum (q_i - r_a) x
    F_i`` (node b the next, beyond the last zero), and a sample j with next node J has
    ``n_j = n~_J + B_j``, ``m_j = m~_J + (r_J - r_j) x n~_J + O_j``: each limit a sparse row.

    Parameters
    ----------
    program : ConicProgram
    arm : ArmSamples
    at : (k,) int
        The sample each contact load acts at (all >= ``start``).
    points : (k, 3) float
        Where, cm.
    loads : (k, 3, 3) float
        The load on the arm at contact i is ``loads[i] @ x[3i : 3i + 3]`` (N): the
        contact forces' variables come first in the program.
    gravity : (3,) float
        Unit direction of gravity (of the arm's own weight).
    start : int
        The first sample checked (those before the first contact have a closed form:
        :func:`weight_interval`).

    Returns
    -------
    bool
        False when the arm's own weight alone breaks a limit beyond the last contact
        (nothing can relieve it there): the program is then infeasible.
    """
    at = np.asarray(at)
    nodes = np.unique(at)
    count = len(nodes)
    var_n = first + 6 * np.arange(count)[:, None] + np.arange(3)  # (K, 3)
    var_m = var_n + 3
    program.equal(*_node_rows(arm, at, points, loads, nodes, var_n, var_m), np.zeros(6 * count))
    own = arm.points * M_PER_CM
    beyond, own_moment = own_weight_wrench(arm, gravity)
    samples = np.arange(start, arm.count)
    nxt = np.searchsorted(nodes, samples)  # the next node, count beyond the last
    free = nxt >= count
    if np.any(utilisation(arm, beyond, own_moment)[samples[free]] > 1 + 1e-9):
        return False
    loaded, j = nxt[~free], samples[~free]
    lever = skew(own[nodes[loaded]] - own[j])  # (s, 3, 3): m_j gets (r_J - r_j) x n~_J
    add_limits(program, arm, j, var_n[loaded], var_m[loaded], lever, beyond[j], own_moment[j])
    return True


def _node_rows(
    arm: ArmSamples, at: np.ndarray, points: np.ndarray, loads: np.ndarray, nodes: np.ndarray, var_n: np.ndarray,
    var_m: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """The (rows, columns, values) of the node recursion's equalities (:func:`add_statics`):
    ``n~_a - n~_b - sum F_i = 0`` (rows 0 .. 3K), ``m~_a - m~_b - (r_b - r_a) x n~_b -
    sum (q_i - r_a) x F_i = 0`` (rows 3K .. 6K)."""
    count = len(nodes)
    own = arm.points * M_PER_CM
    node_of = np.searchsorted(nodes, at)  # each contact's node
    contact_vars = np.broadcast_to((3 * np.arange(len(at))[:, None] + np.arange(3))[:, None, :], (len(at), 3, 3))
    force_row = 3 * np.arange(count)[:, None] + np.arange(3)
    moment_row = force_row + 3 * count
    step = skew(own[nodes[1:]] - own[nodes[:-1]])  # (K - 1, 3, 3)
    torque = skew(points * M_PER_CM - own[at]) @ loads  # (k, 3, 3)

    def rows_of(r: np.ndarray) -> np.ndarray:
        return np.broadcast_to(r[:, :, None], r.shape + (3,))

    parts = (
        (force_row, var_n, np.ones((count, 3))),
        (force_row[:-1], var_n[1:], -np.ones((count - 1, 3))),
        (rows_of(force_row[node_of]), contact_vars, -loads),
        (moment_row, var_m, np.ones((count, 3))),
        (moment_row[:-1], var_m[1:], -np.ones((count - 1, 3))),
        (rows_of(moment_row[:-1]), np.broadcast_to(var_n[1:][:, None, :], (count - 1, 3, 3)), -step),
        (rows_of(moment_row[node_of]), contact_vars, -torque),
    )
    rows, cols, vals = (np.concatenate([np.ravel(part[i]) for part in parts]) for i in range(3))
    return rows, cols, vals


def add_limits(
    program: ConicProgram, arm: ArmSamples, samples: np.ndarray, var_n: np.ndarray, var_m: np.ndarray,
    lever: np.ndarray, force0: np.ndarray, moment0: np.ndarray,
) -> None:  # fmt: skip
    """The finite limits at ``samples`` as constraints on their internal wrench
    ``n_j = n~ + force0_j``, ``m_j = m~ + lever_j n~ + moment0_j``, where ``n~`` and ``m~``
    are the program's variables ``var_n[j]`` and ``var_m[j]`` ((s, 3) int; N, N m), lever
    (s, 3, 3) and the constants (s, 3)."""
    t, limits = arm.tangents[samples], arm.limits[samples]

    def row(vectors: np.ndarray, moment: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Columns, values and constants of ``vectors[j] . n_j`` (or ``. m_j``), (s, 3 or 6)."""
        if not moment:
            return var_n, vectors, np.sum(vectors * force0, axis=1)
        through = np.einsum("sij,si->sj", lever, vectors)  # vectors . (lever n~) = (lever^T vectors) . n~
        return np.hstack([var_m, var_n]), np.hstack([vectors, through]), np.sum(vectors * moment0, axis=1)

    for column, moment, sign in ((1, True, 1.0), (1, True, -1.0), (2, False, 1.0), (3, False, -1.0)):
        keep = np.nonzero(np.isfinite(limits[:, column]))[0]
        if len(keep):  # sign t_j . w_j <= limit
            cols, vals, const = row(t, moment)
            width = cols.shape[1]
            rows = np.repeat(np.arange(len(keep)), width)
            program.at_most(
                rows, cols[keep].ravel(), sign * vals[keep].ravel(), limits[keep, column] - sign * const[keep]
            )
    keep = np.nonzero(np.isfinite(limits[:, 0]))[0]
    if len(keep):  # (M, b1 . m_j, b2 . m_j) in the cone: the bending moment within M
        basis = arm.cross_basis()[samples]  # (s, 2, 3): the bending moment's axes
        cone = 3 * np.arange(len(keep))
        g = np.zeros(3 * len(keep))
        g[cone] = limits[keep, 0]
        rows_all, cols_all, vals_all = [], [], []
        for axis in range(2):
            cols, vals, const = row(basis[:, axis], True)
            rows_all.append(np.repeat(cone + 1 + axis, cols.shape[1]))
            cols_all.append(cols[keep].ravel())
            vals_all.append(vals[keep].ravel())
            g[cone + 1 + axis] = const[keep]
        program.cones(np.concatenate(rows_all), np.concatenate(cols_all), np.concatenate(vals_all), g, 3)
