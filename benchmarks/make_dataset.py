"""A batch manifest of pybullet_data's 1,000 random objects, scaled and posed by a seeded rule.

    python benchmarks/make_dataset.py [--out build/dataset] [--count 1000] [--seed 24]
                                      [--run [--workers 2] [--scheduler local] [-- BATCH OPTIONS ...]]

pybullet_data's ``random_urdfs/NNN/NNN.urdf`` (000-999) are procedurally generated objects, each
URDF naming one collision mesh, ``NNN.obj`` (a ``.mtl`` beside it), with a uniform ``scale``
(0.015: metres).  For object ``i`` (in the folders' order), a generator of its own,
``numpy.random.default_rng([seed, i])``, draws, in this order:

- its **size**: the largest extent of its axis-aligned bounding box as the URDF gives it (the mesh
  times the URDF's scale, in metres), drawn uniformly in [20, 50] cm; the job's ``scale`` is the
  URDF's scale times that size over the mesh's (so its shape and proportions are the URDF's);
- its **rotation**: uniform over the rotations (``scipy.spatial.transform.Rotation.random``), as a
  rotation vector (rad);
- where its **grasp point** goes (``at``; its centre of mass, or its surface's centroid when it is
  not closed): uniform in the box x 30-45, y 30-45, z 55-65 cm, about the points where the OctArm
  wraps objects of this size (docs/objects.md, "Placement": 30 37.5 60 and 45 37.5 60).

So object i's job does not depend on ``--count``: the first 50 of a 1,000-object manifest are a
50-object one.  Written to ``--out``: ``jobs.jsonl`` (the manifest, docs/batches.md: ``mesh`` the
absolute path of the .obj, ``units`` "m", ``scale``, ``rotation``, ``at``) and ``objects.jsonl``
(per object: its id, URDF, mesh, the drawn size in cm and the scale, for the report).  An object
whose mesh no loader reads gets no job and is listed as ``skipped`` with the reason: pybullet's
``168.obj`` has only nan vertices.

``--run`` then runs the batch on Dask, ``octgrasp batch OUT/jobs.jsonl --out OUT/records.jsonl
--scheduler local --workers 2`` (anything after ``--`` is passed to it, e.g. ``-- --planes 64``),
and appends the run's wall time (with the load averages and a unit of ``benchmarks/units.py``
before and after it) to ``OUT/runs.jsonl``; the batch resumes, so a stopped run is
continued by the same command.  ``python benchmarks/dataset_report.py OUT`` writes
``results/dataset.md`` and ``results/dataset.png`` from them.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from octgrasp_nlp.core.errors import InputError
from octgrasp_nlp.objects.loading import load_mesh
from octgrasp_nlp.objects.urdf import urdf_mesh

ROOT = Path(__file__).resolve().parents[1]
SIZE_CM = (20.0, 50.0)
#: The box the grasp points are drawn in, cm: (low, high) per axis.
AT_BOX_CM = ((30.0, 45.0), (30.0, 45.0), (55.0, 65.0))
SEED = 24


def random_urdfs() -> list[Path]:
    """pybullet_data's ``random_urdfs/NNN/NNN.urdf``, sorted (an ImportError without pybullet)."""
    import pybullet_data  # deferred: an optional package, only for its data

    folder = Path(pybullet_data.getDataPath()) / "random_urdfs"
    return sorted(folder.glob("*/*.urdf"))


def draw(seed: int, index: int) -> tuple[float, np.ndarray, np.ndarray]:
    """Object ``index``'s size (cm), rotation vector (3,) rad and ``at`` (3,) cm (module docstring)."""
    rng = np.random.default_rng([seed, index])
    size = float(rng.uniform(*SIZE_CM))
    rotation = Rotation.random(random_state=rng).as_rotvec()
    low, high = np.array(AT_BOX_CM).T
    return size, rotation, rng.uniform(low, high)


def dataset_jobs(urdfs: list[Path], seed: int = SEED) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """The manifest's lines and the objects' table (module docstring), one each per URDF.

    Parameters
    ----------
    urdfs : list of Path
        The URDFs, in the order that numbers them (object ``i`` is ``urdfs[i]``).
    seed : int

    Returns
    -------
    jobs, objects : list of dict
        ``{"mesh", "units": "m", "scale", "rotation", "at"}`` (JSON-ready, rounded to 12 digits);
        ``{"id", "urdf", "mesh", "size_cm", "scale", "urdf_scale", "seed"}``; an object whose mesh
        cannot be read gets no job, and ``{"id", "urdf", "mesh", "skipped": why, "seed"}``.
    """
    jobs, objects = [], []
    for index, urdf in enumerate(urdfs):
        mesh, urdf_scale = urdf_mesh(urdf)
        size, rotation, at = draw(seed, index)
        try:
            with warnings.catch_warnings():  # not watertight, and the like: the search says so itself
                warnings.simplefilter("ignore")
                extent_m = float(np.max(load_mesh(mesh, units="m").extents)) / 100.0 * urdf_scale
        except InputError as exc:  # a mesh no loader reads (168.obj's vertices are all nan): no job
            objects.append({"id": urdf.stem, "urdf": str(urdf), "mesh": str(mesh), "skipped": str(exc), "seed": seed})
            continue
        scale = float(f"{urdf_scale * size / 100.0 / extent_m:.12g}")
        jobs.append(
            {
                "mesh": str(mesh),
                "units": "m",
                "scale": scale,
                "rotation": [round(float(v), 12) for v in rotation],
                "at": [round(float(v), 12) for v in at],
            }
        )
        objects.append(
            {"id": urdf.stem, "urdf": str(urdf), "mesh": str(mesh), "size_cm": size, "scale": scale,
             "urdf_scale": urdf_scale, "seed": seed}
        )  # fmt: skip
    return jobs, objects


def write_jsonl(path: Path, rows: list[dict[str, Any]]) -> None:
    path.write_text("".join(json.dumps(row, allow_nan=False) + "\n" for row in rows))


def run_batch(out: Path, workers: int, scheduler: str, extra: list[str]) -> int:
    """Run the manifest by the command line on Dask, appending to ``runs.jsonl`` its wall time, the
    load averages and a unit of time (``benchmarks/units.py``) before and after it."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from units import unit_seconds  # deferred: benchmarks/units.py, only for a run

    records = out / "records.jsonl"
    before, unit, load = _recorded(records), unit_seconds(), os.getloadavg()[0]
    command = [sys.executable, "-m", "octgrasp_nlp", "batch", str(out / "jobs.jsonl"), "--out", str(records),
               "--scheduler", scheduler, "--workers", str(workers), "--quiet", *extra]  # fmt: skip
    started, clock = time.strftime("%Y-%m-%d %H:%M:%S"), time.perf_counter()
    code = subprocess.call(command, stdout=subprocess.DEVNULL)
    run = {"started": started, "seconds": time.perf_counter() - clock, "exit": code, "recorded_before": before,
           "recorded_after": _recorded(records), "load_before": load, "load_after": os.getloadavg()[0],
           "unit_before_s": unit, "unit_after_s": unit_seconds(), "command": ["octgrasp", *command[3:]]}  # fmt: skip
    with open(out / "runs.jsonl", "a") as fd:
        fd.write(json.dumps(run, allow_nan=False) + "\n")
    print(json.dumps(run, allow_nan=False))
    return code


def _recorded(records: Path) -> int:
    """Records (lines with a key) in a batch output; 0 when there is none yet."""
    if not records.exists():
        return 0
    return sum(1 for line in records.read_text().splitlines() if '"key"' in line)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(ROOT / "build" / "dataset"), help="folder (default build/dataset)")
    parser.add_argument("--count", type=int, default=1000, help="the first N objects (default all 1,000)")
    parser.add_argument("--seed", type=int, default=SEED)
    parser.add_argument("--run", action="store_true", help="then run the batch on Dask (docstring)")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--scheduler", default="local")
    args, extra = parser.parse_known_args()
    extra = [a for a in extra if a != "--"]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    jobs, objects = dataset_jobs(random_urdfs()[: args.count], args.seed)
    write_jsonl(out / "jobs.jsonl", jobs)
    write_jsonl(out / "objects.jsonl", objects)
    print(f"wrote {out / 'jobs.jsonl'} and {out / 'objects.jsonl'}: {len(jobs)} jobs of {len(objects)} objects, "
          f"seed {args.seed}")  # fmt: skip
    return run_batch(out, args.workers, args.scheduler, extra) if args.run else 0


if __name__ == "__main__":
    sys.exit(main())
