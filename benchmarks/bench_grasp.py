"""Time the complete grasp search on 13 objects, in seconds and in units of a fixed workload.

    python benchmarks/bench_grasp.py [--planes 256] [--repeat 1] [--only NAME ...] [--check]

The objects (:data:`OBJECTS`): the five of ``problems/objects/`` (disc, box, mug, bottle, duck;
``benchmarks/make_objects.py``) as their files pose them; three built here, a thin disc (radius 13
cm, 8 cm thick, 96 sections) searched with ``wrap=1.0``, a torus and a cereal-box-like box; and five
meshes of pybullet_data as shipped (the duck, the teddy, the soccer ball, the torus, the bunny; in
metres, at their own origins), each read with ``units="m"`` and a ``scale`` that makes it 30-40 cm
long, its centre of mass put ``at`` (30, 37.5, 60) cm, where the OctArm wraps objects of that size
(docs/objects.md, "Your own mesh").  An object whose file is missing (pybullet not installed) is
named and skipped.

For each object, after one warm-up of the process (CasADi's solvers, the pool's imports): one unit
(``benchmarks/units.py``: the median of 5 runs of a fixed numpy workload), the median wall time of
``grasp_object`` over ``--repeat`` runs with one worker and with two, a unit again, the search's
counts, and whether both gave the same JSON (without timing).  ``units`` is the one-worker time
over the mean of the two units.  Goals (issue 24): one worker within 10 units for every object, the
same JSON for 1 and 2 workers; ``--check`` exits 1 when one is missed.  The table is also
``results/grasps.md``'s "Speed" section (``python benchmarks/make_results.py --only grasps``).
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np
import trimesh

from octgrasp_nlp import GraspObject, grasp_object, load_object
from octgrasp_nlp.objects.loading import make_object

sys.path.insert(0, str(Path(__file__).resolve().parent))
from units import unit_seconds  # noqa: E402  (benchmarks/units.py)

ROOT = Path(__file__).resolve().parents[1]
TARGET_UNITS = 10.0
#: Where the built and pybullet objects' centres of mass go, cm (docs/objects.md, "Placement").
AT = (30.0, 37.5, 60.0)


def pybullet_data() -> Path | None:
    """pybullet_data's folder, or None without pybullet."""
    try:
        import pybullet_data as data  # deferred: an optional package, only for its meshes
    except ImportError:
        return None
    return Path(data.getDataPath())


@dataclass(frozen=True)
class Bench:
    """One benchmark object: its name, how it is made, and the search's own settings."""

    name: str
    about: str
    load: Callable[[], GraspObject | None]  # None: its file is missing
    settings: dict[str, Any] = field(default_factory=dict)


def _shipped(name: str) -> Callable[[], GraspObject]:
    return lambda: load_object(ROOT / "problems" / "objects" / f"{name}.toml")


def _built(name: str, mesh: Callable[[], trimesh.Trimesh], rotation: tuple[float, float, float]):
    return lambda: make_object(mesh(), at=np.array(AT), rotation=np.array(rotation), name=name)


def _pybullet(relative: str, scale: float, rotation: tuple[float, float, float]):
    def load() -> GraspObject | None:
        folder = pybullet_data()
        if folder is None or not (folder / relative).is_file():
            return None
        return load_object(folder / relative, units="m", scale=scale, at=np.array(AT), rotation=np.array(rotation))

    return load


OBJECTS = (
    Bench("disc", "problems/objects/disc.toml (radius 20 cm, 4 cm thick)", _shipped("disc")),
    Bench("box", "problems/objects/box.toml (24 x 28 x 40 cm)", _shipped("box")),
    Bench("mug", "problems/objects/mug.toml (at its handle)", _shipped("mug")),
    Bench("bottle", "problems/objects/bottle.toml (31 cm)", _shipped("bottle")),
    Bench("duck", "problems/objects/duck.toml (34 cm)", _shipped("duck")),
    Bench(
        "thin disc",
        "radius 13 cm, 8 cm thick, 96 sections, tilted; wrap 1.0",
        _built(
            "thin-disc", lambda: trimesh.creation.cylinder(radius=13.0, height=8.0, sections=96), (0.0, -0.585, 0.0)
        ),
        {"wrap": 1.0},
    ),
    Bench(
        "torus",
        "major radius 14 cm, minor 4 cm, 64 x 16",
        _built(
            "torus",
            lambda: trimesh.creation.torus(major_radius=14.0, minor_radius=4.0, major_sections=64, minor_sections=16),
            (0.5, 0.3, 0.0),
        ),
    ),
    Bench(
        "cereal box",
        "20 x 8 x 30 cm",
        _built("cereal-box", lambda: trimesh.creation.box(extents=[20.0, 8.0, 30.0]), (0.2, 0.1, 0.3)),
    ),
    Bench("pybullet duck", "duck.obj, m, scale 0.2 (33 cm)", _pybullet("duck.obj", 0.2, (1.57, 0.0, 0.0))),
    Bench("pybullet teddy", "teddy2_VHACD_CHs.obj, m, scale 0.4 (37 cm)",
          _pybullet("teddy2_VHACD_CHs.obj", 0.4, (0.0, 0.0, 0.0))),
    Bench("pybullet soccer ball", "soccerball.obj, m, scale 0.3 (30 cm)",
          _pybullet("soccerball.obj", 0.3, (0.0, 0.0, 0.0))),
    Bench("pybullet torus", "torus/torus_textured.obj, m, scale 0.2 (30 cm)",
          _pybullet("torus/torus_textured.obj", 0.2, (0.4, 0.0, 0.2))),
    Bench("pybullet bunny", "bunny.obj, m, scale 0.2 (40 cm)", _pybullet("bunny.obj", 0.2, (0.0, 0.0, 0.0))),
)  # fmt: skip


def _timed(obj: GraspObject, repeat: int, **settings) -> tuple[float, Any]:
    """The median wall time of ``repeat`` runs, s, and the last run's result."""
    times, result = [], None
    for _ in range(repeat):
        started = time.perf_counter()
        result = grasp_object(obj, **settings)
        times.append(time.perf_counter() - started)
    return statistics.median(times), result


def measure(bench: Bench, planes: int, repeat: int) -> dict[str, Any] | None:
    """One object's row: seconds with one and two workers, units before and after, counts, same JSON.
    None when its file is missing."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        obj = bench.load()
    if obj is None:
        return None
    before = unit_seconds()
    one, serial = _timed(obj, repeat, planes=planes, workers=1, **bench.settings)
    two, pooled = _timed(obj, repeat, planes=planes, workers=2, **bench.settings)
    after = unit_seconds()
    unit = (before + after) / 2.0
    return {
        "name": bench.name,
        "about": bench.about,
        "faces": len(obj.mesh.faces),
        "status": serial.status,
        "stats": serial.stats,
        "grasps": len(serial.grasps),
        "one_s": one,
        "two_s": two,
        "unit_before_s": before,
        "unit_after_s": after,
        "units": one / unit,
        "units_two": two / unit,
        "same": serial.to_json(timing=False) == pooled.to_json(timing=False),
    }


def warm_up(planes: int = 16) -> None:
    """One search with one worker and one with two, so that the first object does not pay the
    process's start-up (CasADi's solver builds, the pool's imports)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        obj = load_object(ROOT / "problems" / "objects" / "duck.toml")
    for workers in (1, 2):
        grasp_object(obj, planes=planes, workers=workers)


HEADER = (
    "| object | what | faces | status | screened | searched | configurations | FCL checks | grasps | "
    "unit s (before, after) | 1 worker s | 1 worker units | 2 workers s | 2 workers units | speed-up | same JSON |"
)


def row(m: dict[str, Any]) -> str:
    """A measured object as a Markdown table row."""
    st = m["stats"]
    return (
        f"| {m['name']} | {m['about']} | {m['faces']} | {m['status']} | {st['screened']} | {st['searched']} | "
        f"{st['configurations_tried']} | {st['fcl_checks']} | {m['grasps']} | "
        f"{m['unit_before_s']:.3f}, {m['unit_after_s']:.3f} | {m['one_s']:.2f} | {m['units']:.1f} | "
        f"{m['two_s']:.2f} | {m['units_two']:.1f} | {m['one_s'] / m['two_s']:.2f} | {'yes' if m['same'] else 'NO'} |"
    )


def missed_goals(measured: list[dict[str, Any]]) -> list[str]:
    """The goals each object misses: over 10 units with one worker, a JSON that depends on the workers."""
    missed = []
    for m in measured:
        if m["units"] > TARGET_UNITS:
            missed.append(f"{m['name']}: one worker {m['units']:.1f} units > {TARGET_UNITS:g}")
        if not m["same"]:
            missed.append(f"{m['name']}: the JSON depends on the number of workers")
    return missed


def run(planes: int, repeat: int, only: list[str] | None = None, echo: Callable[[str], None] = print):
    """Measure every object of :data:`OBJECTS` (or those named in ``only``), one table row each
    passed to ``echo`` as it is measured; returns (rows' measurements, names skipped)."""
    warm_up()
    measured, skipped = [], []
    for bench in OBJECTS:
        if only and bench.name not in only:
            continue
        m = measure(bench, planes, repeat)
        if m is None:
            skipped.append(bench.name)
            continue
        measured.append(m)
        echo(row(m))
    return measured, skipped


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--planes", type=int, default=256)
    parser.add_argument("--repeat", type=int, default=1, help="runs per object and worker count (median)")
    parser.add_argument("--only", nargs="+", metavar="NAME", help="only these objects (names as in the table)")
    parser.add_argument("--check", action="store_true", help="exit 1 if a goal is missed")
    args = parser.parse_args()
    print(f"# {platform.node()} ({platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}), "
          f"load average {os.getloadavg()[0]:.2f}")  # fmt: skip
    print(f"# python benchmarks/bench_grasp.py --planes {args.planes} --repeat {args.repeat}")
    print(HEADER)
    print("|" + "---|" * HEADER.count(" | ") + "---|")
    measured, skipped = run(args.planes, args.repeat, args.only)
    if skipped:
        print("skipped (file missing: pip install pybullet):", ", ".join(skipped))
    missed = missed_goals(measured)
    print("goals:", "all met" if not missed else "; ".join(missed))
    return 1 if (missed and args.check) else 0


if __name__ == "__main__":
    sys.exit(main())
