"""The command line: JSON, tables, and every bad-input class (exit 2, one line)."""

import json
import subprocess
import sys
from pathlib import Path

import pytest
import trimesh

from octgrasp_nlp.cli.commands import main

ROOT = Path(__file__).resolve().parents[1]
ROW1 = str(ROOT / "problems" / "table1-row1.toml")

GOOD = """model = 1
[circle]
center = [45.0, 37.5, 60.0]
normal = [-0.55, 0.0, 0.83]
radius = 22.5
"""


def _bad(tmp_path, text):
    path = tmp_path / "p.toml"
    path.write_text(text)
    return str(path)


BAD_FILES = {
    "malformed toml": "model = = 1",
    "missing model": GOOD.replace("model = 1\n", ""),
    "missing circle": "model = 1\n",
    "missing radius": GOOD.replace("radius = 22.5\n", ""),
    "wrong type": GOOD.replace("radius = 22.5", 'radius = "big"'),
    "wrong length": GOOD.replace("center = [45.0, 37.5, 60.0]", "center = [45.0, 37.5]"),
    "nan": GOOD.replace("radius = 22.5", "radius = nan"),
    "inf": GOOD.replace("center = [45.0, 37.5, 60.0]", "center = [inf, 37.5, 60.0]"),
    "zero normal": GOOD.replace("normal = [-0.55, 0.0, 0.83]", "normal = [0.0, 0.0, 0.0]"),
    "zero radius": GOOD.replace("radius = 22.5", "radius = 0.0"),
    "negative radius": GOOD.replace("radius = 22.5", "radius = -3.0"),
    "unknown model": GOOD.replace("model = 1", "model = 7"),
    "bool model": GOOD.replace("model = 1", "model = true"),
    "inverted robot range": GOOD + "[robot]\n[[robot.sections]]\nkappa = [0.1, -0.1]\nlength = [10.0, 20.0]\n",
    "non-positive length": GOOD + "[robot]\n[[robot.sections]]\nkappa = [-0.1, 0.1]\nlength = [0.0, 20.0]\n",
    "bad width": GOOD + '[robot]\npreset = "octarm"\nwidth = -1.0\n',
    "unknown preset": GOOD + '[robot]\npreset = "octopus"\n',
}


@pytest.mark.parametrize("name", sorted(BAD_FILES))
def test_bad_problem_files_exit_2_with_one_line(name, tmp_path, capsys):
    assert main(["solve", _bad(tmp_path, BAD_FILES[name])]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1, err


@pytest.mark.parametrize(
    "args",
    [
        ["solve", "does-not-exist.toml"],
        ["solve", str(ROOT / "problems")],
        ["solve", ROW1, "--method", "magic"],
        ["solve", ROW1, "--objective", "prettiest"],
        ["solve", ROW1, "--pin-k1", "0.5"],
        ["solve", ROW1, "--pin-phi1", "4.0"],
        ["solve", ROW1, "--pin-k1", "nan"],
        ["solve", ROW1, "--starts", "-3"],
        ["solve"],
        ["fly"],
    ],
)
def test_bad_arguments_exit_2_with_one_line(args, capsys):
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1, err


@pytest.mark.parametrize(
    "args, said",
    [
        (["grasp", "problems/objects/box.toml", "--plnaes", "8"], "--plnaes 8 (did you mean --planes?)"),
        (["batch", "problems/objects", "--out", "o.jsonl", "--wokers=2"], "--wokers=2 (did you mean --workers?)"),
        (["solve", ROW1, "--objetcive", "min-s1"], "--objetcive min-s1 (did you mean --objective?)"),
        (["grasp", "problems/objects/box.toml", "--zzz", "8"], "--zzz 8"),  # nothing near: no guess
    ],
)
def test_a_mistyped_option_is_told_the_commands_nearest(args, said, capsys):
    """The nearest option of the command given (a TOML's or manifest's keys already got one)."""
    assert main(args) == 2
    assert capsys.readouterr().err == f"error: unrecognized arguments: {said}\n"


def test_no_traceback_from_the_console_process(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "octgrasp_nlp", "solve", _bad(tmp_path, "model = = 1")], capture_output=True, text=True
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and proc.stderr.startswith("error: ")


def test_json_has_the_documented_fields(capsys):
    assert main(["solve", ROW1, "--json", "-"]) == 0
    data = json.loads(capsys.readouterr().out)
    for key in ("status", "model", "method", "objective", "seconds", "families", "solutions"):
        assert key in data
    assert data["status"] == "ok" and data["model"] == 1 and data["method"] == "nlp"
    assert data["families"] == len({s["family"] for s in data["solutions"]}) >= 2
    for sol in data["solutions"]:
        assert len(sol["config"]) == 3 and all(len(row) == 3 for row in sol["config"])
        assert sol["residual"] < 1e-6


def test_unreachable_circle_is_infeasible_not_an_error(tmp_path, capsys):
    far = GOOD.replace("center = [45.0, 37.5, 60.0]", "center = [900.0, 0.0, 0.0]")
    path = _bad(tmp_path, far)
    assert main(["solve", path, "--json", "-"]) == 0
    assert json.loads(capsys.readouterr().out)["status"] == "infeasible"


def test_table_output(capsys):
    assert main(["solve", ROW1]) == 0
    out = capsys.readouterr().out
    assert "table1-row1" in out and "residual_cm" in out


@pytest.mark.parametrize("command", ["grasp", "simulate"])
def test_an_output_that_names_the_input_is_refused_before_it_is_overwritten(tmp_path, capsys, command):
    """A new user's ``--json can.stl`` (2026-12-22) replaced the mesh with the answer, exit 0."""
    mesh = tmp_path / "can.stl"
    trimesh.creation.cylinder(radius=0.12, height=0.3, sections=32).export(mesh)
    before = mesh.read_bytes()
    args = [command, str(mesh), "--units", "m", "--at", "30", "37.5", "60", "--planes", "2", "--mass", "0.5"]
    assert main([*args, "--json", str(mesh)]) == 2
    err = capsys.readouterr().err
    assert err == f"error: --json {mesh} is the mesh (or object file) this command reads: give another path\n"
    assert mesh.read_bytes() == before
    assert main([*args, "--plot", str(mesh).replace("can.stl", "./can.stl")]) == 2  # the same file by another name
    assert "is the mesh (or object file) this command reads" in capsys.readouterr().err


def test_a_reach_map_too_large_is_refused_before_its_grid_is_made(capsys):
    """``--box`` of 1000 cm sides at 1 cm (a new user's, 2026-12-22) allocated 7.5 GiB and was killed:
    the grid's size is now checked from the box and the step, before any array is made."""
    import tracemalloc

    box = ["-500", "500", "-500", "500", "-500", "500"]
    tracemalloc.start()
    code = main(["reach", "problems/objects/disc.toml", "--box", *box, "--step", "1", "--out", "never.jsonl"])
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert code == 2 and peak < 50e6
    err = capsys.readouterr().err
    assert err.startswith("error: the box holds 1001 x 1001 x 1001 = 1003003001 grid points") and err.count("\n") == 1
    assert not Path("never.jsonl").exists()


def test_reach_force_does_not_add_a_maps_records_to_a_grasp_batch(tmp_path, capsys):
    """docs/batches.md: a map and a grasp batch never resume into each other.  The refusal suggested
    --force, and ``reach --force`` appended the map's records to the batch's file (a new user's,
    2026-12-22); now it is refused with or without it, the file left as it was."""
    out = tmp_path / "batch.jsonl"
    header = {"format": "octgrasp-batch", "version": 1, "options": {"planes": 64, "top": 5}}
    out.write_text(json.dumps(header) + "\n")
    before = out.read_bytes()
    args = ["reach", "problems/objects/disc.toml", "--box", "30", "30", "37.5", "37.5", "60", "60", "--step", "10",
            "--planes", "2", "--out", str(out)]  # fmt: skip
    for extra in ([], ["--force"]):
        assert main([*args, *extra]) == 2
        err = capsys.readouterr().err
        said = "holds grasp-batch records, not reach-map ones (--force does not mix them): another --out"
        assert err == f"error: {out} {said}\n"
        assert out.read_bytes() == before


def test_reach_takes_the_world_with_the_object_to_every_point(tmp_path, capsys):
    """reach listed --obstacle/--support/--clearance/--target and refused them, yet used a TOML's
    [[obstacle]] tables (a new user's, 2026-12-22): the world now goes with the object, and each
    point's record says what ``grasp --at`` that point says in the same world."""
    disc = "problems/objects/disc.toml"
    point = ["30", "37.5", "60"]
    out, answer = tmp_path / "map.jsonl", tmp_path / "grasp.json"
    common = ["--planes", "4", "--no-timing", "--quiet", "--support"]
    assert main(["reach", disc, "--box", *[v for v in point for _ in (0, 1)], "--step", "10", "--out", str(out),
                 *common]) == 0  # fmt: skip
    assert main(["grasp", disc, "--at", *point, "--json", str(answer), *common]) == 0
    lines = [json.loads(line) for line in out.read_text().splitlines()]
    grasp = json.loads(answer.read_text())
    assert lines[0]["options"]["support"] is True and lines[0]["options"]["records"] == "reach"
    assert (lines[1]["status"], lines[1]["grasps"], lines[1]["reason"]) == (
        grasp["status"], len(grasp["grasps"]), grasp["reason"]
    )  # fmt: skip
    assert "cross the support" in lines[1]["reason"]  # the slab is there: it blocks the wraps under the disc
    capsys.readouterr()
    assert main(["reach", disc, "--box", "30", "30", "37.5", "37.5", "50", "70", "--step", "10",
                 "--out", str(tmp_path / "high.jsonl"), "--planes", "4", "--support", "40"]) == 2  # fmt: skip
    assert capsys.readouterr().err.startswith("error: reach moves the object in z: a support at height 40 cm")


def test_negative_numbers_in_scientific_notation_are_values_not_options():
    """``--gravity 0 0 -1e-3`` was "expected 3 arguments" (argparse's pattern knows -1 and -.5 only)."""
    from octgrasp_nlp.cli.arguments import build_parser

    parser = build_parser()
    args = parser.parse_args(
        ["grasp", "mesh.stl", "--gravity", "0", "-2.5E+1", "-1e-3", "--translate", "-.5", "-1", "-1e1"]
    )
    assert args.gravity == [0.0, -25.0, -0.001] and args.translate == [-0.5, -1.0, -10.0]
