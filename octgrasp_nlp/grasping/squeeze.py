"""The least squeeze that holds a weight: exact friction cones, second-order cone programs.

A grasp's contact forces ``f = -n N + t`` (the arm on the object, at contact
samples along the arm: :mod:`contactset`) lie in their exact Coulomb cones
``|t| <= mu N``; the least squeeze is the least total normal force ``sum N``
with which they balance the object's weight ``W g``, force and torque about
its centre of mass (:func:`least_squeeze`).  The program is linear in W: it is
solved for 1 N.  Its optimum's support lies where the normals suit the load,
often inside a stretch of contact, where the arm passes an edge of a mesh and
the normal of the nearest point turns over a few mm: :func:`refined_squeeze`
finds it by column generation, pricing new samples with the program's dual.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..core.kinematics import cross
from .conic import ConicProgram
from .contactset import ContactSamples, ContactSet
from .rodstatics import M_PER_CM, skew


def force_basis(samples: ContactSamples) -> np.ndarray:
    """(k, 3, 3) float: per contact the columns ``-n, t1, t2``, so that ``f = D (N, a, b)``
    is the force of normal component N (into the object) and tangential ``(a, b)``;
    t1 along the backbone's tangent (off the normal), so that the frame turns with the grasp."""
    n, tangent = samples.normals, samples.tangents
    t1 = tangent - np.sum(tangent * n, axis=1, keepdims=True) * n
    length = np.linalg.norm(t1, axis=1)
    along = length > 1e-9
    t1 = t1 / np.maximum(length, 1e-12)[:, None]
    if not along.all():  # the tangent along the normal: any direction across it
        t1 = np.where(along[:, None], t1, cross(n, np.eye(3)[np.argmin(np.abs(n), axis=1)]))
    t1 /= np.linalg.norm(t1, axis=1, keepdims=True)
    return np.stack([-n, t1, cross(n, t1)], axis=2)


def balance(
    program: ConicProgram, samples: ContactSamples, basis: np.ndarray, centre: np.ndarray, mu: float,
    gravity: np.ndarray, weight_at: int | None = None,
) -> None:  # fmt: skip
    """The object's balance on the program's first 3k variables (N, a, b per contact, N) and
    their cones: ``sum f + W g = 0``, ``sum (q - c) x f = 0`` (the program's first six
    rows); W is 1 N, or the variable ``weight_at`` when given."""
    k = samples.count
    levers = skew((samples.points - centre) * M_PER_CM) @ basis  # (k, 3, 3): torque per unit (N, a, b)
    dense = np.vstack(
        [np.transpose(basis, (1, 0, 2)).reshape(3, 3 * k), np.transpose(levers, (1, 0, 2)).reshape(3, 3 * k)]
    )
    rows, cols = np.repeat(np.arange(6), 3 * k), np.tile(np.arange(3 * k), 6)
    if weight_at is None:
        program.equal(rows, cols, dense.ravel(), np.concatenate([-gravity, np.zeros(3)]))
    else:
        rows, cols = np.concatenate([rows, np.arange(3)]), np.concatenate([cols, np.full(3, weight_at)])
        program.equal(rows, cols, np.concatenate([dense.ravel(), gravity]), np.zeros(6))
    program.cones(np.arange(3 * k), np.arange(3 * k), np.tile([mu, 1.0, 1.0], k), np.zeros(3 * k), 3)
    if mu == 0:  # the cones (mu N, a, b) then only zero a and b: N >= 0 (a contact pushes) said outright
        program.at_most(np.arange(k), np.arange(0, 3 * k, 3), -np.ones(k), np.zeros(k))


@dataclass(frozen=True)
class Squeeze:
    """The least squeeze that holds 1 N of weight.

    Attributes
    ----------
    per_newton : float or None
        Total normal force per newton of weight, dimensionless; None: no squeeze holds it.
    forces : (k, 3) float
        The contact forces (the arm on the object) for 1 N, N.
    dual : (6,) float
        The balance's dual variables (force, torque rows), for pricing other contacts
        (:func:`improving`); NaN when none.
    ray : (6,) float or None
        When no squeeze holds it, the solver's certificate of that on the balance's rows
        (force, torque in N m): ``ray . w >= 0`` for the wrench w of every force in every cone,
        ``ray . (g, 0) > 0`` (checked by :func:`pyramids_excluded` before it is relied on);
        None otherwise.
    """

    per_newton: float | None
    forces: np.ndarray
    dual: np.ndarray
    ray: np.ndarray | None = None


#: :func:`pyramids_excluded` proves the load margin at most this (margin_lp reports under 1e-9 as 0).
EXCLUDED_MARGIN = 1e-10


def pyramids_excluded(squeeze: Squeeze, wrenches: np.ndarray, length_cm: float, gravity: np.ndarray) -> bool:
    """Whether the least squeeze's certificate of infeasibility (:attr:`Squeeze.ray`) proves
    that the friction pyramids inscribed in the same cones cannot hold the weight either: that
    their load margin (:func:`wrenchspace.margin_lp`) is 0, without solving it.

    Farkas: with ``y . p_j >= -e`` for every primitive wrench p_j and ``y . L = d > 0`` (L the
    load, ``(g, 0)``), any ``c >= 0, sum c <= 1, P^T c + t L = 0`` has ``t d <= e``: the margin is
    at most ``e / d``, here required under :data:`EXCLUDED_MARGIN`.  The pyramids lie in the
    cones, so a certificate of the cones holds for them up to round-off; a certificate that
    does not check (or none: the solver failed) proves nothing, and the caller solves the LP.

    Parameters
    ----------
    squeeze : Squeeze
        :func:`least_squeeze` of the contacts the pyramids are built on.
    wrenches : (m, 6) float
        The pyramids' primitive wrenches (:func:`wrenches.primitive_wrenches`: force, torque
        about the centre in cm over ``length_cm``).
    length_cm : float
        Their torques' characteristic length, cm.
    gravity : (3,) float
        The unit direction of the weight.
    """
    ray = squeeze.ray
    if ray is None or not np.all(np.isfinite(ray)) or len(wrenches) == 0:
        return False
    # the ray acts on torques in N m (cm x N / 100); the wrenches' torques are in cm x N / length
    y = np.concatenate([ray[:3], ray[3:] * (M_PER_CM * length_cm)])
    along = float(np.dot(y[:3], gravity)) / float(np.linalg.norm(gravity))
    worst = max(0.0, -float(np.min(wrenches @ y)))
    return along > 0 and worst < EXCLUDED_MARGIN * along


def least_squeeze(samples: ContactSamples, centre: np.ndarray, mu: float, gravity: np.ndarray) -> Squeeze:
    """The least total normal force that balances 1 N of weight along ``gravity`` (unit,
    base frame) about ``centre`` (cm), within exact cones of friction ``mu``, at these
    contacts."""
    k = samples.count
    if k == 0:
        return Squeeze(None, np.zeros((0, 3)), np.full(6, np.nan))
    basis = force_basis(samples)
    program = ConicProgram(3 * k)
    balance(program, samples, basis, centre, mu, np.asarray(gravity, float))
    cost = np.zeros(3 * k)
    cost[0::3] = 1.0
    answer = program.solve(cost)
    if answer.status != "solved":
        ray = answer.z[:6] if answer.status == "infeasible" else None
        return Squeeze(None, np.zeros((k, 3)), np.full(6, np.nan), ray)
    forces = np.einsum("kij,kj->ki", basis, answer.x.reshape(k, 3))
    return Squeeze(answer.value, forces, answer.z[:6])


def improving(samples: ContactSamples, dual: np.ndarray, centre: np.ndarray, mu: float) -> np.ndarray:
    """(k,) float: how much each contact's reduced cost leaves its dual cone, by the least
    squeeze's ``dual``: ``mu |(t1.v, t2.v)| - (1 - n.v)``, ``v = z_f + z_t x r`` (r in m).
    Positive: adding the contact lowers the squeeze; at most 0 at every contact of an
    optimum (0 where it carries force)."""
    v = dual[:3] + cross(dual[3:], (samples.points - centre) * M_PER_CM)
    along = np.sum(v * samples.normals, axis=1)
    across = np.linalg.norm(v - along[:, None] * samples.normals, axis=1)
    return mu * across - (1.0 - along)


#: Rounds of refinement of the least squeeze at most, and the relative gain of a round
#: below which it stops (:func:`refined_squeeze`).
REFINE_ROUNDS = 30
REFINE_GAIN = 1e-5
#: Neighbours this close (cm) are not split further.
REFINE_SPACING_CM = 0.05
#: Neighbours priced near improving across which the normal turns by more than this are split.
NORMAL_STEP_RAD = math.radians(1.0)
#: A contact carries the least squeeze when its normal force exceeds this share of the total.
CARRIES = 1e-6
#: A sample improves the squeeze when its price (:func:`improving`) exceeds this.
PRICE_TOL = 1e-7
#: Neighbours priced within this of improving get a sample between them.
PRICE_BAND = 0.02


def _may_improve(samples: ContactSamples, support: np.ndarray, price: np.ndarray) -> np.ndarray:
    """(k - 1,) bool: the pairs of neighbouring samples to split: those beside a contact that
    carries the squeeze (``support``, (k,) bool), and those priced within :data:`PRICE_BAND`
    of improving (``price``, :func:`improving`) across which the normal turns by over
    :data:`NORMAL_STEP_RAD` (an edge of a mesh: the forces that hold best often sit at
    one angle of the turn)."""
    theta = np.arccos(np.clip(np.sum(samples.normals[1:] * samples.normals[:-1], axis=1), -1.0, 1.0))
    near = np.maximum(price[1:], price[:-1]) > -PRICE_BAND
    return support[1:] | support[:-1] | (near & (theta > NORMAL_STEP_RAD))


def refined_squeeze(
    contact: ContactSet, centre: np.ndarray, mu: float, gravity: np.ndarray
) -> tuple[ContactSamples, ContactSamples, Squeeze]:
    """:func:`least_squeeze` over the whole contact, by column generation on its samples.

    An optimum's support lies where the normals suit the load, often inside a stretch,
    where the arm passes an edge of a mesh and the normal of the nearest point turns over
    a few mm: on an even grid the figure converges slowly (14-44 % from 64 to 128 samples
    a section on the bottle's grasps).  So the squeeze is solved on the initial samples;
    then, each round, the samples are priced with the answer's dual (:func:`improving`),
    the pairs of neighbours between which a sample might improve it
    (:func:`_may_improve`) get their midpoint, and the program is solved again over the
    contacts that carry the answer and those that improve it only (a small program, whose
    answer is that of every sample once none improves), until a round gains under
    :data:`REFINE_GAIN` or no pair may improve (or they lie :data:`REFINE_SPACING_CM` apart).

    Returns
    -------
    initial : ContactSamples
        The contact set's initial samples (:meth:`contactset.ContactSet.initial`).
    carrying : ContactSamples
        The contacts of the answer.
    Squeeze
        Its forces are the carrying contacts'.
    """
    initial = pool = active = contact.initial()
    squeeze = least_squeeze(active, centre, mu, gravity)
    for _ in range(REFINE_ROUNDS):
        if squeeze.per_newton is None:
            break
        normal = -np.sum(squeeze.forces * active.normals, axis=1)
        carrying = active.sigma[normal > CARRIES * squeeze.per_newton]
        pairs = _may_improve(pool, np.isin(pool.sigma, carrying), improving(pool, squeeze.dual, centre, mu))
        finer = contact.between(pool, pairs, REFINE_SPACING_CM)
        better = (improving(finer, squeeze.dual, centre, mu) > PRICE_TOL) & ~np.isin(finer.sigma, carrying)
        if finer.count == pool.count and not better.any():
            break
        pool = finer
        if not better.any():
            continue
        trial = ContactSamples.joined([active.subset(np.isin(active.sigma, carrying)), pool.subset(better)])
        answer = least_squeeze(trial, centre, mu, gravity)
        if answer.per_newton is None or answer.per_newton > squeeze.per_newton:
            break  # within the solver's tolerance: nothing better
        gain = (squeeze.per_newton - answer.per_newton) / squeeze.per_newton
        active, squeeze = trial, answer
        if gain < REFINE_GAIN:
            break
    if squeeze.per_newton is None:
        return initial, active.subset(np.zeros(active.count, dtype=bool)), Squeeze(None, np.zeros((0, 3)), squeeze.dual)
    normal = -np.sum(squeeze.forces * active.normals, axis=1)
    keep = normal > CARRIES * squeeze.per_newton
    return initial, active.subset(keep), Squeeze(squeeze.per_newton, squeeze.forces[keep], squeeze.dual)
