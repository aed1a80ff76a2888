"""The family map: every Model-1 solution over the (k1, phi1) plane.

Built on the co-spherical reduction of :mod:`exact` (every root at each
pin), the map is adaptive: a coarse pass finds every geometric solution,
valid or not, and how far inside each range it is; links between solutions
of one branch at neighbouring nodes decide where to refine, and where a
family squeezed between two bounds crosses a link thinner than a step.
Families are then the connected components of the links (:mod:`families`).
"""

from __future__ import annotations

import math

import numpy as np
from scipy import ndimage
from scipy.spatial import cKDTree

from .circle import ObjectCircle
from .exact import (
    ExactSolutions,
    _candidates,
    _phi_onto_circle,
    _pin_solutions,
    bound_slack,
    in_bounds_representation,
    map_kappa1_range,
    section_slack,
)
from .families import components, neighbour_pairs, ranked
from .kinematics import frames_from_config, wrap_angle
from .robot import Robot, Section


def default_grid(
    robot: Robot, k1_points: int = 121, phi1_points: int = 180, shapes_once: bool = True
) -> tuple[np.ndarray, np.ndarray]:
    """A (k1, phi1) grid that includes k1's bounds (thin families sit at
    k1's upper bound, design.md section 2) and is periodic in phi1.

    With ``shapes_once``, k1 covers :func:`map_kappa1_range` (every section-1
    shape once); without, k1's whole range (for a pinned phi1, whose value
    fixes the representation).
    """
    k_lo, k_hi = map_kappa1_range(robot) if shapes_once else robot.sections[0].kappa
    p_lo, p_hi = robot.sections[0].phi
    kappa1 = np.linspace(k_lo, k_hi, k1_points)
    if robot.sections[0].full_turn:
        phi1 = -math.pi + 2 * math.pi * np.arange(phi1_points) / phi1_points
    else:
        phi1 = np.linspace(p_lo, p_hi, phi1_points)
    return kappa1, phi1


def feasible_interval(slack_a: np.ndarray, slack_b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The part [t_lo, t_hi] of [0, 1] where every linearly interpolated
    slack ``(1 - t) a + t b`` is >= 0 (empty when t_lo > t_hi).

    Parameters
    ----------
    slack_a, slack_b : (L, G) float
    """
    with np.errstate(invalid="ignore", divide="ignore"):
        cross = slack_a / (slack_a - slack_b)
    rising = (slack_a < 0) & (slack_b >= 0)
    falling = (slack_a >= 0) & (slack_b < 0)
    never = (slack_a < 0) & (slack_b < 0)
    t_lo = np.max(np.where(rising, cross, np.where(never, np.inf, 0.0)), axis=-1)
    t_hi = np.min(np.where(falling, cross, np.where(never, -np.inf, 1.0)), axis=-1)
    return t_lo, t_hi


#: Link distance (cm) between neighbouring coarse nodes: one coarse step
#: moves section ends by several cm.
_COARSE_LINK_CM = 15.0
_FINE_LINK_CM = 5.0


def adaptive_map(
    robot: Robot,
    circle: ObjectCircle,
    coarse: tuple[int, int] = (41, 90),
    refine: int = 8,
    s1_samples: int = 64,
    s1_margin: float = 0.5,
) -> ExactSolutions:
    """Every Model-1 solution on a fine (k1, phi1) grid, evaluated only where needed.

    1. A coarse pass over the whole box finds every geometric solution,
       inside the ranges or not (s1 sampled ``s1_margin`` of its range beyond
       each bound), and how far inside each range it is (:func:`bound_slack`).
    2. Neighbouring coarse solutions of one branch are linked; a family lies
       near a coarse node when a solution there is valid, or when along a
       link the linearly interpolated slacks are all >= 0 somewhere: a
       family squeezed between two bounds, thinner than a coarse step
       (seen: 0.006 rad wide in phi1 between s1 >= 28 and s2 >= 26.5), is
       caught where it crosses a link.
    3. Those nodes and their 8 neighbours are refined ``refine`` times in
       each direction, on a fine grid containing k1's bounds (where thin
       families sit, design.md section 2); the same interpolation along
       fine links whose ends are both invalid gives the pin of an extra
       solve, so that families thinner than a fine step are sampled too
       (counted at the nearer node).

    k1 covers :func:`map_kappa1_range` (each shape once).

    Parameters
    ----------
    coarse : (int, int)
        Coarse k1 points (bounds included) and phi1 points.
    refine : int
        Fine steps per coarse step.
    s1_samples : int
        Samples of F over s1's range (fine pass).
    s1_margin : float
        Fraction of s1's range sampled beyond each bound to find the
        near-valid solutions.

    Returns
    -------
    ExactSolutions
        On the fine grid of ``(coarse[0] - 1) * refine + 1`` by
        ``coarse[1] * refine`` nodes (phi1 periodic when its range is full).
    """
    periodic = robot.sections[0].full_turn
    wide = _wider_s1(robot, s1_margin)
    kc, pc = default_grid(robot, *coarse)
    kf, pf = default_grid(robot, (coarse[0] - 1) * refine + 1, coarse[1] * refine)
    if not periodic:
        pf = np.linspace(pc[0], pc[-1], (coarse[1] - 1) * refine + 1)
    nodes_c = np.stack(np.meshgrid(np.arange(len(kc)), np.arange(len(pc)), indexing="ij"), axis=-1).reshape(-1, 2)
    # The coarse pass looks far beyond s1's range: in steep families s1 moves
    # by tens of cm over one coarse phi1 step.
    raw, pin, _, raw_pts = _pin_solutions(
        _wider_s1(robot, 3 * s1_margin), circle, kc[nodes_c[:, 0]], pc[nodes_c[:, 1]], max(24, s1_samples), 16
    )
    cells = nodes_c[pin]
    active = np.zeros(coarse, dtype=bool)
    if len(raw):
        slack = bound_slack(raw, robot)
        ok = np.all(slack >= 0, axis=-1)
        active[cells[ok, 0], cells[ok, 1]] = True
        pairs = neighbour_pairs(raw_pts, cells, coarse, periodic, _COARSE_LINK_CM, all_branches=True)
        if len(pairs):
            t_lo, t_hi = feasible_interval(slack[pairs[:, 0]], slack[pairs[:, 1]])
            crossing = pairs[t_lo <= t_hi]
            for end in (0, 1):
                active[cells[crossing[:, end], 0], cells[crossing[:, end], 1]] = True
    if not active.any():
        return ExactSolutions(
            np.zeros((0, 3, 3)), np.zeros((0, 2), int), np.zeros(0, int), kf, pf, periodic, np.zeros((0, 2), int)
        )
    # Dilate by one coarse node (8-neighbourhood), wrapping around in phi1.
    pad = np.pad(active, ((0, 0), (1, 1)), mode="wrap" if periodic else "constant")
    active = ndimage.binary_dilation(pad, structure=np.ones((3, 3), bool))[:, 1:-1]
    ci, cj = np.nonzero(active)
    offsets = np.arange(-(refine // 2), refine - refine // 2)
    fi = np.broadcast_to(ci[:, None, None] * refine + offsets[None, :, None], (len(ci), refine, refine)).reshape(-1)
    fj = np.broadcast_to(cj[:, None, None] * refine + offsets[None, None, :], (len(cj), refine, refine)).reshape(-1)
    if periodic:
        fj = fj % len(pf)
    ok = (fi >= 0) & (fi < len(kf)) & (fj >= 0) & (fj < len(pf))
    nodes = np.unique(np.stack([fi[ok], fj[ok]], axis=-1), axis=0)
    raw, pin, branch, pts = _pin_solutions(
        wide, circle, kf[nodes[:, 0]], pf[nodes[:, 1]], int(round(s1_samples * (1 + 2 * s1_margin))), 16
    )
    empty_links = np.zeros((0, 2), int)
    if len(raw) == 0:
        return ExactSolutions(
            np.zeros((0, 3, 3)), np.zeros((0, 2), int), np.zeros(0, int), kf, pf, periodic, empty_links
        )
    cells = nodes[pin].reshape(-1, 2)
    fine_shape = (len(kf), len(pf))
    slack = bound_slack(raw, robot)
    valid = np.all(slack >= 0, axis=-1)
    pairs = neighbour_pairs(pts, cells, fine_shape, periodic, _FINE_LINK_CM, all_branches=True)
    # Slivers thinner than a fine step: a link whose ends are both invalid but
    # whose interpolated slacks are all >= 0 somewhere gets an exact solve at
    # that pin; the solution stands in for the nearer end (same branch).
    gap = pairs[~valid[pairs[:, 0]] & ~valid[pairs[:, 1]]]
    if len(gap):
        t_lo, t_hi = feasible_interval(slack[gap[:, 0]], slack[gap[:, 1]])
        crossing = t_lo <= t_hi
        gap, t_mid = gap[crossing], 0.5 * (t_lo[crossing] + t_hi[crossing])
    if len(gap):
        a, b = raw[gap[:, 0]], raw[gap[:, 1]]
        k_mid = a[:, 0, 0] + t_mid * (b[:, 0, 0] - a[:, 0, 0])
        p_mid = a[:, 0, 2] + t_mid * wrap_angle(b[:, 0, 2] - a[:, 0, 2])
        extra, epin, _, extra_pts = _pin_solutions(wide, circle, k_mid, p_mid, s1_samples, 16)
        if len(extra):
            guess = pts[gap[:, 0]] * (1 - t_mid[:, None, None]) + pts[gap[:, 1]] * t_mid[:, None, None]
            near = np.max(np.linalg.norm(extra_pts - guess[epin], axis=-1), axis=-1) <= _FINE_LINK_CM
            good = near & np.all(bound_slack(extra, robot) >= 0, axis=-1)
            ends = np.where(t_mid[epin] < 0.5, gap[epin, 0], gap[epin, 1])
            for i in np.nonzero(good)[0]:
                node = ends[i]
                if not valid[node]:  # the first sample found takes the node over
                    raw[node], pts[node], valid[node] = extra[i], extra_pts[i], True
    index = -np.ones(len(raw), dtype=int)
    index[valid] = np.arange(int(valid.sum()))
    links = pairs[valid[pairs[:, 0]] & valid[pairs[:, 1]]]
    kept = raw[valid]
    if len(kept):
        kept[:, 2, 2] = _phi_onto_circle(kept, circle, kept[0, 2, 0])
    return ExactSolutions(
        in_bounds_representation(kept, robot), cells[valid], branch[valid], kf, pf, periodic, index[links]
    )


def _wider_s1(robot: Robot, margin: float) -> Robot:
    """The robot with s1's range widened by ``margin`` of its width each side."""
    first = robot.sections[0]
    ds = margin * (first.length[1] - first.length[0])
    wide = Section(kappa=first.kappa, length=(max(first.length[0] - ds, 1e-6), first.length[1] + ds), phi=first.phi)
    return Robot((wide,) + robot.sections[1:], robot.width, robot.delta, robot.name)


_CROSS_PER_FAMILY = 256


def merge_through_s1(
    robot: Robot,
    circle: ObjectCircle,
    sol: ExactSolutions,
    labels: np.ndarray,
    k1_points: int = 121,
    s1_points: int = 57,
) -> np.ndarray:
    """Merge map families that are one family seen over (k1, s1).

    Where s1 changes fast with phi1, a family is a thin band in (k1, phi1)
    that the grid breaks into pieces, while over (k1, s1) it is a broad
    region: there phi1 follows in closed form (:func:`exact.phi1_roots`), so
    a (k1, s1) grid samples it densely.  Its valid solutions are linked like
    the map's (every branch present, nearest shape, :func:`families.neighbour_pairs`),
    each map solution is joined to the nearest of them within ``_FINE_LINK_CM``,
    and map families joined through them become one.  Families are only
    merged, never added.

    Parameters
    ----------
    sol : ExactSolutions
        The (k1, phi1) map.
    labels : (N,) int
        Its family labels.

    Returns
    -------
    (N,) int
        Labels after merging, renumbered by decreasing size.
    """
    if len(labels) == 0 or labels.max() == 0 or robot.n_sections != 3:
        return labels
    # Over the map's own k1 span (and a tenth of the range beyond): the links
    # that join its pieces run there.
    k_lo, k_hi = map_kappa1_range(robot)
    margin = 0.1 * (k_hi - k_lo)
    span = np.abs(sol.configs[:, 0, 0])
    lo, hi = max(k_lo, float(span.min()) - margin), min(k_hi, float(span.max()) + margin)
    k1_points = max(3, int(round(k1_points * (hi - lo) / max(k_hi - k_lo, 1e-12))))
    kg = np.linspace(lo, hi, k1_points)
    sg = np.linspace(*robot.sections[0].length, s1_points)
    ik, js = (a.reshape(-1) for a in np.meshgrid(np.arange(k1_points), np.arange(s1_points), indexing="ij"))
    cand = _candidates(circle, kg[ik], sg[js])
    node, branch = np.nonzero(cand["exists"])
    if len(node) == 0:
        return labels
    cells = np.stack([ik[node], js[node]], axis=-1)
    pts = np.stack([cand["p1"][node, branch], cand["p2"][node, branch]], axis=1)
    valid = np.all(
        section_slack(robot.sections[1], cand["kappa2"][node, branch], cand["s2"][node, branch]) >= 0, axis=-1
    )
    pairs = neighbour_pairs(pts, cells, (k1_points, s1_points), False, _FINE_LINK_CM, all_branches=True)
    pairs = pairs[valid[pairs[:, 0]] & valid[pairs[:, 1]]]
    valid_idx = np.nonzero(valid)[0]
    if len(valid_idx) == 0:
        return labels
    # A family needs one link to be merged: try at most _CROSS_PER_FAMILY of its members.
    members = np.concatenate(
        [
            idx[np.linspace(0, len(idx) - 1, min(len(idx), _CROSS_PER_FAMILY)).astype(int)]
            for idx in (np.nonzero(labels == f)[0] for f in range(int(labels.max()) + 1))
        ]
    )
    map_pts = frames_from_config(sol.configs[members]).points[:, 1:3]
    tree = cKDTree(pts[valid_idx].reshape(len(valid_idx), 6))
    # the largest point distance is at most the 6-D distance: a generous first cut, then the exact test
    dist, nearest = tree.query(map_pts.reshape(len(members), 6), distance_upper_bound=2 * _FINE_LINK_CM)
    hit = np.isfinite(dist)
    cross_map = members[hit]
    cross_s = valid_idx[nearest[hit]]
    close = np.max(np.linalg.norm(pts[cross_s] - map_pts[hit], axis=-1), axis=-1) <= _FINE_LINK_CM
    # one graph: map families (as their members' labels) and (k1, s1) solutions
    n_fam = int(labels.max()) + 1
    edges = [
        np.stack([labels[cross_map[close]], n_fam + cross_s[close]], axis=-1),
        n_fam + pairs,
    ]
    merged = components(n_fam + len(pts), np.concatenate(edges))[:n_fam]
    return ranked(merged[labels])
