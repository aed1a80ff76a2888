"""Lipschitz certificates: a family's members proved sinking without FCL.

The search rejects a family only when none of its members is free, so a
rejected family has every member checked exactly (:func:`search._free_members`),
and most of a search's exact checks are in such families.  The members of a
family are close to one another: where one sank, the next ones mostly sink too.

The distance to the object's surface is 1-Lipschitz.  A point ``q`` of a
section's backbone polyline with ``|q - p| + d(p)`` below the section's shrunk
radius (the exact check's, :func:`collision.check_contact`), less
:data:`CERTIFICATE_MARGIN_CM`, for a point ``p`` at distance ``d(p)`` (a
witness) is nearer to the surface than that radius: at a sample the exact
check finds it by its distance, between two by their chord's capsule (which the
Lipschitz test of the ends' distances leaves unsure), so it finds the section
touching.  The witnesses are surface points (distance 0) found where the
family's rejected members sank: in the section the exact check rejected, the
nearest to the deepest sample if nearer than its radius (libigl's closest points,
:meth:`collision.ObjectModel.distances`) and, where a capsule rejected it, the
nearest to the points of its unsure chords that come nearest to the surface
(:meth:`collision.ObjectModel.segment_nearest`); a point on the surface is its
own witness, at its distance.

The exact check reports the first touching section in its order (the on-circle
ones first), and the search counts members per sunk section for its reasons:
so the sections before the first proved one are still checked exactly
(:meth:`Witnesses.sunk`), and the answer and every count but the checks are as
without certificates.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..objects.collision import (
    BOUND_MARGIN_CM,
    ObjectModel,
    ball_clearance,
    section_order,
    shrunk_radii,
)
from .witness_kernel import prove_chords, unsure_chords

#: How far (cm) a certificate's bound must clear a section's shrunk radius: far above the
#: rounding of the distances (about 1e-14 cm), of FCL's capsules' placement and of the
#: tolerance of its capsule tests; the members certified sink by hundredths of a cm.
CERTIFICATE_MARGIN_CM = 1e-6


@dataclass
class _Batch:
    """Members watched together: their sections' shrunk radii, the chords a witness may prove
    touching, and what the first ``seen`` witnesses have proved of them.

    Attributes
    ----------
    rows : dict
        Member -> its row in ``shrunk`` and ``proved``.
    sections : tuple of int
        The arm's sections (0-based) the columns of ``shrunk`` and ``proved`` are: all n, or
        the one a run's certification needs (:meth:`Witnesses.watch`).
    shrunk : (k, s) float
        The exact check's tube radii, cm.
    proved : (k, s) bool
        Sections proved sinking.
    owner : (c,) int
        The flat index into ``proved`` of each chord's section.
    start, chord : (c, 3) float
        The chords' starts and their vectors to their ends, cm.
    inverse : (c,) float
        One over each chord's squared length, 1/cm^2 (0 for a chord of no length).
    radius : (c,) float
        Their sections' shrunk radii, cm.
    seen : int
    """

    rows: dict[int, int]
    sections: tuple[int, ...]
    shrunk: np.ndarray
    proved: np.ndarray
    owner: np.ndarray
    start: np.ndarray
    chord: np.ndarray
    inverse: np.ndarray
    radius: np.ndarray
    seen: int = 0


class Witnesses:
    """A family's witnesses (see the module docstring) and its members they prove sinking.

    Parameters
    ----------
    width, delta : float
        The arm's diameter and compliance, cm (the shrunk radii, as the exact check has them).

    Attributes
    ----------
    points : (w, 3) float
        The witnesses, cm.
    offsets : (w,) float
        Their distances to the surface, cm.
    certified : int
        Members whose rejection they decided (:meth:`sunk`).
    """

    def __init__(self, width: float, delta: float) -> None:
        self.width, self.delta = width, delta
        self.points, self.offsets, self.certified = np.zeros((0, 3)), np.zeros(0), 0
        self._batches: dict[int, _Batch] = {}  # member -> its batch

    def watch(
        self,
        members: list[int],
        backbones: np.ndarray,
        floors: np.ndarray,
        configs: np.ndarray,
        sections: tuple[int, ...] | None = None,
    ) -> None:
        """Members (their indices) to be tried, with their backbone samples ((k, s, m, 3) cm), the
        floors of their distances ((k, s, m) cm, :meth:`collision.ObjectModel.distance_floor`) and
        their configurations ((k, s, 3)), of the arm's ``sections`` (default all n: the watch
        :meth:`sunk` needs; one section is :meth:`proved_in`'s): the chords the floors leave
        unsure (the only ones the exact check tests, and the only ones a witness can prove
        touching), kept to test against witnesses as they come, many members at once.  A member
        watched again is watched as the last watch says."""
        shrunk = shrunk_radii(configs, self.width, self.delta)  # check_contact's
        # the chords the exact check tests (bounded_touch's open_samples, its lengths), compiled
        owner, start, chord, inverse, radius = unsure_chords(
            np.ascontiguousarray(backbones, dtype=float), np.ascontiguousarray(floors, dtype=float), shrunk
        )
        sections = tuple(range(shrunk.shape[1])) if sections is None else tuple(sections)
        rows = {m: k for k, m in enumerate(members)}
        proved = np.zeros(shrunk.shape, dtype=bool)
        batch = _Batch(rows, sections, shrunk, proved, owner, start, chord, inverse, radius)
        self._batches.update(dict.fromkeys(members, batch))

    @property
    def count(self) -> int:
        """How many witnesses there are."""
        return len(self.points)

    def watched(self, member: int) -> bool:
        """Whether the member is watched (:meth:`watch`)."""
        return member in self._batches

    def proved(self, member: int) -> np.ndarray:
        """The sections ((n,) bool) of a member watched in all sections the witnesses prove sinking."""
        batch = self._batches[member]
        self._update(batch)
        return batch.proved[batch.rows[member]]

    def _update(self, batch: _Batch) -> None:
        """The batch's proofs brought up to date with every witness."""
        if batch.seen < len(self.points) and len(batch.owner):  # the new witnesses, against the whole batch
            points, offsets = self.points[batch.seen :], self.offsets[batch.seen :]
            # each chord's point nearest to a witness, its distance from it plus the witness's
            # offset: below the radius by the margin, the chord's section is proved (compiled;
            # in place, through a view of the C-ordered proved array)
            prove_chords(points, offsets, batch.start, batch.chord, batch.inverse, batch.radius, batch.owner,
                         batch.proved.reshape(-1), CERTIFICATE_MARGIN_CM)  # fmt: skip
        batch.seen = len(self.points)

    def proved_in(self, members: list[int], section: int) -> np.ndarray:
        """Whether the witnesses prove ``section`` of each watched member sinking ((k,) bool),
        its batch watching that section."""
        out = np.zeros(len(members), dtype=bool)
        start = 0
        while start < len(members):  # the members' batches, each in one lookup
            batch = self._batches[members[start]]
            end = start + 1
            while end < len(members) and self._batches[members[end]] is batch:
                end += 1
            self._update(batch)
            rows = [batch.rows[m] for m in members[start:end]]
            out[start:end] = batch.proved[rows, batch.sections.index(section)]
            start = end
        return out

    def shrunk(self, member: int) -> np.ndarray:
        """The exact check's tube radii ((n,) cm) of a watched member."""
        batch = self._batches[member]
        return batch.shrunk[batch.rows[member]]

    def sunk(
        self, member: int, object_model: ObjectModel, backbone: np.ndarray, floor: np.ndarray, first_on_circle: int
    ) -> int | None:
        """The section (0-based) the exact check (:func:`collision.check_contact` with ``floor``,
        (n, m) cm) finds sinking for a watched member (its ``backbone`` (n, m, 3) cm), when the
        witnesses prove some section sinks; None when they prove none (not known).

        The exact check tests the sections in its order and reports the first that touches:
        those before the first proved one are tested here as it tests them
        (:meth:`collision.ObjectModel.bounded_touch`); if none touches, the proved one is the
        answer, without FCL.
        """
        proved = self.proved(member)
        n, m = backbone.shape[:2]
        order = section_order(n, first_on_circle)
        if proved[order[0]]:  # the common case: no section before it to test
            self.certified += 1
            return order[0]
        if not np.any(proved):
            return None
        first = next(i for i in order if proved[i])
        shrunk = self.shrunk(member)
        distance, nearest = np.full((n, m), np.nan), np.full((n, m, 3), np.nan)
        for i in order[: order.index(first)]:
            if object_model.bounded_touch(backbone[i], shrunk[i], floor[i], distance[i], nearest[i]):
                self.add(member, object_model, backbone, i)
                return i
        self.certified += 1
        return first

    def add(self, member: int, object_model: ObjectModel, backbone: np.ndarray, sunk: int) -> None:
        """The witnesses of a watched member (its backbone samples (n, m, 3) cm) the exact check
        rejected in section ``sunk``: the surface point nearest to that section's deepest sample
        if nearer than its shrunk radius (libigl's, :meth:`collision.ObjectModel.distances`);
        else (a capsule touched) those nearest to its unsure chords' points that come nearest to
        the surface (:meth:`collision.ObjectModel.segment_nearest`), where nearer than the radius
        (a few witnesses where the members sink: the fewer, the cheaper each proof)."""
        radius, points = self.shrunk(member)[sunk], backbone[sunk]
        distance, nearest = object_model.distances(points)
        deepest = int(np.argmin(distance))
        if distance[deepest] < radius:
            self._take(points[deepest : deepest + 1], distance[deepest : deepest + 1], nearest[deepest : deepest + 1])
            return
        length = np.linalg.norm(np.diff(points, axis=0), axis=-1)
        # a chord its ends' balls prove clear of the radius comes no nearer than it: none of its
        # points would be taken (below), so FCL is not asked for them (the same witnesses)
        bound = ball_clearance(distance[:-1], distance[1:], length)
        unsure = np.flatnonzero(
            ((distance[:-1] + distance[1:] - length) / 2 < radius) & (bound < radius + BOUND_MARGIN_CM)
        )
        found = [object_model.segment_nearest(points[j], points[j + 1]) for j in unsure.tolist()]
        found = np.array([q for q in found if q is not None]).reshape(-1, 3)
        near, closest = object_model.distances(found)
        inside = near < radius  # the chords that touch: where later members sink too
        self._take(found[inside], near[inside], closest[inside])

    def _take(self, points: np.ndarray, distance: np.ndarray, nearest: np.ndarray) -> None:
        """Measured points ((k, 3) cm; their distances (k,) cm and nearest surface points (k, 3) cm)."""
        on = distance <= BOUND_MARGIN_CM  # on the surface (FCL would give no nearest point): its own witness
        self.points = np.concatenate([self.points, np.where(on[:, None], points, nearest)])
        self.offsets = np.concatenate([self.offsets, np.where(on, distance, 0.0)])
