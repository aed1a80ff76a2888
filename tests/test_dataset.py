"""benchmarks/make_dataset.py on 5 of pybullet_data's random objects: the manifest it writes, its
seeded rule (sizes, rotations, grasp points), and one batch of it at 2 planes with its report.

The full 1,000-object run is a benchmark (docs/benchmarks.md), not a test.
"""

import importlib.util
import json
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from octgrasp_nlp import grasp_batch, load_object
from octgrasp_nlp.batch.jobs import collect_jobs

ROOT = Path(__file__).resolve().parents[1]
pytest.importorskip("pybullet_data")


def _module(name: str):
    """A script of benchmarks/ as a module."""
    spec = importlib.util.spec_from_file_location(name, ROOT / "benchmarks" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


make_dataset = _module("make_dataset")


@pytest.fixture(scope="module")
def five(tmp_path_factory):
    """The first 5 objects' manifest and table, written by the script's own main."""
    out = tmp_path_factory.mktemp("dataset")
    argv, sys.argv = sys.argv, ["make_dataset.py", "--out", str(out), "--count", "5"]
    try:
        assert make_dataset.main() == 0
    finally:
        sys.argv = argv
    return out


def _rows(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines()]


def test_the_manifest_is_one_valid_job_per_urdf_in_metres(five):
    jobs, objects = _rows(five / "jobs.jsonl"), _rows(five / "objects.jsonl")
    assert [o["id"] for o in objects] == ["000", "001", "002", "003", "004"]
    parsed = collect_jobs(five / "jobs.jsonl", {})  # the batch's own checks: keys, types, meshes exist
    assert len(parsed) == 5
    for job, obj in zip(jobs, objects):
        assert set(job) == {"mesh", "units", "scale", "rotation", "at"} and job["units"] == "m"
        assert job["mesh"] == obj["mesh"] and Path(job["mesh"]).name == f"{obj['id']}.obj"
        assert obj["urdf_scale"] == 0.015  # random_urdfs' URDFs all scale their mesh by 0.015


def test_each_object_spans_its_drawn_size_and_its_grasp_point_lands_in_the_box(five):
    """Loaded as the batch loads it, each object's largest extent (before its rotation) is the size
    drawn in [20, 50] cm, and its grasp point is at the job's ``at``, inside the documented box."""
    for job, obj in zip(_rows(five / "jobs.jsonl"), _rows(five / "objects.jsonl")):
        assert 20.0 <= obj["size_cm"] <= 50.0
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            unturned = load_object(job["mesh"], units=job["units"], scale=job["scale"])
            posed = load_object(job["mesh"], units="m", scale=job["scale"], rotation=job["rotation"], at=job["at"])
        assert max(unturned.mesh.extents) == pytest.approx(obj["size_cm"], rel=1e-9)
        assert np.allclose(posed.point, job["at"], atol=1e-9)
        assert all(lo <= v <= hi for v, (lo, hi) in zip(job["at"], make_dataset.AT_BOX_CM))
        assert np.linalg.norm(job["rotation"]) <= np.pi + 1e-12


def test_the_rule_is_seeded_per_object_and_uniform():
    """Object i's draw depends on the seed and i only; over many objects the sizes fill [20, 50]
    cm evenly and the rotations are uniform (the mean of a rotated unit vector tends to 0)."""
    assert [make_dataset.draw(24, i)[0] for i in range(3)] == [make_dataset.draw(24, i)[0] for i in range(3)]
    assert make_dataset.draw(24, 3)[0] != make_dataset.draw(25, 3)[0]
    draws = [make_dataset.draw(24, i) for i in range(2000)]
    sizes = np.array([size for size, _, _ in draws])
    counts, _ = np.histogram(sizes, bins=6, range=(20.0, 50.0))
    assert sizes.min() >= 20.0 and sizes.max() <= 50.0 and counts.min() > 2000 / 6 * 0.8
    from scipy.spatial.transform import Rotation

    turned = np.array([Rotation.from_rotvec(rotation).apply([0.0, 0.0, 1.0]) for _, rotation, _ in draws])
    assert np.all(np.abs(turned.mean(axis=0)) < 4.0 / np.sqrt(2000))  # 4 sigma of a uniform direction's mean


def test_a_batch_of_it_and_the_report(five, tmp_path):
    """Two of the objects through the batch at 2 planes, then the report reads their records."""
    jobs = _rows(five / "jobs.jsonl")[:2]
    grasp_batch(jobs, five / "records.jsonl", planes=2, top=1)
    report = _module("dataset_report")
    text = report.report(five, tmp_path)
    assert (tmp_path / "dataset.png").stat().st_size > 0
    rows = report.joined(five)
    assert [r["record"] is not None for r in rows] == [True, True, False, False, False]
    cells = [cell.strip() for cell in text.split("| objects |")[1].splitlines()[2].split("|")]
    assert cells[1:3] == ["5", "2"] and cells[5:7] == ["0 (0.0 %)", "0 (0.0 %)"]  # none cut short, none failed
    # the report's "graspable" (grasps listed under the object's weight) is --mass 0's status ok
    weightless = grasp_batch(jobs, tmp_path / "weightless.jsonl", planes=2, top=1, mass=0.0)
    weightless_ok = {str(Path(r["file"]).resolve()): r["status"] == "ok" for r in weightless}
    listed = [bool(r["record"]["grasps"]) for r in rows[:2]]
    assert True in listed  # 001 has a wrap at 2 planes (000 none): the comparison is not vacuous
    assert [weightless_ok[str(Path(job["mesh"]).resolve())] for job in jobs] == listed


def test_an_unreadable_mesh_gets_no_job_and_is_listed_as_skipped(tmp_path):
    """As pybullet's random_urdfs/168/168.obj, whose vertices are all nan: no job, a reason."""
    (tmp_path / "168.obj").write_text("v nan nan nan\nv nan nan nan\nv nan nan nan\nf 1 2 3\n")
    urdf = tmp_path / "168.urdf"
    urdf.write_text(
        '<robot name="blob168"><link name="l"><collision><geometry>'
        '<mesh filename="168.obj" scale="0.015 0.015 0.015"/></geometry></collision></link></robot>'
    )
    jobs, objects = make_dataset.dataset_jobs([urdf])
    assert jobs == [] and objects[0]["id"] == "168" and "has no faces" in objects[0]["skipped"]
