"""A searched path in configuration space: RRT-Connect, then shortcuts.

When neither fixed plan of :mod:`approach` is free, a path is searched for:
Kuffner and LaValle's RRT-Connect (ICRA 2000).  Two trees grow, one from
the start and one from the grasp; each step draws a configuration uniformly
inside the arm's ranges (phi over its range), *extends* one tree towards it
by at most :data:`STEP` in the metric of :mod:`metric` (each variable over
its range, phi over a full turn) and then *connects* the other tree to the
new node, extending it step by step until it arrives or is blocked; then
the trees swap roles.  Every edge is a straight line in configuration space
(:func:`configpath.interpolate`) and is kept only when ``edge_free`` accepts
it (the approach's penetration rule at its resolution, :mod:`approach`).
Once the trees meet, :data:`SHORTCUTS` random pairs of waypoints are joined
directly where that edge is free (shortcut smoothing), which removes most of
the random detours.

The draws come from ``numpy.random.default_rng(seed)``: the same inputs give
the same path.  The search stops after :data:`MAX_EDGES` edge checks (each
costs a few collision queries per backbone centimetre); not finding a path
then is an answer ("no free path found"), not a proof that none exists.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..core.metric import squared_distance
from ..core.robot import Robot
from .configpath import interpolate

#: Longest edge of a tree, in the metric (a twentieth of every range at once
#: moves the arm's tip about 10 cm).
STEP = 0.1
#: Edge checks at most, the shortcuts' included.
MAX_EDGES = 1500
#: Shortcut attempts after the trees meet.
SHORTCUTS = 40

#: ``edge_free(a, b)``: whether the straight line between two (n, 3)
#: configurations is free.
EdgeCheck = Callable[[np.ndarray, np.ndarray], bool]


@dataclass(frozen=True)
class SearchedPath:
    """The outcome of :func:`search_path`.

    Attributes
    ----------
    waypoints : (W, n, 3) float or None
        Start first, goal last; None when no path was found.
    edges_checked : int
        Edge checks made (the budget: :data:`MAX_EDGES` by default).
    tree_nodes : int
        Nodes of both trees when the search ended.
    """

    waypoints: np.ndarray | None
    edges_checked: int
    tree_nodes: int


class _Tree:
    """Nodes ((N, 3n) flat configurations) and each one's parent index."""

    def __init__(self, root: np.ndarray) -> None:
        self.nodes = [root.reshape(-1)]
        self.parents = [-1]

    def nearest(self, q: np.ndarray, robot: Robot) -> int:
        return int(np.argmin(squared_distance(np.array(self.nodes), q.reshape(-1), robot)))

    def add(self, q: np.ndarray, parent: int) -> int:
        self.nodes.append(q.reshape(-1))
        self.parents.append(parent)
        return len(self.nodes) - 1

    def branch(self, index: int) -> list[np.ndarray]:
        """The nodes from the root to ``index``."""
        out = []
        while index >= 0:
            out.append(self.nodes[index])
            index = self.parents[index]
        return out[::-1]


class _Search:
    """One RRT-Connect search: the two trees, the edge budget, the draws."""

    def __init__(self, robot: Robot, edge_free: EdgeCheck, seed: int, max_edges: int) -> None:
        self.robot, self.edge_free, self.max_edges = robot, edge_free, max_edges
        self.rng = np.random.default_rng(seed)
        self.edges = 0
        self.shape = (robot.n_sections, 3)

    def free(self, a: np.ndarray, b: np.ndarray) -> bool:
        self.edges += 1
        return self.edge_free(a.reshape(self.shape), b.reshape(self.shape))

    def draw(self) -> np.ndarray:
        """A configuration uniformly inside the arm's ranges, (n, 3)."""
        return self.rng.uniform(self.robot.lower, self.robot.upper)

    def steer(self, near: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, bool]:
        """The point at most STEP from ``near`` towards ``target``, and
        whether it is the target itself."""
        gap = math.sqrt(float(squared_distance(near, target.reshape(-1), self.robot)))
        if gap <= STEP:
            return target.reshape(-1), True
        moved = interpolate(near.reshape(self.shape), target.reshape(self.shape), np.array([STEP / gap]))[0]
        return moved.reshape(-1), False

    def extend(self, tree: _Tree, target: np.ndarray) -> tuple[int, bool]:
        """Grow ``tree`` one step towards ``target``: the new node's index
        (-1 when blocked) and whether it reached the target."""
        near = tree.nearest(target, self.robot)
        q, reached = self.steer(tree.nodes[near], target)
        if not self.free(tree.nodes[near], q):
            return -1, False
        return tree.add(q, near), reached

    def connect(self, tree: _Tree, target: np.ndarray) -> int:
        """Extend ``tree`` towards ``target`` until it arrives (the last
        node's index) or is blocked (-1)."""
        while self.edges < self.max_edges:
            index, reached = self.extend(tree, target)
            if index < 0 or reached:
                return index if reached else -1
        return -1

    def shortcut(self, path: list[np.ndarray]) -> list[np.ndarray]:
        """Random pairs of waypoints joined directly where that is free."""
        for _ in range(SHORTCUTS):
            if len(path) < 3 or self.edges >= self.max_edges:
                break
            i, j = sorted(self.rng.choice(len(path), size=2, replace=False))
            if j - i > 1 and self.free(path[i], path[j]):
                path = path[: i + 1] + path[j:]
        return path


def search_path(
    robot: Robot,
    start: np.ndarray,
    goal: np.ndarray,
    edge_free: EdgeCheck,
    seed: int = 0,
    max_edges: int = MAX_EDGES,
) -> SearchedPath:
    """A collision-free chain of straight lines from ``start`` to ``goal``
    (the module docstring).

    Parameters
    ----------
    robot : Robot
        Its ranges bound the draws.
    start, goal : (n, 3) float
        Both free (the caller's check).
    edge_free : callable
        ``edge_free(a, b) -> bool`` for two (n, 3) configurations.
    seed : int
        Seed of the draws.
    max_edges : int
        Edge checks at most (the shortcuts' included).

    Returns
    -------
    SearchedPath
    """
    search = _Search(robot, edge_free, seed, max_edges)
    trees = [_Tree(np.asarray(start, dtype=float)), _Tree(np.asarray(goal, dtype=float))]
    grow, other = 0, 1
    while search.edges < max_edges:
        index, _ = search.extend(trees[grow], search.draw())
        if index >= 0:
            met = search.connect(trees[other], trees[grow].nodes[index])
            if met >= 0:
                ends = [trees[grow].branch(index), trees[other].branch(met)]
                forward, backward = ends if grow == 0 else ends[::-1]
                # the two branches share the meeting node: keep it once
                path = search.shortcut(forward + backward[::-1][1:])
                nodes = sum(len(t.nodes) for t in trees)
                return SearchedPath(np.array(path).reshape(-1, *search.shape), search.edges, nodes)
        grow, other = other, grow
    return SearchedPath(None, search.edges, sum(len(t.nodes) for t in trees))
