"""Shared test data: the paper's tables (from octgrasp_nlp.paper) and small builders."""

from __future__ import annotations

import contextlib
import math
import time
from pathlib import Path

import numpy as np
import trimesh
from paper import FIG14, TABLE1, TABLE2, mapped

from octgrasp_nlp import problem_from_dict

# Paper, Table II: (Table I row, configuration as printed).
TABLE2_MODEL1 = [(row, config) for _label, row, config in TABLE2]
FIG14_CONFIG = FIG14[2]

__all__ = ["FIG14_CONFIG", "TABLE1", "TABLE2_MODEL1", "mapped", "table1_problem"]


def _numpy_trig_is_libm() -> bool:
    """Whether numpy's float64 sin and cos round as the C library's do here (numba's compiled
    loops call the C library's): on this project's x86-64 VM they do; a numpy that dispatches
    them to SIMD code of its own can differ in the last bit, and then the compiled loops equal
    the numpy passes to rounding, not to the bit."""
    x = np.random.default_rng(0).uniform(-50.0, 50.0, 20_000)
    return bool(
        np.array_equal(np.sin(x), [math.sin(v) for v in x]) and np.array_equal(np.cos(x), [math.cos(v) for v in x])
    )


#: :func:`_numpy_trig_is_libm`, for the tests that compare compiled loops with numpy to the bit.
NUMPY_TRIG_IS_LIBM = _numpy_trig_is_libm()
#: Their skip reason elsewhere.
NOT_LIBM_TRIG = "numpy's sin and cos round otherwise than the C library's here: equal to rounding, not to the bit"


def table1_problem(row: int):
    return problem_from_dict(TABLE1[row], name=f"table1-row{row}")


def child_pids(pid: int) -> list[int]:
    """The process's children (Linux: /proc/PID/task/*/children)."""
    found = []
    for task in Path(f"/proc/{pid}/task").glob("*"):
        with contextlib.suppress(OSError):
            found += [int(c) for c in (task / "children").read_text().split()]
    return found


def is_alive(pid: int) -> bool:
    """Whether the process runs; a zombie is dead (only its exit status is left)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state not in ("Z", "X")


def tilted_primitives(seed: int = 20) -> list[tuple[str, trimesh.Trimesh, list[float]]]:
    """Twelve trimesh primitives, each with a seeded random tilt (issue 20's acceptance set):
    cylinders of 32, 64, 128 and 256 sections, two flat discs, two boxes, a capsule, a sphere,
    an annulus and a torus, all of a size the OctArm can wrap (cm).

    Returns
    -------
    list of (name, trimesh.Trimesh, rotation vector (3,) in rad)
    """
    shapes = [
        ("cylinder-32", trimesh.creation.cylinder(radius=12.0, height=30.0, sections=32)),
        ("cylinder-64", trimesh.creation.cylinder(radius=14.0, height=24.0, sections=64)),
        ("cylinder-128", trimesh.creation.cylinder(radius=16.0, height=20.0, sections=128)),
        ("cylinder-256", trimesh.creation.cylinder(radius=10.5, height=28.0, sections=256)),
        ("disc-15", trimesh.creation.cylinder(radius=15.0, height=4.0, sections=96)),
        ("disc-20", trimesh.creation.cylinder(radius=20.0, height=3.0, sections=128)),
        ("box-tall", trimesh.creation.box(extents=[20.0, 24.0, 30.0])),
        ("box-flat", trimesh.creation.box(extents=[12.0, 30.0, 8.0])),
        ("capsule", trimesh.creation.capsule(height=20.0, radius=10.0, count=[32, 32])),
        ("sphere", trimesh.creation.icosphere(subdivisions=3, radius=14.0)),
        ("annulus", trimesh.creation.annulus(r_min=10.0, r_max=16.0, height=4.0, sections=96)),
        ("torus", trimesh.creation.torus(major_radius=14.0, minor_radius=3.0, major_sections=64, minor_sections=16)),
    ]
    rng = np.random.default_rng(seed)
    out = []
    for name, mesh in shapes:
        axis = rng.normal(size=3)
        out.append((name, mesh, list(axis / np.linalg.norm(axis) * rng.uniform(0.2, np.pi))))
    return out


#: Seconds a test waits for what takes milliseconds to seconds here (a process to start or
#: stop, a batch's first record) before it calls the wait a hang: a guard, not a claim about
#: the machine's speed.  120 s was too short for a Dask run's first record with the tests
#: niced beside two CPU hogs (that run of six test files took 61 min).
HANG_GUARD_S = 600.0


def wait_until(condition, what: str, seconds: float = HANG_GUARD_S, every: float = 0.01) -> None:
    """Poll ``condition()`` every ``every`` seconds until it holds; fail after ``seconds``
    (a hang guard only: :data:`HANG_GUARD_S`)."""
    deadline = time.monotonic() + seconds
    while not condition():
        assert time.monotonic() < deadline, f"{what}: not in {seconds:g} s"
        time.sleep(every)
