"""The payload: the largest weight a grasp holds within its friction cones and the arm's limits.

A second-order cone program (:func:`payload`): the contact forces ``(N, a, b)``
per contact sample and the weight W are its variables; the object's balance
and the cones are :func:`squeeze.balance`'s; the arm's internal wrench at
every backbone sample from the first contact on is tied to the contact
forces' reactions and the arm's own weight by :func:`rodstatics.add_statics`
(six equalities a sample) and held to every section's limits; before the
first contact the arm beyond and the object are one body, and the limits
there bound W in closed form (:func:`rodstatics.weight_interval`).  The
actuation is what supplies the internal wrench; the moment that bends the arm
into its grasp shape against its own stiffness is not counted (the robot file
gives no stiffness).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .conic import ConicProgram
from .contactset import ArmContacts
from .rodstatics import BindingLimit, add_statics, binding_limit, internal_wrench, node_count, weight_interval
from .squeeze import Squeeze, balance, force_basis, least_squeeze


@dataclass(frozen=True)
class Payload:
    """The largest weight held within the cones and the arm's limits.

    Attributes
    ----------
    newtons : float or None
        N; None: unbounded (no limit binds).
    binding : BindingLimit or None
        The limit that binds there (or the one the arm's own weight breaks, with 0 N).
    forces : (k, 3) float
        The contact forces (the arm on the object) at the payload, N.
    """

    newtons: float | None
    binding: BindingLimit | None
    forces: np.ndarray


def payload(
    contacts: ArmContacts, centre: np.ndarray, mu: float, gravity: np.ndarray, squeeze: Squeeze | None = None
) -> Payload:
    """The payload program (the module docstring): maximise W over the contact forces
    ``(N, a, b)`` per contact, W and the internal wrench at the samples from the first
    contact on (:func:`rodstatics.add_statics`); the samples before it bound W in closed
    form (:func:`rodstatics.weight_interval`).  ``squeeze``: :func:`least_squeeze`'s
    answer when known (no squeeze holds the weight: payload 0, friction binds)."""
    arm, k = contacts.arm, contacts.count
    gravity = np.asarray(gravity, float)
    squeeze = least_squeeze(contacts.samples, centre, mu, gravity) if squeeze is None else squeeze
    if squeeze.per_newton is None:
        return Payload(0.0, BindingLimit("friction"), np.zeros((k, 3)))
    start = int(contacts.at.min())
    lo, hi = weight_interval(arm, start, centre, gravity)
    if lo > hi:  # the arm's own weight alone breaks a limit before the contacts
        return _own_weight_breaks(contacts, gravity)
    n = 3 * k + 1 + 6 * node_count(contacts.at)
    basis = force_basis(contacts.samples)
    program = ConicProgram(n)
    balance(program, contacts.samples, basis, centre, mu, gravity, weight_at=3 * k)
    bounds = 2 if np.isfinite(hi) else 1  # lo <= W (<= hi)
    program.at_most(np.arange(bounds), np.full(bounds, 3 * k), [-1.0, 1.0][:bounds], [-lo, hi][:bounds])
    if not add_statics(program, arm, contacts.at, contacts.points, -basis, 3 * k + 1, gravity, start):
        return _own_weight_breaks(contacts, gravity)
    cost = np.zeros(n)
    cost[3 * k] = -1.0
    answer = program.solve(cost)
    if answer.status == "unbounded":
        return Payload(None, None, np.zeros((k, 3)))
    if answer.status == "failed":  # Clarabel stopped without an answer at every setting: no claim of a limit
        return Payload(0.0, BindingLimit("solver"), np.zeros((k, 3)))
    if answer.status != "solved":  # infeasible: the arm's own weight breaks a limit among the contacts
        return _own_weight_breaks(contacts, gravity)
    forces = np.einsum("kij,kj->ki", basis, answer.x[: 3 * k].reshape(k, 3))
    force, moment = internal_wrench(arm, contacts.at, contacts.points, -forces, gravity)
    return Payload(max(float(answer.x[3 * k]), 0.0), binding_limit(arm, force, moment), forces)


def _own_weight_breaks(contacts: ArmContacts, gravity: np.ndarray) -> Payload:
    """Payload 0: the limit the arm's own weight breaks most (with no contact force)."""
    k = contacts.count
    force, moment = internal_wrench(contacts.arm, contacts.at, contacts.points, np.zeros((k, 3)), gravity)
    return Payload(0.0, binding_limit(contacts.arm, force, moment), np.zeros((k, 3)))
