"""What a grasp search counted: the typed ``stats`` of a :class:`grasps.GraspResult`.

A :class:`core.stats.Stats`: its fields, in order, are the JSON's keys, and it reads like that dict
(``result.stats["searched"]``).  ``grasp --approach`` adds ``approach`` after them.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..core.stats import Stats, spread

__all__ = ["GraspStats", "WorldStats"]


@dataclass(eq=False)
class WorldStats(Stats):
    """The world's counts (only with obstacles): the (circle, model) pairs the screen dropped as
    walled in, and per obstacle (by name) the members it blocked."""

    walled_pairs: int
    blocked_members: dict[str, int]


@dataclass(eq=False)
class GraspStats(Stats):
    """The counts of every stage of a grasp search.

    Attributes
    ----------
    pairs, screened, refined : int
        (circle, model) pairs before the screen, those that passed it, and the refined circles
        among them.
    searched, not_searched : int
        Screened pairs searched, and those left (``max_solves`` or the time limit).
    families, configurations_tried, discarded_by_bounds, fcl_checks, free_members : int
        The searches' families, members tried, members out of bounds, collision checks and
        penetration-free members.
    certified : int
        Members rejected by a certificate, without the exact check of the section it proves
        sinking (:attr:`search.CircleSearch.certified`): ``fcl_checks + certified`` is the
        checks the search makes without certificates.
    touchless_dropped : int
        Penetration-free families that touch nothing (no grasp).
    grasps_found : int
    uncertified_circles : int
        Object circles (cuts' and refined) not proved minimal.
    member_sources : dict
        Per model (a string key, as JSON has them) the circles searched per source of their
        members (:attr:`search.CircleSearch.source`).
    polished : int
        Members polished by IPOPT.
    hold_cpu_ms : float
        CPU time of the holding analysis (the searches' bounds and the ranking's), ms.
    world : WorldStats or None
        The obstacles' counts; None (no keys) without obstacles.
    """

    pairs: int
    screened: int
    refined: int
    searched: int
    not_searched: int
    families: int
    configurations_tried: int
    discarded_by_bounds: int
    fcl_checks: int
    certified: int
    free_members: int
    touchless_dropped: int
    grasps_found: int
    uncertified_circles: int
    member_sources: dict[str, dict[str, int]]
    polished: int
    hold_cpu_ms: float
    world: WorldStats | None = spread()
