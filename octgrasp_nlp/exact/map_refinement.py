"""The adaptive family map: every Model-1 solution over (k1, phi1), fine only where needed.

1. A coarse pass over the whole box finds every geometric solution, inside
   the ranges or not (s1 sampled beyond each bound), and how far inside each
   range it is (:func:`representation.bound_slack`).
2. Neighbouring coarse solutions of one branch are linked; a family lies
   near a coarse node when a solution there is valid, or when along a link
   the linearly interpolated slacks are all >= 0 somewhere: a family
   squeezed between two bounds, thinner than a coarse step (seen: 0.006 rad
   wide in phi1 between s1 >= 28 and s2 >= 26.5), is caught where it
   crosses a link.
3. Those nodes and their 8 neighbours are refined on a fine grid containing
   k1's bounds (where thin families sit); the same interpolation along fine
   links whose ends are both invalid gives the pin of an extra solve, so
   that families thinner than a fine step are sampled too (counted at the
   nearer node).

Families are then the connected components of the fine links (:mod:`familymap`).
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from ..core.circle import ObjectCircle
from ..core.kinematics import wrap_to_pi
from ..core.representation import bound_slack, in_bounds_representation
from ..core.robot import Robot, Section
from .cospherical import phi_onto_circle, pin_solutions
from .families import COARSE_LINK_CM, LINK_CM, neighbour_pairs
from .k1phi1_grid import GridSolutions, default_grid
from .resolutions import MAP_COARSE, ROOT_ITERATIONS, S1_SAMPLES, SOLVE_REFINE


def feasible_interval(slack_a: np.ndarray, slack_b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The part [t_lo, t_hi] of [0, 1] where every linearly interpolated
    slack ``(1 - t) a + t b`` is >= 0 (empty when t_lo > t_hi).

    Parameters
    ----------
    slack_a, slack_b : (L, G) float

    Returns
    -------
    t_lo, t_hi : (L,) float
    """
    with np.errstate(invalid="ignore", divide="ignore"):
        cross = slack_a / (slack_a - slack_b)
    rising = (slack_a < 0) & (slack_b >= 0)
    falling = (slack_a >= 0) & (slack_b < 0)
    never = (slack_a < 0) & (slack_b < 0)
    t_lo = np.max(np.where(rising, cross, np.where(never, np.inf, 0.0)), axis=-1)
    t_hi = np.min(np.where(falling, cross, np.where(never, -np.inf, 1.0)), axis=-1)
    return t_lo, t_hi


def wider_s1(robot: Robot, margin: float) -> Robot:
    """The robot with s1's range widened by ``margin`` of its width each side."""
    first = robot.sections[0]
    ds = margin * (first.length[1] - first.length[0])
    wide = Section(kappa=first.kappa, length=(max(first.length[0] - ds, 1e-6), first.length[1] + ds), phi=first.phi)
    return Robot((wide,) + robot.sections[1:], robot.width, robot.delta, robot.name)


def _coarse_activity(
    robot: Robot, circle: ObjectCircle, coarse: tuple[int, int], s1_samples: int, s1_margin: float
) -> np.ndarray:
    """Coarse nodes near a family: (K, P) bool.

    A node is active when a solution there is valid, or when along a link
    from it the interpolated bound slacks are all >= 0 somewhere (a family
    thinner than a coarse step crossing the link).
    """
    periodic = robot.sections[0].full_turn
    kc, pc = default_grid(robot, *coarse)
    nodes_c = np.stack(np.meshgrid(np.arange(len(kc)), np.arange(len(pc)), indexing="ij"), axis=-1).reshape(-1, 2)
    # The coarse pass looks far beyond s1's range: in steep families s1 moves
    # by tens of cm over one coarse phi1 step.
    raw, pin, _, raw_pts = pin_solutions(
        wider_s1(robot, 3 * s1_margin),
        circle,
        kc[nodes_c[:, 0]],
        pc[nodes_c[:, 1]],
        max(24, s1_samples),
        ROOT_ITERATIONS,
    )
    cells = nodes_c[pin]
    active = np.zeros(coarse, dtype=bool)
    if len(raw) == 0:
        return active
    slack = bound_slack(raw, robot)
    ok = np.all(slack >= 0, axis=-1)
    active[cells[ok, 0], cells[ok, 1]] = True
    pairs = neighbour_pairs(raw_pts, cells, coarse, periodic, COARSE_LINK_CM, all_branches=True)
    if len(pairs):
        t_lo, t_hi = feasible_interval(slack[pairs[:, 0]], slack[pairs[:, 1]])
        crossing = pairs[t_lo <= t_hi]
        for end in (0, 1):
            active[cells[crossing[:, end], 0], cells[crossing[:, end], 1]] = True
    return active


def _fine_nodes(active: np.ndarray, refine: int, periodic: bool, fine_shape: tuple[int, int]) -> np.ndarray:
    """Fine-grid nodes (M, 2) int around the active coarse nodes and their 8
    neighbours, ``refine`` fine steps per coarse step."""
    # Dilate by one coarse node (8-neighbourhood), wrapping around in phi1.
    pad = np.pad(active, ((0, 0), (1, 1)), mode="wrap" if periodic else "constant")
    active = ndimage.binary_dilation(pad, structure=np.ones((3, 3), bool))[:, 1:-1]
    ci, cj = np.nonzero(active)
    offsets = np.arange(-(refine // 2), refine - refine // 2)
    fi = np.broadcast_to(ci[:, None, None] * refine + offsets[None, :, None], (len(ci), refine, refine)).reshape(-1)
    fj = np.broadcast_to(cj[:, None, None] * refine + offsets[None, None, :], (len(cj), refine, refine)).reshape(-1)
    if periodic:
        fj = fj % fine_shape[1]
    ok = (fi >= 0) & (fi < fine_shape[0]) & (fj >= 0) & (fj < fine_shape[1])
    return np.unique(np.stack([fi[ok], fj[ok]], axis=-1), axis=0)


def _fill_slivers(
    wide: Robot,
    robot: Robot,
    circle: ObjectCircle,
    raw: np.ndarray,
    pts: np.ndarray,
    valid: np.ndarray,
    slack: np.ndarray,
    pairs: np.ndarray,
    s1_samples: int,
) -> None:
    """Slivers thinner than a fine step, in place: a link whose ends are both
    invalid but whose interpolated slacks are all >= 0 somewhere gets an exact
    solve at that pin; a valid solution there takes over the nearer end
    (same branch): ``raw``, ``pts`` and ``valid`` are updated."""
    gap = pairs[~valid[pairs[:, 0]] & ~valid[pairs[:, 1]]]
    if len(gap):
        t_lo, t_hi = feasible_interval(slack[gap[:, 0]], slack[gap[:, 1]])
        crossing = t_lo <= t_hi
        gap, t_mid = gap[crossing], 0.5 * (t_lo[crossing] + t_hi[crossing])
    if len(gap) == 0:
        return
    a, b = raw[gap[:, 0]], raw[gap[:, 1]]
    k_mid = a[:, 0, 0] + t_mid * (b[:, 0, 0] - a[:, 0, 0])
    p_mid = wrap_to_pi(a[:, 0, 2] + t_mid * wrap_to_pi(b[:, 0, 2] - a[:, 0, 2]))  # phi1 in [-pi, pi)
    extra, epin, _, extra_pts = pin_solutions(wide, circle, k_mid, p_mid, s1_samples, ROOT_ITERATIONS)
    if len(extra) == 0:
        return
    guess = pts[gap[:, 0]] * (1 - t_mid[:, None, None]) + pts[gap[:, 1]] * t_mid[:, None, None]
    near = np.max(np.linalg.norm(extra_pts - guess[epin], axis=-1), axis=-1) <= LINK_CM
    good = near & np.all(bound_slack(extra, robot) >= 0, axis=-1)
    ends = np.where(t_mid[epin] < 0.5, gap[epin, 0], gap[epin, 1])
    for i in np.nonzero(good)[0]:
        node = ends[i]
        if not valid[node]:  # the first sample found takes the node over
            raw[node], pts[node], valid[node] = extra[i], extra_pts[i], True


def adaptive_map(
    robot: Robot,
    circle: ObjectCircle,
    coarse: tuple[int, int] = MAP_COARSE,
    refine: int = SOLVE_REFINE,
    s1_samples: int = S1_SAMPLES,
    s1_margin: float = 0.5,
) -> GridSolutions:
    """Every Model-1 solution on a fine (k1, phi1) grid, evaluated only where
    needed (the module docstring's three steps).  k1 covers
    :func:`representation.shapes_once_kappa_range` (each shape once).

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
    GridSolutions
        On the fine grid of ``(coarse[0] - 1) * refine + 1`` by
        ``coarse[1] * refine`` nodes (for the defaults 321 x 720; phi1
        periodic when its range is full).
    """
    periodic = robot.sections[0].full_turn
    kf, pf = default_grid(robot, (coarse[0] - 1) * refine + 1, coarse[1] * refine)
    if not periodic:
        pc = default_grid(robot, *coarse)[1]
        pf = np.linspace(pc[0], pc[-1], (coarse[1] - 1) * refine + 1)
    active = _coarse_activity(robot, circle, coarse, s1_samples, s1_margin)
    if not active.any():
        return GridSolutions.empty(kf, pf, periodic)
    fine_shape = (len(kf), len(pf))
    nodes = _fine_nodes(active, refine, periodic, fine_shape)
    wide = wider_s1(robot, s1_margin)
    samples = int(round(s1_samples * (1 + 2 * s1_margin)))
    raw, pin, branch, pts = pin_solutions(wide, circle, kf[nodes[:, 0]], pf[nodes[:, 1]], samples, 16)
    if len(raw) == 0:
        return GridSolutions.empty(kf, pf, periodic)
    cells = nodes[pin].reshape(-1, 2)
    slack = bound_slack(raw, robot)
    valid = np.all(slack >= 0, axis=-1)
    pairs = neighbour_pairs(pts, cells, fine_shape, periodic, LINK_CM, all_branches=True)
    _fill_slivers(wide, robot, circle, raw, pts, valid, slack, pairs, s1_samples)
    index = -np.ones(len(raw), dtype=int)
    index[valid] = np.arange(int(valid.sum()))
    links = pairs[valid[pairs[:, 0]] & valid[pairs[:, 1]]]
    kept = raw[valid]
    if len(kept):
        kept[:, 2, 2] = phi_onto_circle(kept, circle, kept[0, 2, 0])
    return GridSolutions(
        in_bounds_representation(kept, robot), cells[valid], branch[valid], kf, pf, periodic, index[links]
    )
