"""Whole `grasp` runs on simple objects at random tilts: every run answered, no grasp that touches nothing.

    python benchmarks/bench_primitives.py [--set discs|primitives|cylinders|all] [--planes P] [--step K]

Each object goes through the command line as a user would give it (an STL file, ``--at``,
``--rotate``, ``--json``), in this process, and a run counts as failed when it raises (a
traceback) or exits non-zero.  Per run: the exit code, the status, the grasps, the fewest
contact points of a grasp, ``stats.touchless_dropped`` and ``stats.uncertified_circles``.

- ``discs``: the 16 flat discs of issue 20 (radius 12, 15, 18 and 21 cm, 4 cm thick, 32, 64, 96
  and 128 sections) at seeded random tilts, ``--at 45 37.5 60 --planes 32 --wrap 0.7``.
- ``primitives``: the twelve primitives of ``tests/helpers.py`` (``tilted_primitives``: cylinders
  of 32-256 sections, two discs, two boxes, a capsule, a sphere, an annulus and a torus) at their
  seeded tilts, ``--at 30 37.5 60 --planes P --top T`` (defaults 64 and 10).
- ``cylinders``: cylinders (radius 15 cm, 8 cm tall) of 3 to 512 sections, every ``--step``-th
  count, at seeded random tilts, ``--at 45 37.5 60 --planes 4`` (the plane refinement included).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import trimesh

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from helpers import tilted_primitives  # noqa: E402  (tests/helpers.py: the acceptance set)
from octgrasp_nlp.cli.commands import main  # noqa: E402


def run(name: str, mesh: trimesh.Trimesh, rotation, options: list[str], folder: Path) -> dict:
    """One `grasp` run through the command line, its exit code and what its JSON says."""
    path, out = folder / f"{name}.stl", folder / f"{name}.json"
    mesh.export(path)
    # fixed point: argparse takes an argument such as "-4.2e-05" for an option
    args = ["grasp", str(path), "--rotate", *(f"{v:.12f}" for v in rotation), *options, "--json", str(out)]
    started = time.perf_counter()
    try:
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            code = main(args)
    except BaseException as exc:  # a traceback: the failure counted here
        return {"name": name, "code": None, "error": f"{type(exc).__name__}: {exc}"}
    seconds = time.perf_counter() - started
    data = json.loads(out.read_text()) if code == 0 else {}
    contacts = [g["quality"]["contact_points"] for g in data.get("grasps", [])]
    stats = data.get("stats", {})
    return {
        "name": name,
        "code": code,
        "status": data.get("status"),
        "grasps": len(contacts),
        "fewest_contacts": min(contacts, default=None),
        "touchless_dropped": stats.get("touchless_dropped"),
        "uncertified": stats.get("uncertified_circles"),
        "seconds": seconds,
    }


def _tilt(rng: np.random.Generator) -> np.ndarray:
    axis = rng.normal(size=3)
    return axis / np.linalg.norm(axis) * rng.uniform(0.0, np.pi)


def discs(rng: np.random.Generator) -> list[tuple[str, trimesh.Trimesh, np.ndarray, list[str]]]:
    options = ["--at", "45", "37.5", "60", "--planes", "32", "--wrap", "0.7"]
    return [
        (
            f"disc-{radius:g}-{sections}",
            trimesh.creation.cylinder(radius=radius, height=4.0, sections=sections),
            _tilt(rng),
            options,
        )
        for radius in (12.0, 15.0, 18.0, 21.0)
        for sections in (32, 64, 96, 128)
    ]


def cylinders(rng: np.random.Generator, step: int) -> list[tuple[str, trimesh.Trimesh, np.ndarray, list[str]]]:
    options = ["--at", "45", "37.5", "60", "--planes", "4"]
    return [
        (f"cylinder-{n}", trimesh.creation.cylinder(radius=15.0, height=8.0, sections=n), _tilt(rng), options)
        for n in range(3, 513, step)
    ]


def main_bench() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--set", choices=["discs", "primitives", "cylinders", "all"], default="all")
    parser.add_argument("--planes", type=int, default=64, help="spiral planes of the primitives (default 64)")
    parser.add_argument("--top", type=int, default=10, help="grasps reported per primitive (default 10)")
    parser.add_argument("--step", type=int, default=1, help="every STEP-th section count of the cylinders")
    args = parser.parse_args()
    rng = np.random.default_rng(20)
    jobs = []
    if args.set in ("discs", "all"):
        jobs += discs(rng)
    if args.set in ("primitives", "all"):
        options = ["--at", "30", "37.5", "60", "--planes", str(args.planes), "--top", str(args.top)]
        jobs += [(name, mesh, rot, options) for name, mesh, rot in tilted_primitives()]
    if args.set in ("cylinders", "all"):
        jobs += cylinders(rng, args.step)
    failed = touchless = 0
    print("| object | exit | status | grasps | fewest contacts | touchless dropped | uncertified | seconds |")
    print("|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as folder:
        for name, mesh, rotation, options in jobs:
            r = run(name, mesh, rotation, options, Path(folder))
            if r["code"] != 0:
                failed += 1
                print(f"| {name} | {r['code']} | {r.get('error', '')} | | | | | |", flush=True)
                continue
            touchless += r["fewest_contacts"] == 0
            print(
                f"| {name} | 0 | {r['status']} | {r['grasps']} | {r['fewest_contacts']} | "
                f"{r['touchless_dropped']} | {r['uncertified']} | {r['seconds']:.1f} |",
                flush=True,
            )
    print(f"\n{len(jobs)} runs: {failed} failed (non-zero exit or traceback), {touchless} with a touchless grasp")
    return 1 if failed or touchless else 0


if __name__ == "__main__":
    sys.exit(main_bench())
