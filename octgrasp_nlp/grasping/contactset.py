"""The continuous contact of a grasp: where along the arm its tube lies within delta of the object.

The arm touches the object wherever the distance d(sigma) from its backbone
point at arc length sigma to the object's surface is at most ``w/2 + delta``
(the tube's surface within delta of the object's: the rule of
:func:`collision.check_contact`; an accepted grasp sinks no deeper than
delta).  That set is a union of stretches of the arm, some a wrap of many
cm, some a graze of a few mm at a corner of the object, and a graze at a
long lever changes the forces a grasp needs as much as the wrap: sampled
on a fixed grid, the required squeeze of the shipped objects' grasps jumps
by up to 23 % from 128 to 256 samples a section as grazes come and go.  So
the stretches are found first, to :data:`TOLERANCE_CM`, and sampled after:

- d is 1-Lipschitz in sigma (the backbone moves at unit speed), so between
  two samples ``h`` apart with distances ``d_a, d_b`` it stays above
  ``(d_a + d_b - h) / 2``: a pair of samples outside the band whose bound
  does not prove the gap between them clear is split, until the samples are
  ``2 GRAZE_CM`` apart (a graze they still miss reaches at most
  :data:`GRAZE_CM` into the band);
- where the band begins or ends between two samples, bisection finds it (a
  gap between two samples in the band is left in the stretch: the samples
  that fall in it are dropped);
- every stretch is then sampled at both ends and evenly between, at most
  ``s_i / per_section`` apart (section i's length over the samples a
  section), and each sample's nearest point on the object and the object's
  outward normal there (towards the backbone) are its contact.

Distances are exact (FCL, :meth:`collision.ObjectModel.distances`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..core.kinematics import Frames, backbone_at, frames_from_config
from ..core.robot import Robot
from ..objects.collision import ObjectModel
from .rodstatics import ArmSamples, arm_grid, arm_samples, section_of

#: How finely the stretches' ends are resolved along the arm, cm.
TOLERANCE_CM = 0.01
#: A graze between two samples outside the band is sought until it could reach at most this
#: far into the band (half the samples' spacing), cm: a fifth of the OctArm's delta.
GRAZE_CM = 0.1
#: Samples a section of the first look along the arm (the splits refine it where needed).
SEARCH_PER_SECTION = 16
#: Pieces an arc is split into at a time.
SPLIT_PARTS = 4


@dataclass(frozen=True)
class ContactSamples:
    """Contact samples along the arm.

    Attributes
    ----------
    sigma : (k,) float
        Arc lengths from the arm's base, cm, increasing.
    points : (k, 3) float
        The nearest points on the object's surface, cm.
    normals : (k, 3) float
        The object's outward unit normals there (towards the backbone).
    tangents : (k, 3) float
        The backbone's unit tangents there.
    """

    sigma: np.ndarray
    points: np.ndarray
    normals: np.ndarray
    tangents: np.ndarray

    @property
    def count(self) -> int:
        return len(self.sigma)

    def subset(self, keep: np.ndarray) -> ContactSamples:
        """The samples ``keep`` (indices or a mask), in order."""
        return ContactSamples(self.sigma[keep], self.points[keep], self.normals[keep], self.tangents[keep])

    @staticmethod
    def joined(parts: list[ContactSamples]) -> ContactSamples:
        """The samples of all parts, sorted by arc length, each arc length once."""
        sigma = np.concatenate([p.sigma for p in parts])
        _, first = np.unique(sigma, return_index=True)
        stacked = [np.concatenate([getattr(p, name) for p in parts]).reshape(-1, 3) for name in
                   ("points", "normals", "tangents")]  # fmt: skip
        return ContactSamples(sigma[first], *(part[first] for part in stacked))


@dataclass(frozen=True)
class ArmContacts:
    """Contact samples and the backbone samples of the statics they load.

    Attributes
    ----------
    arm : ArmSamples
        The backbone samples: an even grid and the contact samples.
    at : (k,) int
        The samples in contact.
    points : (k, 3) float
        Their nearest points on the object's surface, cm.
    normals : (k, 3) float
        The object's outward unit normals there.
    stretches : (r, 2) float
        The stretches of contact, arc lengths from the arm's base, cm.
    """

    arm: ArmSamples
    at: np.ndarray
    points: np.ndarray
    normals: np.ndarray
    stretches: np.ndarray

    @property
    def count(self) -> int:
        return len(self.at)

    @property
    def samples(self) -> ContactSamples:
        return ContactSamples(self.arm.sigma[self.at], self.points, self.normals, self.arm.tangents[self.at])


class _Distance:
    """d(sigma) of one configuration."""

    def __init__(self, config: np.ndarray, model: ObjectModel, frames: Frames | None = None) -> None:
        self.config, self.model = config, model
        self.frames = frames_from_config(config) if frames is None else frames

    def __call__(self, sigma: np.ndarray) -> np.ndarray:
        section, arc = section_of(self.config, np.asarray(sigma, dtype=float))
        points, _ = backbone_at(self.config, section, arc, self.frames)
        return self.model.distances(points)[0]


def known_distances(config: np.ndarray, distance: np.ndarray | None) -> tuple[np.ndarray, np.ndarray] | None:
    """Arc lengths (cm, from the base) and distances of the penetration check's backbone
    samples (:attr:`collision.ContactReport.distance`: (n, m) at
    :func:`kinematics.backbone_points`), when all were measured; else None."""
    if distance is None or not np.all(np.isfinite(distance)):
        return None
    config = np.asarray(config, dtype=float)
    starts = np.concatenate([[0.0], np.cumsum(config[:, 1])[:-1]])
    fractions = np.linspace(0.0, 1.0, distance.shape[1])
    sigma = (starts[:, None] + fractions[None, :] * config[:, 1, None]).ravel()
    sigma, first = np.unique(sigma, return_index=True)  # a junction is one point
    return sigma, distance.ravel()[first]


def grid_contacts(
    config: np.ndarray, robot: Robot, distance: np.ndarray, points: np.ndarray, normals: np.ndarray,
    frames: Frames | None = None,
) -> ContactSamples:  # fmt: skip
    """The penetration check's contact samples (:class:`collision.ContactReport`: the
    backbone samples within the band, ``distance`` (n, m) theirs, ``points`` and ``normals``
    their nearest points and normals in that order) as :class:`ContactSamples`; nothing is
    measured."""
    config = np.asarray(config, dtype=float)
    starts = np.concatenate([[0.0], np.cumsum(config[:, 1])[:-1]])
    sigma = starts[:, None] + np.linspace(0.0, 1.0, distance.shape[1])[None, :] * config[:, 1, None]
    near = np.abs(robot.width / 2 - distance) <= robot.delta
    sigma, first = np.unique(sigma[near], return_index=True)  # a junction once
    section, arc = section_of(config, sigma)
    _, tangents = backbone_at(config, section, arc, frames)
    return ContactSamples(sigma, np.asarray(points)[first], np.asarray(normals)[first], tangents)


def first_possible_contact(known: tuple[np.ndarray, np.ndarray], band: float) -> float | None:
    """The least arc length (cm) where the arm may touch the object, from samples' distances
    alone (``known``: :func:`known_distances`): the start of the first pair of neighbours
    not surely clear of the band by the Lipschitz bound (:func:`contact_stretches`); None
    when every pair is clear.  A lower bound of the first stretch's start, measuring nothing."""
    sigma, d = known
    clear = (d[:-1] + d[1:] - np.diff(sigma)) / 2 > band
    clear &= (d[:-1] > band) & (d[1:] > band)
    return None if clear.all() else float(sigma[int(np.argmin(clear))])


def contact_stretches(
    config: np.ndarray, robot: Robot, model: ObjectModel, known: tuple[np.ndarray, np.ndarray] | None = None,
    frames: Frames | None = None,
) -> np.ndarray:  # fmt: skip
    """The stretches of the arm in contact with the object (the module docstring): the arc
    between two samples, one in the band and one out, or both out but not surely clear by the
    Lipschitz bound, is split (:func:`_split`) until under twice the tolerance long; all the
    pieces of a round are measured at once.  ``known``: arc lengths (cm, increasing, from 0
    to the tip) and their distances already measured (:func:`known_distances`), the first
    look's samples instead of :data:`SEARCH_PER_SECTION` a section.

    Returns
    -------
    (r, 2) float
        ``[start, end]`` arc lengths from the arm's base, cm, increasing, disjoint.
    """
    config = np.asarray(config, dtype=float)
    band = robot.width / 2 + robot.delta
    distance = _Distance(config, model, frames)
    if known is None:
        sigma = arm_grid(config, SEARCH_PER_SECTION)
        d = distance(sigma)
    else:
        sigma, d = known
    pending = np.stack([sigma[:-1], sigma[1:], d[:-1], d[1:]], axis=1)  # (a, b, d_a, d_b)
    pieces: list[np.ndarray] = []
    while len(pending):
        a, b, da, db = pending.T
        h = b - a
        inside_a, inside_b = da <= band, db <= band
        # both ends in: one piece (a gap between them drops only the samples that fall in it:
        # :meth:`ContactSet.samples` keeps those in the band)
        both_in = inside_a & inside_b
        # d stays above (d_a + d_b - h) / 2: out for sure, or at most GRAZE_CM into the band
        surely_out = ~inside_a & ~inside_b & (((da + db - h) / 2 > band) | (h <= 2 * GRAZE_CM))
        short = h <= 2 * TOLERANCE_CM
        pieces.append(pending[both_in, :2])
        ends = short & (inside_a ^ inside_b)  # a short arc with one end in: that end
        point = np.where(inside_a, a, b)[ends]
        pieces.append(np.stack([point, point], axis=1))
        crossing = (inside_a ^ inside_b) & ~short
        pending = _split(pending, crossing, ~(both_in | surely_out | short | crossing), band, distance)
    return _merged([(float(x), float(y)) for part in pieces for x, y in part])


def _split(
    pending: np.ndarray, crossing: np.ndarray, split: np.ndarray, band: float, distance: _Distance
) -> np.ndarray:
    """The next round's arcs ``(a, b, d_a, d_b)``: an arc where the band begins or ends
    (``crossing``) in three, at the secant's guess one tolerance either side (settled in one
    round, as a rule); another arc to ``split`` in :data:`SPLIT_PARTS` (fewer rounds, each
    costing more in overhead than in its distances)."""
    a, b, da, db = pending.T
    h = b - a
    t = np.clip((band - da[crossing]) / (db[crossing] - da[crossing]), 0.0, 1.0)
    guess = a[crossing] + t * h[crossing]
    lo = np.clip(guess - TOLERANCE_CM, a[crossing], b[crossing])
    hi = np.clip(guess + TOLERANCE_CM, a[crossing], b[crossing])
    fractions = np.arange(1, SPLIT_PARTS) / SPLIT_PARTS
    inner = a[split, None] + fractions[None, :] * h[split, None]  # (s, parts - 1)
    probes = np.concatenate([inner.ravel(), lo, hi])
    measured = distance(probes) if len(probes) else probes
    d_inner = measured[: inner.size].reshape(inner.shape)
    d_lo, d_hi = measured[inner.size : inner.size + len(lo)], measured[inner.size + len(lo) :]
    knots = np.hstack([a[split, None], inner, b[split, None]])
    d_knots = np.hstack([da[split, None], d_inner, db[split, None]])
    knots_c = np.stack([a[crossing], lo, hi, b[crossing]], axis=1)
    d_c = np.stack([da[crossing], d_lo, d_hi, db[crossing]], axis=1)
    arcs = np.concatenate([
        np.stack([k[:, :-1], k[:, 1:], dk[:, :-1], dk[:, 1:]], axis=2).reshape(-1, 4)
        for k, dk in ((knots, d_knots), (knots_c, d_c))
    ])  # fmt: skip
    return arcs[arcs[:, 1] > arcs[:, 0]]  # clipped guesses at an end


def _merged(pieces: list[tuple[float, float]]) -> np.ndarray:
    """Touching or overlapping pieces joined (within :data:`TOLERANCE_CM`)."""
    out: list[list[float]] = []
    for start, end in sorted(pieces):
        if out and start <= out[-1][1] + TOLERANCE_CM:
            out[-1][1] = max(out[-1][1], end)
        else:
            out.append([start, end])
    return np.array(out, dtype=float).reshape(-1, 2)


def stretch_samples(config: np.ndarray, stretches: np.ndarray, per_section: int) -> np.ndarray:
    """Arc lengths sampling each stretch: both ends and evenly between, at most section i's
    length over ``per_section`` apart (the section of the stretch's start)."""
    config = np.asarray(config, dtype=float)
    out = []
    for start, end in stretches:
        section, _ = section_of(config, np.array([start]))
        spacing = config[section[0], 1] / per_section
        steps = max(1, math.ceil((end - start) / spacing - 1e-9)) if end > start else 0
        out.append(np.linspace(start, end, steps + 1))
    return np.concatenate(out) if out else np.zeros(0)


class ContactSet:
    """The contact of one configuration: its stretches (:func:`contact_stretches`), found
    once, and samples of them on demand.

    Parameters
    ----------
    config : (n, 3) float
    robot : Robot
    model : ObjectModel
    per_section : int
        The stretches' samples a section (:func:`stretch_samples`).
    statics_per_section : int
        Samples a section of the statics' grid (:meth:`arm_contacts`).
    known : (arc lengths, distances), optional
        Distances already measured (:func:`contact_stretches`).
    stretches : (r, 2) float, optional
        The stretches, when found before (then nothing is measured to find them).
    """

    def __init__(
        self, config: np.ndarray, robot: Robot, model: ObjectModel, per_section: int, statics_per_section: int,
        known: tuple[np.ndarray, np.ndarray] | None = None, stretches: np.ndarray | None = None,
        frames: Frames | None = None,
    ) -> None:  # fmt: skip
        self.config, self.robot, self.model = np.asarray(config, dtype=float), robot, model
        self.per_section, self.statics_per_section = per_section, statics_per_section
        self.frames = frames_from_config(self.config) if frames is None else frames
        found = contact_stretches(self.config, robot, model, known, self.frames) if stretches is None else stretches
        self.stretches = np.asarray(found, dtype=float).reshape(-1, 2)

    def initial(self) -> ContactSamples:
        """The stretches' samples (:func:`stretch_samples`)."""
        return self.samples(stretch_samples(self.config, self.stretches, self.per_section))

    def ends(self) -> ContactSamples:
        """The stretches' ends."""
        return self.samples(self.stretches.ravel())

    def samples(self, sigma: np.ndarray) -> ContactSamples:
        """The contacts at arc lengths ``sigma`` (those in the band: the stretches' gaps left out)."""
        sigma = np.unique(np.asarray(sigma, dtype=float))
        section, arc = section_of(self.config, sigma)
        backbone, tangents = backbone_at(self.config, section, arc, self.frames)
        distance, nearest = self.model.distances(backbone)
        inside = distance <= self.robot.width / 2 + self.robot.delta + 1e-9
        normals = backbone[inside] - nearest[inside]
        normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-12)
        return ContactSamples(sigma[inside], nearest[inside], normals, tangents[inside])

    def inside(self, sigma: np.ndarray) -> np.ndarray:
        """(len,) bool: which arc lengths lie in a stretch."""
        s = self.stretches
        return np.any((sigma[:, None] >= s[None, :, 0] - 1e-12) & (sigma[:, None] <= s[None, :, 1] + 1e-12), axis=1)

    def between(self, samples: ContactSamples, pairs: np.ndarray, spacing: float = 2 * TOLERANCE_CM) -> ContactSamples:
        """The samples with the midpoint of each pair of neighbours ``pairs`` marks ((k - 1,)
        bool) added, where the midpoint lies in a stretch and the pair over ``spacing`` (cm)
        apart."""
        sigma = samples.sigma
        middle = 0.5 * (sigma[1:] + sigma[:-1])
        split = pairs & (np.diff(sigma) > spacing)
        split[split] = self.inside(middle[split])
        if not split.any():
            return samples
        return ContactSamples.joined([samples, self.samples(middle[split])])

    def arm_contacts(self, contacts: ContactSamples) -> ArmContacts:
        """:func:`statics_contacts` of these contacts."""
        return statics_contacts(
            self.config, self.robot, contacts, self.statics_per_section, self.stretches, self.frames
        )


def statics_contacts(
    config: np.ndarray, robot: Robot, contacts: ContactSamples, per_section: int, stretches: np.ndarray | None = None,
    frames: Frames | None = None,
) -> ArmContacts:  # fmt: skip
    """The contacts with the statics' backbone samples: an even grid of ``per_section`` a
    section (:func:`rodstatics.arm_grid`) with the contacts' arc lengths among it (a grid
    point within half the tolerance of one gives way, but every section's base and the
    tip).  No distance is measured."""
    config = np.asarray(config, dtype=float)
    touching = contacts.sigma
    grid = arm_grid(config, per_section)
    near = np.min(np.abs(grid[:, None] - touching[None, :]), axis=1, initial=np.inf) < TOLERANCE_CM / 2
    spans = np.zeros((0, 2)) if stretches is None else stretches
    keep = ~near | np.isin(grid, arm_grid(config, 1))
    sigma = np.unique(np.concatenate([grid[keep], touching]))
    arm = arm_samples(config, robot, sigma, frames)
    return ArmContacts(arm, np.searchsorted(sigma, touching), contacts.points, contacts.normals, spans)
