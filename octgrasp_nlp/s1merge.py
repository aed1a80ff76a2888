"""Families broken on the (k1, phi1) grid, merged through a (k1, s1) grid.

Where s1 changes fast with phi1 (seen on one of ten random circles: tens of
cm of s1 per 0.07 rad of phi1) a family is a band a few fine nodes wide in
(k1, phi1) that the grid breaks into pieces.  Over (k1, s1) the same family
is broad, and there phi1 follows in closed form, so a (k1, s1) grid of
closed-form solutions is linked the same way and map families joined
through it are merged.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from .circle import ObjectCircle
from .closedform import candidates
from .families import LINK_CM, components, neighbour_pairs, ranked
from .gridsolutions import GridSolutions
from .kinematics import frames_from_config
from .representation import section_slack, shapes_once_kappa_range
from .robot import Robot

#: A family needs one link to be merged: at most this many of its members are tried.
_CROSS_PER_FAMILY = 256


def _s1_grid(
    robot: Robot, circle: ObjectCircle, k1_span: tuple[float, float], k1_points: int, s1_points: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every closed-form solution on a (k1, s1) grid over ``k1_span`` and
    s1's range, and the links between valid neighbours.

    Returns
    -------
    points : (M, 2, 3) float
        p1 and p2 of each solution, cm.
    valid : (M,) bool
        Section 2 inside its ranges (sections 1 and 3 are by construction).
    pairs : (L, 2) int
        Links between valid solutions of one branch.
    """
    kg = np.linspace(*k1_span, k1_points)
    sg = np.linspace(*robot.sections[0].length, s1_points)
    ik, js = (a.reshape(-1) for a in np.meshgrid(np.arange(k1_points), np.arange(s1_points), indexing="ij"))
    cand = candidates(circle, kg[ik], sg[js])
    node, branch = np.nonzero(cand["exists"])
    cells = np.stack([ik[node], js[node]], axis=-1)
    pts = np.stack([cand["p1"][node, branch], cand["p2"][node, branch]], axis=1)
    valid = np.all(
        section_slack(robot.sections[1], cand["kappa2"][node, branch], cand["s2"][node, branch]) >= 0, axis=-1
    )
    if len(node) == 0:
        return pts, valid, np.zeros((0, 2), int)
    pairs = neighbour_pairs(pts, cells, (k1_points, s1_points), False, LINK_CM, all_branches=True)
    return pts, valid, pairs[valid[pairs[:, 0]] & valid[pairs[:, 1]]]


def merge_through_s1(
    robot: Robot,
    circle: ObjectCircle,
    sol: GridSolutions,
    labels: np.ndarray,
    k1_points: int = 121,
    s1_points: int = 57,
) -> np.ndarray:
    """Merge map families that are one family seen over (k1, s1).

    The (k1, s1) grid's valid solutions are linked like the map's; each map
    solution is joined to the nearest of them within :data:`families.LINK_CM`,
    and map families joined through them become one (never added).

    Parameters
    ----------
    sol : GridSolutions
        The (k1, phi1) map.
    labels : (N,) int
        Its family labels.
    k1_points, s1_points : int
        The (k1, s1) grid's size (k1's over its whole range; the part used).

    Returns
    -------
    (N,) int
        Labels after merging, renumbered by decreasing size.
    """
    if len(labels) == 0 or labels.max() == 0:
        return labels
    # Over the map's own k1 span (and a tenth of the range beyond): the links
    # that join its pieces run there.
    k_lo, k_hi = shapes_once_kappa_range(robot.sections[0])
    margin = 0.1 * (k_hi - k_lo)
    span = np.abs(sol.configs[:, 0, 0])
    lo, hi = max(k_lo, float(span.min()) - margin), min(k_hi, float(span.max()) + margin)
    k1_points = max(3, int(round(k1_points * (hi - lo) / max(k_hi - k_lo, 1e-12))))
    pts, valid, pairs = _s1_grid(robot, circle, (lo, hi), k1_points, s1_points)
    valid_idx = np.nonzero(valid)[0]
    if len(valid_idx) == 0:
        return labels
    members = np.concatenate(
        [
            idx[np.linspace(0, len(idx) - 1, min(len(idx), _CROSS_PER_FAMILY)).astype(int)]
            for idx in (np.nonzero(labels == f)[0] for f in range(int(labels.max()) + 1))
        ]
    )
    map_pts = frames_from_config(sol.configs[members]).points[:, 1:3]
    tree = cKDTree(pts[valid_idx].reshape(len(valid_idx), 6))
    # the largest point distance is at most the 6-D distance: a generous first cut, then the exact test
    dist, nearest = tree.query(map_pts.reshape(len(members), 6), distance_upper_bound=2 * LINK_CM)
    hit = np.isfinite(dist)
    cross_map = members[hit]
    cross_s = valid_idx[nearest[hit]]
    close = np.max(np.linalg.norm(pts[cross_s] - map_pts[hit], axis=-1), axis=-1) <= LINK_CM
    # one graph: map families (as their members' labels) and (k1, s1) solutions
    n_fam = int(labels.max()) + 1
    edges = [np.stack([labels[cross_map[close]], n_fam + cross_s[close]], axis=-1), n_fam + pairs]
    merged = components(n_fam + len(pts), np.concatenate(edges))[:n_fam]
    return ranked(merged[labels])
