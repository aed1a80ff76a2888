"""Progress on a terminal, and one worker per usable CPU (issue 20, item 6).

The command line runs under a real pseudo-terminal (stderr is the pty's
slave, read back from its master), as a user's terminal shows it; tqdm is
told to draw every update (``TQDM_MININTERVAL=0``), so that the frames do
not depend on the machine's speed.
"""

from __future__ import annotations

import fcntl
import json
import os
import pty
import re
import struct
import subprocess
import sys
import termios
from pathlib import Path

import pytest
import trimesh

from helpers import HANG_GUARD_S
from octgrasp_nlp.batch import runner as batch
from octgrasp_nlp.batch.runner import Engine
from octgrasp_nlp.cli.commands import main
from octgrasp_nlp.grasping import pipeline as grasping
from octgrasp_nlp.runtime.processes import usable_cpus

ROOT = Path(__file__).resolve().parents[1]
DISC = str(ROOT / "problems" / "objects" / "disc.toml")
ENV = dict(os.environ, PYTHONPATH=str(ROOT), TQDM_MININTERVAL="0")
GRASP = ["grasp", DISC, "--planes", "8", "--no-timing", "--json", "-"]


def on_a_terminal(*args: str, columns: int = 120) -> tuple[int, str, str]:
    """Exit code, stdout and what the terminal showed of stderr (a pty ``columns`` wide; 0: one
    nobody gave a size, as ``script`` makes without a terminal around it)."""
    master, slave = pty.openpty()
    if columns:
        fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, columns, 0, 0))
    command = [sys.executable, "-m", "octgrasp_nlp", *args]
    proc = subprocess.Popen(command, cwd=ROOT, env=ENV, stdout=subprocess.PIPE, stderr=slave)
    os.close(slave)
    shown = b""
    while True:
        try:
            data = os.read(master, 65536)
        except OSError:  # EIO: the last writer of the slave has gone
            break
        if not data:
            break
        shown += data
    os.close(master)
    out = proc.stdout.read().decode()
    proc.stdout.close()
    return proc.wait(timeout=HANG_GUARD_S), out, shown.decode()


def in_a_pipe(*args: str) -> tuple[int, str, str]:
    done = subprocess.run(
        [sys.executable, "-m", "octgrasp_nlp", *args],
        cwd=ROOT,
        env=ENV,
        capture_output=True,
        text=True,
        timeout=HANG_GUARD_S,
    )
    return done.returncode, done.stdout, done.stderr


def frames(shown: str, stage: str) -> list[tuple[int, int, str]]:
    """Each drawing of ``stage``'s bar: (done, total, time left as drawn)."""
    pattern = rf"disc: {stage}: +\d+%\|[^|]*\| *(\d+)/(\d+) \[\d\d:\d\d<([?\d:]+)"
    return [(int(n), int(total), left) for n, total, left in re.findall(pattern, shown)]


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="a Linux pty")
@pytest.mark.parametrize("workers", ["1", "2"])
def test_a_grasp_on_a_terminal_shows_each_stage_its_counts_and_the_time_left(workers):
    code, out, shown = on_a_terminal(*GRASP, "--workers", workers)
    assert code == 0
    result = json.loads(out)
    stats = result["stats"]
    planes = result["planes"]
    stages = {
        "cutting planes": planes,
        "screening circles": stats["pairs"],
        "refining planes": None,  # at most 4 a model (GraspOptions.refine)
        "searching circles": stats["searched"],
    }
    seen = [m.group(1) for m in re.finditer(r"disc: ([a-z]+ [a-z]+):", shown)]
    assert list(dict.fromkeys(seen)) == list(stages)  # in this order, each once
    for stage, total in stages.items():
        drawn = frames(shown, stage)
        assert drawn[0][0] == 0 and drawn[0][2] == "?", (stage, drawn[0])  # it starts at 0, time left unknown
        totals = {t for _, t, _ in drawn}
        assert len(totals) == 1 and (total is None or totals == {total}), (stage, totals)
        assert [n for n, _, _ in drawn] == sorted(n for n, _, _ in drawn)
    search = frames(shown, "searching circles")
    assert search[-1][0] == stats["searched"] >= 2  # every circle counted
    assert all(re.fullmatch(r"\d\d:\d\d", left) for n, _, left in search if n > 0)  # an ETA once one is done
    assert shown.endswith("\r") and shown.rsplit("\r", 2)[-2].strip() == ""  # the bar leaves no line behind
    _, piped, said = in_a_pipe(*GRASP, "--workers", workers)
    assert piped == out and said == ""  # the same answer, and no bar into a pipe


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="a Linux pty")
def test_a_terminal_without_a_size_still_shows_the_bar():
    """tqdm draws nothing on a terminal of 0 columns (a new user's trial under ``script``,
    2026-12-21): the bar is then 80 columns wide."""
    code, out, shown = on_a_terminal(*GRASP, "--workers", "1", columns=0)
    assert code == 0 and json.loads(out)["stats"]["searched"] >= 2
    drawn = frames(shown, "searching circles")
    assert drawn and drawn[-1][0] == json.loads(out)["stats"]["searched"]
    bars = [line for line in shown.split("\r") if line.startswith("disc: searching circles:")]
    assert bars and all(len(line) <= 80 for line in bars), bars


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="a Linux pty")
def test_quiet_draws_no_bar_on_a_terminal(tmp_path):
    code, out, shown = on_a_terminal(*GRASP, "--mass", "0", "--quiet")  # weightless: some grasp is ok
    assert code == 0 and json.loads(out)["status"] == "ok" and shown == ""
    box = trimesh.creation.box(extents=[20, 20, 20])
    box.apply_translation([500, 0, 0])
    box.export(tmp_path / "far.stl")
    for extra, bar in (([], True), (["--quiet"], False)):
        out_file = tmp_path / f"out{len(extra)}.jsonl"
        code, out, shown = on_a_terminal("batch", str(tmp_path / "far.stl"), "--out", str(out_file), *extra)
        assert code == 0 and out.startswith(f"{tmp_path / 'far.stl'}: infeasible")
        drawn = re.search(r"\r(?!\n)", shown) is not None  # a bar redraws its line (a pty ends lines with \r\n)
        assert ("jobs: 100%" in shown) is bar and drawn is bar, shown


def test_workers_default_to_the_cpus_this_process_may_use(tmp_path, monkeypatch):
    """The affinity mask, not os.cpu_count: a process pinned to 3 of the machine's CPUs (taskset,
    a container's cpuset) starts 3 workers; before issue 20 the default was 1."""
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0, 2, 5}, raising=False)
    assert usable_cpus() == 3
    asked: list[int] = []

    class Asked(Exception):
        """Raised once the settings are read: the search itself is not this test's."""

    def record(*args, **settings):
        asked.append(settings["workers"])
        raise Asked

    monkeypatch.setattr(grasping, "grasp_object", record)
    assert main(["grasp", DISC]) == 1  # the injected exception is an internal error
    assert main(["grasp", DISC, "--workers", "2"]) == 1
    monkeypatch.setattr(batch, "grasp_object", record)
    assert main(["batch", DISC, "--out", str(tmp_path / "out.jsonl")]) == 0  # an error record
    assert asked == [3, 2, 3]
    assert Engine.of("local", None).workers == 3 and Engine.of(None, None).workers == 1
