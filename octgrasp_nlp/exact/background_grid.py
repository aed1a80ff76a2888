"""A cheap watch for grasps the planner's tracks do not follow.

Between full ``near`` searches the planner (:mod:`planner`) follows the
local minima of the distance it knows.  A new minimum can form anywhere in
a family as the circle moves, and only a search over the whole solution set
sees it.  :class:`BackgroundGrid` spreads such a search over the updates: Model-1
solutions in closed form (the grid of :mod:`k1s1_grid`: no root finding)
on a (k1, s1) grid over the k1 span the tracks occupy, four solutions per
node (two phi1 roots, two tangent points: four layers).  Each update
re-evaluates one interleaved slice of the grid's k1 rows (every
:data:`SLICES`-th: every :data:`SLICES` updates the whole grid has been
seen), the :data:`DENSE` rows either side of the answer's k1, and the rows
at k1's range ends (where the nearest grasp is often pressed); the
discrete local minima of the distance to the reference over the rows just
evaluated are the planner's candidates.  So are the solutions *born* at
*near* nodes: nodes whose section 2 was just outside its ranges (by at most
:data:`NEAR`) are re-evaluated every update, since as the circle moves a
family grows there, at a range's end, where the nearest grasp often lies.
A family also grows where phi1's roots appear (F's trigonometric polynomial
gains a double root): every update the whole grid's roots are tested (one
product of the nodes' section-1 terms, kept, with the circle's), and the
nodes where they have just appeared are evaluated, their solutions born
there candidates too.  Grasps can also lie between the nodes, in a sliver
at a corner of ranges; the nodes beside such a sliver hold section 2 just
outside its ranges, and :meth:`BackgroundGrid.slivers` offers them (section 2
set onto its ranges) as starts.  When a track nears the edge of the span,
the grid is moved and evaluated whole.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from ..core.circle import ObjectCircle
from ..core.metric import canonical_distance
from ..core.models import GraspModel, on_circle_curvature
from ..core.representation import section_slack, shapes_once_kappa_range
from ..core.robot import Robot
from .cospherical import has_phi1_roots, trig_basis
from .k1s1_grid import K1S1Grid
from .resolutions import BACKGROUND_GRID

#: The grid: k1 rows, s1 columns over s1's range (:data:`resolutions.BACKGROUND_GRID`).
ROWS, COLUMNS = BACKGROUND_GRID
#: Interleaved slices of rows, one refreshed per update (24: on
#: bench_planner's six fixed-reference runs 1195 of 1200 answers were equal
#: with 16 slices, 1194 with 24, and 24 cost 0.4 ms less per update).
SLICES = 24
#: Rows on each side of the answer's k1 re-evaluated every update as well:
#: a second minimum can form next to the answer's (0.04-0.11 away in the
#: metric, in the same rows), too close for the slice's rows to resolve.
DENSE = 2
#: A node whose section 2 is outside its ranges by at most this (fractions
#: of each range, :func:`representation.section_slack`) is *near*: as the
#: circle moves a solution can be born there, at a range's end, and be the
#: nearest at once; near nodes are re-evaluated every update.
NEAR = 0.1
#: A solution whose section 2 is outside its ranges by at most this (a
#: fraction of each range, as :data:`NEAR`), at a node with no grasp beside
#: it in its layer, may hide a *sliver*: grasps between the grid's nodes at a
#: corner of ranges (seen: s1 and s2 at their upper ends, k1 within 1e-4 1/cm
#: of where phi1's roots appear, narrower than a row).
SLIVER = 0.01
#: The span's reach around the tracks, as a fraction of k1's range (at least
#: half the span of the last family map); the grid moves when a track comes
#: within :data:`EDGE` of the span's width from an end.
MARGIN = 1.0
EDGE = 0.2


@dataclass
class BackgroundGrid:
    """Closed-form samples of a 3-section arm's Model-1 solutions on a
    (k1, s1) grid (:class:`k1s1_grid.K1S1Grid`), refreshed one slice per update.

    Parameters
    ----------
    robot : Robot
    model : GraspModel
        Model 1, general situation.

    Attributes
    ----------
    grid : K1S1Grid
        The grid's axes: :attr:`kappa1` over the tracks' span, :attr:`s1_axis`.
    configs : (ROWS, COLUMNS, 4, 3, 3) float
        The stored solutions (NaN where none is valid).
    near : (ROWS, COLUMNS) bool
        Near nodes (:data:`NEAR`), re-evaluated every update.
    s1_axis : (COLUMNS,) float
        The grid's s1 values over section 1's length range, cm.
    rooted : (ROWS, COLUMNS) bool
        Where phi1 had roots at the last update: a node where they appear
        is evaluated at once.
    """

    robot: Robot
    model: GraspModel
    grid: K1S1Grid = field(init=False)
    configs: np.ndarray = field(default_factory=lambda: np.zeros(0), init=False)
    turn: int = field(default=0, init=False)
    reach: float = field(default=0.0, init=False)
    placed: int = field(default=0, init=False)
    fresh: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int), init=False)
    near: np.ndarray = field(default_factory=lambda: np.zeros((ROWS, COLUMNS), dtype=bool), init=False)
    born: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int), init=False)
    rooted: np.ndarray = field(default_factory=lambda: np.zeros((ROWS, COLUMNS), dtype=bool), init=False)
    _outside: tuple | None = field(default=None, init=False, repr=False)  # the last evaluation's, for slivers()
    _basis: np.ndarray = field(default_factory=lambda: np.zeros((0, 9)), init=False, repr=False)  # (ROWS * COLUMNS, 9)

    def __post_init__(self) -> None:
        self.grid = K1S1Grid.over(self.robot, np.zeros(0), COLUMNS, self.model)  # placed by reset()

    @property
    def kappa1(self) -> np.ndarray:
        """(ROWS,) float, 1/cm: the grid's k1 rows (none before it is placed)."""
        return self.grid.kappa1

    @property
    def s1_axis(self) -> np.ndarray:
        """(COLUMNS,) float, cm: the grid's s1 values over section 1's length range."""
        return self.grid.s1

    def reset(self, circle: ObjectCircle, kappa1_seen: np.ndarray) -> None:
        """Place the grid over the k1 span of a family map's members
        ((N,) float, 1/cm; the whole range when empty) and evaluate it whole."""
        k_lo, k_hi = shapes_once_kappa_range(self.robot.sections[0])
        seen = np.abs(np.asarray(kappa1_seen, dtype=float))
        if len(seen) == 0:
            seen = np.array([k_lo, k_hi])
        self.reach = MARGIN * (k_hi - k_lo) + 0.5 * float(seen.max() - seen.min())
        self._place(circle, 0.5 * float(seen.max() + seen.min()))

    def update(self, circle: ObjectCircle, kappa1_tracks: np.ndarray, answer_kappa1: float | None = None) -> None:
        """Refresh this update's slice for the circle, with the :data:`DENSE`
        rows either side of ``answer_kappa1`` (1/cm), or move the grid to the
        tracks (k1 of each, (T,) float) and evaluate it whole when one of them
        is near the span's edge."""
        k = np.abs(np.asarray(kappa1_tracks, dtype=float))
        lo, hi = (float(self.kappa1[0]), float(self.kappa1[-1])) if len(self.kappa1) else (0.0, 0.0)
        edge = EDGE * (hi - lo)
        k_lo, k_hi = shapes_once_kappa_range(self.robot.sections[0])
        near_edge = (k.min() < lo + edge and lo > k_lo) or (k.max() > hi - edge and hi < k_hi) if len(k) else False
        if near_edge or len(self.kappa1) == 0:
            self._place(circle, 0.5 * float(k.min() + k.max()) if len(k) else 0.5 * (lo + hi))
            return
        rows = np.arange(self.turn % SLICES, ROWS, SLICES)
        self.turn += 1
        # the rows at k1's range ends too: a nearest grasp pressed against k1's bound
        ends = [r for r, at_end in ((0, lo <= k_lo), (ROWS - 1, hi >= k_hi)) if at_end]
        rows = np.union1d(rows, np.array(ends, dtype=int))
        if answer_kappa1 is not None:  # every row near the answer's: a second minimum there
            at = int(np.argmin(np.abs(self.kappa1 - abs(answer_kappa1))))
            rows = np.union1d(rows, np.arange(max(0, at - DENSE), min(ROWS, at + DENSE + 1)))
        # Where phi1's roots appear a family grows too, not only at near
        # nodes; the test is cheap enough for the whole grid every update.
        rooted = has_phi1_roots(self._basis, circle).reshape(ROWS, COLUMNS)
        appeared, vanished = rooted & ~self.rooted, self.rooted & ~rooted
        self.rooted = rooted
        self.configs[vanished], self.near[vanished] = np.nan, False  # no solution there any more
        watched = self.near | appeared
        watched[rows] = False
        row, col = np.nonzero(watched)
        before = np.any(np.isfinite(self.configs[row, col, :, 0, 0]), axis=-1)  # (K,): a solution held
        self._evaluate(circle, rows, (row, col))  # one evaluation: most of its cost is per call
        layer = np.isfinite(self.configs[row, col, :, 0, 0]) & ~before[:, None]  # (K, 4): born here
        k, lay = np.nonzero(layer)
        self.born = (row[k] * COLUMNS + col[k]) * 4 + lay

    def minima(self, readings: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The stored solutions at discrete local minima of the distance to a
        reference (its :func:`metric.representations`), nearest first.

        Returns
        -------
        configs : (M, 3, 3) float
        distances : (M,) float
        cells : (M,) int
            Flat indices of their grid cells (valid until the grid moves:
            :attr:`placed` counts the moves).
        """
        if self.configs.size == 0:
            return np.zeros((0, 3, 3)), np.zeros(0), np.zeros(0, dtype=int)
        # Only the rows evaluated last: rows of different ages (circles) side
        # by side make minima of their own.
        cell = np.arange(self.configs[..., 0, 0].size).reshape(self.configs.shape[:3])[self.fresh].reshape(-1)
        flat = self.configs[self.fresh].reshape(-1, 3, 3)
        valid = np.all(np.isfinite(flat), axis=(1, 2))
        dist = np.full(len(flat), np.inf)
        if valid.any():
            dist[valid] = canonical_distance(flat[valid], readings, self.robot)
        grid = dist.reshape((len(self.fresh),) + self.configs.shape[1:3])
        lowest = ndimage.minimum_filter(grid, size=(3, 3, 1), mode="constant", cval=np.inf)
        local = np.nonzero(np.isfinite(grid.reshape(-1)) & (grid.reshape(-1) <= lowest.reshape(-1)))[0]
        local = local[np.argsort(dist[local], kind="stable")]
        return flat[local], dist[local], cell[local]

    def births(self, readings: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The solutions born at near nodes outside this update's rows (none
        held there at the last evaluation), nearest the reference first: as
        :meth:`minima`."""
        flat = self.configs.reshape(-1, 3, 3)[self.born]
        dist = canonical_distance(flat, readings, self.robot) if len(flat) else np.zeros(0)
        order = np.argsort(dist, kind="stable")
        return flat[order], dist[order], self.born[order]

    def slivers(self, readings: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Starts that may lead to a sliver (:data:`SLIVER`): the last
        evaluation's solutions just outside section 2's ranges, section 2 set
        onto them, at nodes with no grasp held beside them in their layer;
        nearest the reference first, as :meth:`minima`."""
        none = np.zeros((0, 3, 3)), np.zeros(0), np.zeros(0, dtype=int)
        if self._outside is None or not self._outside[2].any():
            return none
        circle, found, pick, (row, col) = self._outside
        r, c, layer = row[found["node"][pick]], col[found["node"][pick]], found["layer"][pick]
        held = np.isfinite(self.configs[..., 0, 0])
        beside = np.zeros(len(r), dtype=bool)
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                beside |= held[np.clip(r + dr, 0, ROWS - 1), np.clip(c + dc, 0, COLUMNS - 1), layer]
        if beside.all():
            return none
        lonely = pick.copy()
        lonely[pick] = ~beside
        flat, node, layer = self._assemble(circle, found, lonely, (row, col), onto_ranges=True)
        cells = (row[node] * COLUMNS + col[node]) * 4 + layer
        dist = canonical_distance(flat, readings, self.robot) if len(flat) else np.zeros(0)
        order = np.argsort(dist, kind="stable")
        return flat[order], dist[order], cells[order]

    def neighbours(self, cell: int) -> list[int]:
        """The flat cell and its neighbours (rows +-1 and +-SLICES, columns
        +-1, the same layer): where its minimum drifts to next time, in its
        slice or, for a dense row or a near node, beside it."""
        row, rest = divmod(int(cell), COLUMNS * 4)
        col, layer = divmod(rest, 4)
        return [
            (r * COLUMNS + c) * 4 + layer
            for r in (row - SLICES, row - 1, row, row + 1, row + SLICES)
            for c in (col - 1, col, col + 1)
            if 0 <= r < ROWS and 0 <= c < COLUMNS
        ]

    def _place(self, circle: ObjectCircle, centre: float) -> None:
        k_lo, k_hi = shapes_once_kappa_range(self.robot.sections[0])
        kappa1 = np.linspace(max(k_lo, centre - self.reach), min(k_hi, centre + self.reach), ROWS)
        self.grid = K1S1Grid(self.robot, kappa1, self.grid.s1, self.model)
        self.configs = np.full((ROWS, COLUMNS, 4, 3, 3), np.nan)
        self.near = np.zeros((ROWS, COLUMNS), dtype=bool)
        self.born = np.zeros(0, dtype=int)
        self.turn = 0
        self.placed += 1
        self._evaluate(circle, np.arange(ROWS))
        # section 1's tip terms at every node, for the roots' test
        k1, s1 = np.meshgrid(self.kappa1, self.s1_axis, indexing="ij")
        self._basis = trig_basis(k1.reshape(-1), s1.reshape(-1))
        self.rooted = has_phi1_roots(self._basis, circle).reshape(ROWS, COLUMNS)

    def _evaluate(self, circle: ObjectCircle, rows: np.ndarray, nodes: tuple | None = None) -> None:
        """Every valid solution at the grid's nodes of these rows, and at
        ``nodes`` (row and column indices, (K,) each), stored; the rows are
        this update's fresh ones (:meth:`minima`)."""
        self.fresh = rows
        row, col = (a.reshape(-1) for a in np.meshgrid(rows, np.arange(COLUMNS), indexing="ij"))
        if nodes is not None:
            row, col = np.concatenate([row, nodes[0]]), np.concatenate([col, nodes[1]])
        self._evaluate_nodes(circle, row, col)

    def _evaluate_nodes(self, circle: ObjectCircle, row: np.ndarray, col: np.ndarray) -> None:
        """Every valid solution at these nodes ((K,) row and column indices)
        stored, and which of them are near (:data:`NEAR`)."""
        self.configs[row, col] = np.nan
        self.near[row, col] = False
        self._outside = None
        kappa3 = on_circle_curvature(self.robot, self.model, circle.radius)
        if kappa3 is None or len(row) == 0:
            return
        found = self.grid.solutions(circle, row, col)
        slack = np.min(section_slack(self.robot.sections[1], found["kappa2"], found["s2"]), axis=-1)  # (M,)
        # a node is near when any of its solutions is (several share a node: or.at, not |=)
        np.logical_or.at(self.near, (row[found["node"]], col[found["node"]]), (slack < 0) & (slack >= -NEAR))
        # section 2 inside its ranges, loosely: in_bounds_representation decides exactly
        configs, node, layer = self._assemble(circle, found, slack >= -1e-6, (row, col))
        self.configs[row[node], col[node], layer] = configs
        # kept for slivers(), which assembles only the few it offers
        self._outside = (circle, found, (slack < -1e-6) & (slack >= -SLIVER), (row, col))

    def _assemble(
        self, circle: ObjectCircle, found: dict, pick: np.ndarray, nodes: tuple, onto_ranges: bool = False
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The picked closed-form solutions ((M,) bool over ``found``) as
        configurations in their in-range reading (phi3 from the solutions'
        vectors: :meth:`K1S1Grid.configurations`), with their nodes (indices
        into ``nodes``, the evaluated rows and columns) and layers; those
        with no such reading left out.  ``onto_ranges``: section 2's
        curvature and length first set onto their ranges (a start, no
        longer a solution)."""
        node, layer = found["node"][pick], found["layer"][pick]
        configs = self.grid.configurations(circle, found, nodes, pick, "tip vectors", onto_ranges)
        ok = np.all(np.isfinite(configs), axis=(1, 2))
        return configs[ok], node[ok], layer[ok]
