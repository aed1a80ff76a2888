"""Grasps and approaches in clutter: seeded scenes of a shipped object on a support among boxes and cylinders.

    python benchmarks/bench_clutter.py [--scenes 100] [--planes 8] [--out results/clutter.md]

Each scene (seeded: scene k uses ``numpy.random.default_rng(k)``) takes a target from
``problems/objects/`` (in turn: bottle, box, disc, duck, mug), stands it upright (its file's
rotation replaced by a random turn about z), puts its grasp point at :data:`AT` and a support
under it (``--support``: 2 cm thick, three times its footprint), and sets 0, 2, 4 or 8 obstacles
(in turn) on the support around it: boxes and upright cylinders 3-10 cm wide and 5-25 cm tall, at
a random bearing and a random gap of 1-15 cm from the target's bounding box (overlapping ones
are drawn again).  For each scene the grasp search runs twice: on the target and its support
alone (the obstacle-free grasps), and in the whole scene; then the approach to the scene's best
grasp is planned (straight, reach-then-wrap, RRT-Connect).

Every grasp of the scene and every sample of its approach path is checked by this script's own
analytic signed distance (boxes and capped cylinders) at 256 backbone samples a section: none
may come nearer an obstacle than the tube's radius w/2 (a penetration).  The table gives, per
density: the share of targets with a free grasp and with a free approach, the share of the
obstacle-free grasps that the obstacles remove, the median and worst time of the scene's search
(and approach), and the penetrations found.  One picture: the densest scene with a grasp, its
approach path and the obstacles (``results/clutter.png``).
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import platform
import statistics
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import trimesh

from octgrasp_nlp.core.kinematics import backbone_points
from octgrasp_nlp.grasping.pipeline import grasp_object
from octgrasp_nlp.motion.approach import plan_approach
from octgrasp_nlp.objects.loading import load_object
from octgrasp_nlp.objects.obstacles import ObstacleModel
from octgrasp_nlp.objects.world import Obstacle, World

ROOT = Path(__file__).resolve().parents[1]
TARGETS = ("bottle", "box", "disc", "duck", "mug")
DENSITIES = (0, 2, 4, 8)
#: Where the target's grasp point goes, cm (reachable, and its support clear of the arm's base).
AT = (55.0, 10.0, 45.0)
WIDTH = 6.0
#: Slack of the penetration check, cm: a cylinder's mesh is a 64-gon, inside the analytic cylinder
#: by at most r (1 - cos(pi / 64)) = 0.006 cm for r = 5 cm.
TOLERANCE_CM = 0.01


def _box_sdf(points: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    q = np.abs(points - (lo + hi) / 2) - (hi - lo) / 2
    return np.linalg.norm(np.maximum(q, 0.0), axis=-1) + np.minimum(np.max(q, axis=-1), 0.0)


def _cylinder_sdf(points: np.ndarray, centre: np.ndarray, radius: float, half: float) -> np.ndarray:
    """Upright capped cylinder: distance, negative inside (analytic)."""
    d = points - centre
    q = np.stack([np.hypot(d[..., 0], d[..., 1]) - radius, np.abs(d[..., 2]) - half], axis=-1)
    return np.linalg.norm(np.maximum(q, 0.0), axis=-1) + np.minimum(np.max(q, axis=-1), 0.0)


class Shape:
    """An obstacle of a scene: its mesh and its own signed distance."""

    def __init__(self, name: str, kind: str, centre: np.ndarray, size: np.ndarray) -> None:
        self.name, self.kind, self.centre, self.size = name, kind, centre, size
        if kind == "box":
            self.mesh = trimesh.creation.box(extents=size)
        else:
            self.mesh = trimesh.creation.cylinder(radius=size[0] / 2, height=size[2], sections=64)
        self.mesh.apply_translation(centre)

    def sdf(self, points: np.ndarray) -> np.ndarray:
        if self.kind == "box":
            return _box_sdf(points, self.centre - self.size / 2, self.centre + self.size / 2)
        # the mesh is a 64-gon prism: its faces lie within (1 - cos(pi/64)) r inside the circle
        return _cylinder_sdf(points, self.centre, self.size[0] / 2, self.size[2] / 2)


def scene(k: int):
    """Scene ``k``: the target object (upright, turned, on its support) and its obstacles."""
    rng = np.random.default_rng(k)
    name, density = TARGETS[k % len(TARGETS)], DENSITIES[(k // len(TARGETS)) % len(DENSITIES)]
    turn = (0.0, 0.0, float(rng.uniform(-np.pi, np.pi)))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        toml = ROOT / "problems" / "objects" / f"{name}.toml"
        obj = load_object(toml, at=AT, rotation=turn, world=World(support=True))
    support = obj.obstacles[0]
    top = support.mesh.bounds[1][2]
    lo, hi = obj.mesh.bounds
    shapes = [Shape("support", "box", support.mesh.bounds.mean(axis=0), support.mesh.extents)]
    while len(shapes) < density + 1:
        width, height = rng.uniform(3, 10), rng.uniform(5, 25)
        kind = "box" if rng.random() < 0.5 else "cylinder"
        bearing, gap = rng.uniform(-np.pi, np.pi), rng.uniform(1, 15)
        direction = np.array([np.cos(bearing), np.sin(bearing)])
        # from the target's box centre out past its edge along the bearing, then the gap
        half = (hi[:2] - lo[:2]) / 2
        edge = np.min(np.where(np.abs(direction) > 1e-9, half / np.abs(direction), np.inf))
        xy = (lo[:2] + hi[:2]) / 2 + direction * (edge + gap + width / 2)
        size = np.array([width, width if kind == "cylinder" else rng.uniform(3, 10), height])
        candidate = Shape(f"{kind}{len(shapes)}", kind, np.array([*xy, top + height / 2]), size)
        clear = all(_disjoint(candidate, s) for s in shapes[1:])
        if clear and np.min(candidate.sdf(obj.mesh.vertices)) > 0.5:
            shapes.append(candidate)
    return name, density, obj, shapes


def _disjoint(a: Shape, b: Shape) -> bool:
    alo, ahi = a.mesh.bounds
    blo, bhi = b.mesh.bounds
    return bool(np.any(ahi < blo) or np.any(bhi < alo))


def penetrations(configs: np.ndarray, shapes: list[Shape]) -> tuple[int, float]:
    """How many of the configurations ((M, n, 3)) bring the tube (radius w/2) into an obstacle at
    any of 256 backbone samples a section, and the least margin found (cm)."""
    worst, count = np.inf, 0
    for config in configs:
        points = backbone_points(config, 256).reshape(-1, 3)
        margin = min(float(np.min(s.sdf(points))) for s in shapes) - WIDTH / 2
        worst = min(worst, margin)
        count += margin < -TOLERANCE_CM
    return count, worst


def run(k: int, planes: int) -> dict:
    name, density, obj, shapes = scene(k)
    world_obj = dataclasses.replace(obj, obstacles=tuple(Obstacle(s.name, s.mesh) for s in shapes))
    alone = grasp_object(obj, planes=planes, top=10)
    started = time.perf_counter()
    found = grasp_object(world_obj, planes=planes, top=10)
    search_s = time.perf_counter() - started
    free = {g.config.tobytes() for g in alone.grasps}
    kept = {g.config.tobytes() for g in found.grasps}
    row = dict(k=k, name=name, density=density, grasp=bool(found.grasps), approach=False, free=len(free))
    row.update(removed=len(free - kept), search_s=search_s, approach_s=0.0, status=found.status)
    bad, margin = penetrations(np.array([g.config for g in found.grasps]).reshape(-1, 3, 3), shapes)
    path = None
    if found.grasps:
        best = found.grasps[0]
        started = time.perf_counter()
        approach = plan_approach(found.object.mesh, found.robot, best.config, best.model.first_on_circle,
                                 world=ObstacleModel(found.object.obstacles))  # fmt: skip
        row["approach_s"] = time.perf_counter() - started
        row["approach"] = approach.chosen is not None
        if approach.path is not None:
            path = approach
            more, path_margin = penetrations(approach.path, shapes)
            bad, margin = bad + more, min(margin, path_margin)
    row.update(penetrating=bad, margin=margin, shapes=shapes, result=found, path=path)
    return row


def table(rows: list[dict]) -> str:
    lines = [
        "| obstacles | scenes | free grasp | free approach | obstacle-free grasps removed | median s | worst s "
        "| penetrating samples | least margin cm |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for density in DENSITIES:
        group = [r for r in rows if r["density"] == density]
        if not group:
            continue
        seconds = [r["search_s"] + r["approach_s"] for r in group]
        free = sum(r["free"] for r in group)
        removed = f"{sum(r['removed'] for r in group) / free:.0%} of {free}" if free else "n/a (none)"
        margins = [r["margin"] for r in group if np.isfinite(r["margin"])]
        least = f"{min(margins):.3f}" if margins else "-"
        lines.append(
            f"| {density} | {len(group)} | {sum(r['grasp'] for r in group) / len(group):.0%} "
            f"| {sum(r['approach'] for r in group) / len(group):.0%} | {removed} "
            f"| {statistics.median(seconds):.2f} | {max(seconds):.2f} | {sum(r['penetrating'] for r in group)} "
            f"| {least} |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, default=100)
    parser.add_argument("--planes", type=int, default=8)
    parser.add_argument("--out", default=str(ROOT / "results" / "clutter.md"))
    args = parser.parse_args(argv)
    rows = []
    for k in range(args.scenes):
        rows.append(run(k, args.planes))
        r = rows[-1]
        print(f"scene {k}: {r['name']}, {r['density']} obstacles: {r['status']}, approach {r['approach']}, "
              f"{r['search_s']:.1f} + {r['approach_s']:.1f} s, penetrating {r['penetrating']}", flush=True)  # fmt: skip
    text = table(rows)
    dense = [r for r in rows if r["path"] is not None]
    picture = ROOT / "results" / "clutter.png"
    if dense:
        pick = max(dense, key=lambda r: (r["density"], -r["k"]))
        circle = pick["result"].grasps[0].circle
        pick["path"].plot(picture, circle, f"scene {pick['k']}: {pick['name']} among {pick['density']} obstacles")
    command = f"python benchmarks/bench_clutter.py --scenes {args.scenes} --planes {args.planes}"
    machine = f"{platform.node()}, {os.cpu_count()} CPUs, {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}"
    Path(args.out).write_text(
        f"# Grasps in clutter\n\n`{command}` on {machine} (seeded scenes; times are wall times of the "
        f"scene's search and approach, on a machine shared with other jobs).\n\n{text}\n\n"
        f"Every grasp and every approach sample was checked by the benchmark's own analytic signed distance "
        f"at 256 backbone samples a section.\n\n![the densest scene with a grasp and its path](clutter.png)\n"
    )
    print(text)
    return 1 if any(r["penetrating"] for r in rows) else 0


if __name__ == "__main__":
    sys.exit(main())
