"""Fault injection (issue 11): full disks, closed pipes, signals, concurrent
and torn batches, orphaned workers, FIFOs and devices, absurd numbers.

Every case runs the real components: the command line in a subprocess (with
PYTHONPATH at this worktree) where a process boundary is the point (signals,
pipes, devices, kills), the API in-process elsewhere.  A small tmpfs stands
in for a full disk when this process may mount one (root); otherwise those
cases are skipped with the reason.
"""

from __future__ import annotations

import contextlib
import errno
import inspect
import itertools
import json
import logging
import math
import os
import resource
import shutil
import signal
import subprocess
import sys
import threading
import time
import warnings
from pathlib import Path
from typing import Callable

import pytest
import trimesh

from helpers import HANG_GUARD_S, child_pids, is_alive, wait_until
from octgrasp_nlp import InputError, grasp_batch, grasp_object, load_problem, solve
from octgrasp_nlp.batch.runner import OutputLock
from octgrasp_nlp.cli.commands import main
from octgrasp_nlp.core.options import GraspOptions, SolveOptions
from octgrasp_nlp.grasping import pipeline as grasping
from octgrasp_nlp.grasping.pipeline import SCREEN_CHUNK
from octgrasp_nlp.objects.loading import load_mesh, load_object
from octgrasp_nlp.runtime import deadline

ROOT = Path(__file__).resolve().parents[1]
ROW1 = str(ROOT / "problems" / "table1-row1.toml")
OBJECTS = ROOT / "problems" / "objects"
ENV = dict(os.environ, PYTHONPATH=str(ROOT))
FAST_GRASP = ["--planes", "8", "--wrap", "0.7", "--top", "1"]
SLOW_GRASP = ["--planes", "64", "--wrap", "0.7", "--top", "5"]  # a few seconds per object


def octgrasp(*args: str, **kwargs) -> subprocess.Popen:
    """The command line in a subprocess (this worktree's package)."""
    kwargs.setdefault("stdout", subprocess.PIPE)
    kwargs.setdefault("stderr", subprocess.PIPE)
    return subprocess.Popen([sys.executable, "-m", "octgrasp_nlp", *args], cwd=ROOT, env=ENV, text=True, **kwargs)


def run(*args: str, timeout: float = HANG_GUARD_S, **kwargs) -> subprocess.CompletedProcess:
    kwargs.setdefault("capture_output", True)
    return subprocess.run(
        [sys.executable, "-m", "octgrasp_nlp", *args], cwd=ROOT, env=ENV, text=True, timeout=timeout, **kwargs
    )


def _limited_memory() -> None:
    # 4 GB of address space: a run that reads a device or allocates
    # without bound (as the code before issue 11 did) dies of MemoryError, not of the machine
    resource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30))


def one_error_line(stderr: str, *fragments: str) -> None:
    """Exactly one ``error:`` line (besides placement warnings about the test's far objects)."""
    lines = [line for line in stderr.splitlines() if not line.startswith("warning: ")]
    assert len(lines) == 1 and lines[0].startswith("error: ") and stderr.endswith("\n"), stderr
    assert "Traceback" not in stderr
    for fragment in fragments:
        assert fragment in stderr, stderr


def far_box(path: Path, x: float = 500.0) -> Path:
    """A box out of the arm's reach: grasped (infeasible) in milliseconds."""
    box = trimesh.creation.box(extents=[20, 20, 20])
    box.apply_translation([x, 0, 0])
    box.export(path)
    return path


def jsonl(path: Path) -> list[dict]:
    """Every line of a batch output, each of which must be valid JSON."""
    return [json.loads(line) for line in path.read_text().splitlines()]


def records(path: Path) -> list[dict]:
    return [entry for entry in jsonl(path) if "format" not in entry]


@pytest.fixture
def small_disk(tmp_path):
    """A 64 kB tmpfs (a disk that fills up), or a skip when mounting is not permitted."""
    folder = tmp_path / "disk"
    folder.mkdir()
    if shutil.which("mount") is None:
        pytest.skip("no mount command")
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(folder)], capture_output=True)
    if done.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {done.stderr.decode().strip()}")
    try:
        yield folder
    finally:
        subprocess.run(["umount", str(folder)], check=False)


def fill(folder: Path, leave: int = 0) -> None:
    """Fill a file system until it is full (or ``leave`` bytes short of it, in pages)."""
    fd = os.open(folder / "filler", os.O_WRONLY | os.O_CREAT)
    try:
        while True:
            os.write(fd, b"\0" * 4096)
    except OSError as exc:
        assert exc.errno == errno.ENOSPC
    finally:
        os.close(fd)
    if leave:
        os.truncate(folder / "filler", os.path.getsize(folder / "filler") - leave)


# --- outputs ---------------------------------------------------------------


@pytest.mark.parametrize("json_to_stdout", [True, False])
def test_stdout_on_a_full_disk_is_one_error_line(json_to_stdout):
    args = ["solve", ROW1, "--method", "exact"] + (["--json", "-"] if json_to_stdout else [])
    with open("/dev/full", "w") as full:
        done = run(*args, stdout=full, stderr=subprocess.PIPE, capture_output=False)
    assert done.returncode == 2
    one_error_line(done.stderr, "cannot write to standard output", "No space left on device")


def test_an_empty_json_path_is_an_input_error(capsys):
    assert main(["solve", ROW1, "--json", ""]) == 2
    one_error_line(capsys.readouterr().err, "--json")


def test_json_on_a_full_disk_leaves_the_old_file_intact(small_disk):
    target = small_disk / "out.json"
    target.write_text('{"old": true}\n')
    fill(small_disk)
    done = run("solve", ROW1, "--method", "exact", "--json", str(target))
    assert done.returncode == 2
    one_error_line(done.stderr, "No space left on device")
    assert json.loads(target.read_text()) == {"old": True}
    assert sorted(p.name for p in small_disk.iterdir()) == ["filler", "out.json"]  # no temporary file left


def test_plot_on_a_full_disk_leaves_no_empty_png(small_disk):
    fill(small_disk)
    done = run("solve", ROW1, "--method", "exact", "--plot", str(small_disk / "p.png"))
    assert done.returncode == 2
    one_error_line(done.stderr, "No space left on device")
    assert sorted(p.name for p in small_disk.iterdir()) == ["filler"]


def test_a_closed_pipe_ends_solve_quietly():
    proc = octgrasp("solve", ROW1, "--method", "exact", "--json", "-")
    proc.stdout.close()  # the reader is gone before anything is written
    err = proc.stderr.read()
    assert proc.wait(timeout=HANG_GUARD_S) == 141
    assert all(line.startswith("warning: ") for line in err.splitlines())  # placement warnings only: quiet


def test_batch_into_head_ends_quietly(tmp_path):
    folder = tmp_path / "objs"
    folder.mkdir()
    far_box(folder / "a_far.stl")
    shutil.copy(OBJECTS / "disc.toml", folder / "b_disc.toml")  # a second, slower object
    out = tmp_path / "out.jsonl"
    proc = octgrasp("batch", str(folder), "--out", str(out), *FAST_GRASP)
    first = proc.stdout.readline()
    proc.stdout.close()  # like `| head -1`
    err = proc.stderr.read()
    assert "a_far.stl: infeasible" in first
    assert proc.wait(timeout=HANG_GUARD_S) == 141
    assert all(line.startswith("warning: ") for line in err.splitlines())  # placement warnings only: quiet
    assert [Path(r["file"]).name for r in records(out)] == ["a_far.stl", "b_disc.toml"]  # written before the pipe


# --- batch -----------------------------------------------------------------


def test_a_batch_on_a_full_disk_leaves_complete_lines(small_disk, tmp_path):
    folder = tmp_path / "objs"
    folder.mkdir()
    for i in range(20):
        far_box(folder / f"far{i:02d}.stl", 500.0 + i)
    fill(small_disk, leave=2 * 4096)  # a page for the lock file, one for the header and a few records
    out = small_disk / "out.jsonl"
    done = run("batch", str(folder), "--out", str(out), *FAST_GRASP)
    assert done.returncode == 2
    one_error_line(done.stderr, "No space left on device")
    assert out.read_bytes().endswith(b"\n")
    kept = records(out)  # every line valid JSON: the torn record was cut off
    assert 0 < len(kept) < 20
    (small_disk / "filler").unlink()
    assert run("batch", str(folder), "--out", str(out), *FAST_GRASP).returncode == 0
    assert sorted(Path(r["file"]).name for r in records(out)) == [f"far{i:02d}.stl" for i in range(20)]


def _two_far_boxes(tmp_path: Path) -> Path:
    folder = tmp_path / "objs"
    folder.mkdir()
    far_box(folder / "a.stl")
    far_box(folder / "b.stl", 600.0)
    return folder


def test_resume_with_another_spelling_of_the_folder_redoes_nothing(tmp_path, monkeypatch):
    _two_far_boxes(tmp_path)
    monkeypatch.chdir(tmp_path)
    assert len(grasp_batch("objs", "out.jsonl", planes=4)) == 2
    assert grasp_batch(str(tmp_path / "objs") + "/", tmp_path / "out.jsonl", planes=4) == []
    assert grasp_batch(str(tmp_path / "objs" / "*.stl"), "out.jsonl", planes=4) == []
    (tmp_path / "objs" / "b.stl").write_bytes((tmp_path / "objs" / "a.stl").read_bytes())  # edited
    said: list[str] = []
    assert [Path(r["file"]).name for r in grasp_batch("objs", "out.jsonl", planes=4, on_message=said.append)] == [
        "b.stl"
    ]
    assert said == ["out.jsonl: 1 of 2 jobs already recorded, 1 to run"]
    assert all(
        r["key"].startswith(str(tmp_path / "objs")) and "#sha256=" in r["key"] for r in records(Path("out.jsonl"))
    )


def test_resume_with_other_options_is_refused_unless_forced(tmp_path):
    folder = _two_far_boxes(tmp_path)
    out = tmp_path / "out.jsonl"
    grasp_batch(folder, out, planes=4)
    with pytest.raises(InputError, match=r"other options \(planes 4 -> 8\).*--force"):
        grasp_batch(folder, out, planes=8)
    far_box(folder / "c.stl", 700.0)
    written = grasp_batch(folder, out, planes=8, force=True)
    assert [Path(r["file"]).name for r in written] == ["c.stl"]
    headers = [e["options"]["planes"] for e in jsonl(out) if e.get("format") == "octgrasp-batch"]
    assert headers == [4, 8]  # each record was made under the header above it
    assert grasp_batch(folder, out, planes=8) == []  # the last header holds now


def test_a_torn_last_line_is_dropped_and_redone(tmp_path, caplog):
    folder = _two_far_boxes(tmp_path)
    out = tmp_path / "out.jsonl"
    grasp_batch(folder, out, planes=4)
    data = out.read_bytes()
    out.write_bytes(data[:-40])  # a run killed in the middle of its last line
    with caplog.at_level(logging.WARNING, logger="octgrasp_nlp"):
        written = grasp_batch(folder, out, planes=4)
    assert [Path(r["file"]).name for r in written] == ["b.stl"]
    assert "torn last line" in caplog.text
    assert [Path(r["file"]).name for r in records(out)] == ["a.stl", "b.stl"]  # every line valid JSON


def test_error_records_are_retried_when_asked(tmp_path, monkeypatch):
    import octgrasp_nlp.batch.runner as batch

    folder = _two_far_boxes(tmp_path)
    out = tmp_path / "out.jsonl"
    real = batch.grasp_object

    def flaky(obj, **kwargs):
        if obj.name == "b":
            raise InputError("a transient failure")
        return real(obj, **kwargs)

    monkeypatch.setattr(batch, "grasp_object", flaky)
    assert [r["status"] for r in grasp_batch(folder, out, planes=4)] == ["infeasible", "error"]
    monkeypatch.setattr(batch, "grasp_object", real)
    assert grasp_batch(folder, out, planes=4) == []  # an error counts as done ...
    retried = grasp_batch(folder, out, planes=4, retry_errors=True)  # ... unless retried
    assert [(Path(r["file"]).name, r["status"]) for r in retried] == [("b.stl", "infeasible")]


def test_the_output_and_its_lock_are_never_objects(tmp_path):
    folder = _two_far_boxes(tmp_path)
    out = folder / "results.jsonl"
    grasp_batch(folder, out, planes=4)
    assert grasp_batch(folder, out, planes=4) == []
    assert sorted(Path(r["file"]).name for r in records(out)) == ["a.stl", "b.stl"]
    with OutputLock(out):  # a hidden lock file beside the output while a run holds it
        assert (folder / ".results.jsonl.lock").exists()
        grasp_batch(folder, tmp_path / "other.jsonl", planes=4)  # another run's objects: not the lock either
    assert ".results.jsonl.lock" not in [Path(r["file"]).name for r in records(tmp_path / "other.jsonl")]


@pytest.mark.parametrize("kind", ["directory", "binary", "other jsonl", "missing folder"])
def test_bad_batch_outputs_are_refused(tmp_path, capsys, kind):
    folder = _two_far_boxes(tmp_path)
    out = {"directory": folder, "missing folder": tmp_path / "nowhere" / "out.jsonl"}.get(kind, tmp_path / "out")
    if kind == "binary":
        out.write_bytes(os.urandom(300))
    if kind == "other jsonl":
        out.write_text('{"a": 1}\n{"b": 2}\n')
    before = out.read_bytes() if out.is_file() else None
    assert main(["batch", str(folder), "--out", str(out), "--planes", "4"]) == 2
    one_error_line(capsys.readouterr().err)
    assert (out.read_bytes() if out.is_file() else None) == before  # left as it was


def test_a_device_as_batch_output_is_refused_without_reading_it():
    done = run("batch", str(OBJECTS), "--out", "/dev/full", "--planes", "4", preexec_fn=_limited_memory)
    assert done.returncode == 2
    one_error_line(done.stderr, "not a regular file")


def _box_and_disc(tmp_path: Path) -> Path:
    """A folder of two shipped objects, for batches that run a while."""
    folder = tmp_path / "objs"
    folder.mkdir()
    for name in ("box.toml", "disc.toml"):
        shutil.copy(OBJECTS / name, folder / name)
    return folder


def test_a_second_batch_on_one_output_is_refused_and_told_who_holds_it(tmp_path):
    folder = _box_and_disc(tmp_path)
    # three times the work, so that the first run outlasts the second's start-up (about 1.5 s
    # of imports) with room: the two objects alone took 4.0 s in all here (2026-12-21)
    for copy in (2, 3):
        for name in ("box", "disc"):
            shutil.copy(folder / f"{name}.toml", folder / f"{name}{copy}.toml")
    out = tmp_path / "out.jsonl"
    first = octgrasp("batch", str(folder), "--out", str(out), *SLOW_GRASP)
    try:
        lock = tmp_path / ".out.jsonl.lock"
        wait_until(lambda: lock.exists() or first.poll() is not None, "the first run's lock")
        assert first.poll() is None  # the first run holds the output (its first object takes seconds)
        second = run("batch", str(folder), "--out", str(out), *SLOW_GRASP)
        assert second.returncode == 2
        one_error_line(second.stderr, "in use by another batch run", f"pid {first.pid} on ")
    finally:
        first.send_signal(signal.SIGINT)
        _, err = first.communicate(timeout=HANG_GUARD_S)
    assert first.returncode == 130
    one_error_line(err, "interrupted by SIGINT")
    jsonl(out)  # whatever the first run wrote: complete lines
    assert not (tmp_path / ".out.jsonl.lock").exists()


# --- signals ---------------------------------------------------------------


#: The command line with its IPOPT calls counted: a byte is appended to the file named by
#: OCTGRASP_TEST_CALLS as each call begins.  A test then signals a run once it is inside its
#: IPOPT loop (the stage reached), not after a guess at how long its start takes here.
COUNTED_CLI = """
import os, sys
from octgrasp_nlp.optim import nlp
from octgrasp_nlp.cli.commands import main
calls = os.open(os.environ["OCTGRASP_TEST_CALLS"], os.O_WRONLY | os.O_CREAT | os.O_APPEND)
solve = nlp.GraspNLP.solve
def counted(self, *args, **kwargs):
    os.write(calls, b".")
    return solve(self, *args, **kwargs)
nlp.GraspNLP.solve = counted
sys.exit(main(sys.argv[1:]))
"""


def calls_made(path: Path) -> int:
    return path.stat().st_size if path.exists() else 0


@pytest.mark.parametrize("signum, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_inside_ipopt_stops_within_a_second(tmp_path, signum, code):
    """Signalled after its 20th IPOPT call began (of 5000: a minute or more), a run starts no
    other and exits in less time than it took to get there (imports, the family map and 20
    calls), a time measured on this machine under its present load: 4.4-4.5 s against
    0.5-0.7 s to stop, measured beside six other jobs on two cores."""
    out, calls = tmp_path / "out.json", tmp_path / "calls"
    spawned = time.monotonic()
    proc = subprocess.Popen(
        [sys.executable, "-c", COUNTED_CLI, "solve", ROW1, "--starts", "5000", "--json", str(out)],
        cwd=ROOT, env=dict(ENV, OCTGRASP_TEST_CALLS=str(calls)), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        text=True,
    )  # fmt: skip
    try:
        wait_until(lambda: calls_made(calls) >= 20 or proc.poll() is not None, "20 IPOPT calls")
        started = time.monotonic() - spawned
        assert proc.poll() is None
        proc.send_signal(signum)
        sent = time.monotonic()
        at_signal = calls_made(calls)
        stdout, stderr = proc.communicate(timeout=30 + 10 * started)  # a hang guard, scaled
    finally:
        proc.kill()
    seconds = time.monotonic() - sent
    assert proc.returncode == code, (proc.returncode, stderr)
    one_error_line(stderr, f"interrupted by {signal.Signals(signum).name}")
    # the call running at the signal ends; one more may have begun before the handler ran
    assert calls_made(calls) - at_signal <= 1, (at_signal, calls_made(calls))
    assert seconds < started, (seconds, started)
    assert "ok" not in stdout and not out.exists()  # an interrupted run is never reported as done


def test_a_ctrl_c_inside_ipopt_reaches_a_script(monkeypatch):
    """The Ctrl-C comes while IPOPT runs (its 20th call: SIGINT's recording handler installed,
    :mod:`interrupts`) and no other call begins after it."""
    # A script's Ctrl-C handler is Python's own. (Once, in a full run, this test's signal was lost:
    # if an earlier test left another handler, say so, and test with Python's own.)
    from octgrasp_nlp.optim import nlp

    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    if previous is not signal.default_int_handler:
        warnings.warn(f"SIGINT's handler was {previous!r} when this test began", stacklevel=1)
    problem = load_problem(ROW1)
    begun, sent = [0], []
    real = nlp.GraspNLP.solve

    def inside_ipopt() -> bool:
        return signal.getsignal(signal.SIGINT) is not signal.default_int_handler

    def ctrl_c() -> None:  # once the main thread is inside the call (or gone past it)
        wait_until(lambda: inside_ipopt() or begun[0] > 20, "the 20th IPOPT call", every=1e-4)
        sent.append((inside_ipopt(), begun[0]))
        os.kill(os.getpid(), signal.SIGINT)

    def counted(self, *args, **kwargs):
        begun[0] += 1
        if begun[0] == 20:
            threading.Thread(target=ctrl_c, daemon=True).start()
        assert begun[0] < 40, "the Ctrl-C was lost"  # fail now, not after the 5000 calls
        return real(self, *args, **kwargs)

    monkeypatch.setattr(nlp.GraspNLP, "solve", counted)
    try:
        with pytest.raises(KeyboardInterrupt):
            solve(problem, starts=5000)
    finally:
        signal.signal(signal.SIGINT, previous)
    assert sent == [(True, 20)]  # sent inside the 20th call ...
    assert begun[0] == 20  # ... and none began after it
    monkeypatch.undo()
    assert solve(problem, method="exact").status == "ok"  # and the next call runs


#: A Ctrl-C sent from a fork's hook (``after_in_parent``, as logging's lock release runs there), with
#: bytecode after it in the hook, where the handler runs: an exception raised there cannot propagate.
FORK_HOOK_CTRL_C = """
import os, signal, sys, time
from octgrasp_nlp.runtime.interrupts import Interrupted, stop_on_signals
reached = []
def hook():
    os.kill(os.getpid(), signal.SIGINT)
    reached.append(True)  # not reached when the handler raises inside the hook
os.register_at_fork(after_in_parent=hook)
try:
    with stop_on_signals():
        pid = os.fork()
        if pid == 0:
            os._exit(0)
        os.waitpid(pid, 0)
        ends = time.monotonic() + 20
        while time.monotonic() < ends:
            pass
    print("not interrupted", reached)
except Interrupted as stop:
    print("interrupted by", signal.Signals(stop.signum).name, reached)
"""


def test_a_signal_handled_inside_a_fork_hook_still_stops_the_run():
    """Python cannot raise out of a fork hook: it prints "Exception ignored in" and goes on as if no
    signal had come (what broke a batch's Ctrl-C in CI, 2026-12-21). The run still stops, silently."""
    done = subprocess.run(
        [sys.executable, "-c", FORK_HOOK_CTRL_C], cwd=ROOT, env=ENV, capture_output=True, text=True,
        timeout=HANG_GUARD_S,
    )  # fmt: skip
    assert (done.returncode, done.stdout, done.stderr) == (0, "interrupted by SIGINT []\n", "")


#: The search's pool forked with a hook that notes the parent's blocked signals and, with ``kill``,
#: sends a Ctrl-C; then the workers' own blocked signals.
POOL_FORK = """
import os, signal, sys
import numpy as np, trimesh
from octgrasp_nlp import octarm
from octgrasp_nlp.grasping.pipeline import _Workers
from octgrasp_nlp.grasping.search import SearchSettings
from octgrasp_nlp.objects.loading import make_object
from octgrasp_nlp.runtime.interrupts import Interrupted, stop_on_signals
STOPS = {signal.SIGINT, signal.SIGTERM}
kill, held = sys.argv[1] == "kill", []
def hook():
    held.append(STOPS <= signal.pthread_sigmask(signal.SIG_BLOCK, []))
    if kill:
        os.kill(os.getpid(), signal.SIGINT)
    held.append("after")
os.register_at_fork(after_in_parent=hook)
box = make_object(trimesh.creation.box((8.0, 8.0, 8.0)), np.array([40.0, 30.0, 60.0]), name="box")
workers = _Workers(2, octarm(), box, SearchSettings())
try:
    with stop_on_signals():
        pool = workers.pool()
        masks = [pool.submit(signal.pthread_sigmask, signal.SIG_BLOCK, []).result() for _ in range(4)]
        print("ran", held, sorted({bool(STOPS & m) for m in masks}))
        workers.close()
except Interrupted as stop:
    print("interrupted by", signal.Signals(stop.signum).name, held)
"""


@pytest.mark.skipif(not hasattr(signal, "pthread_sigmask"), reason="no signal masks")
@pytest.mark.parametrize("kill", [False, True])
def test_the_pool_forks_with_the_stop_signals_held_and_its_workers_without(kill):
    """Each worker forks with SIGINT and SIGTERM blocked in the parent (its hooks run to the end);
    a Ctrl-C sent meanwhile stops the run as the fork ends; the workers run with neither blocked
    (a blocked SIGTERM would keep them alive past their parent's death)."""
    done = subprocess.run(
        [sys.executable, "-c", POOL_FORK, "kill" if kill else "run"], cwd=ROOT, env=ENV, capture_output=True,
        text=True, timeout=HANG_GUARD_S,
    )  # fmt: skip
    both = "[True, 'after', True, 'after']"
    expected = f"interrupted by SIGINT {both}\n" if kill else f"ran {both} [False]\n"
    assert (done.returncode, done.stdout, done.stderr) == (0, expected, "")


#: A pool broken by the stop (its worker killed) while one of its futures is cancelled.
BROKEN_WITH_A_CANCELLED_FUTURE = """
import os, signal, time
from octgrasp_nlp.runtime.interrupts import Interrupted, stop_on_signals
from octgrasp_nlp.runtime.pools import start_pool
from octgrasp_nlp.runtime.processes import die_with_parent
try:
    with stop_on_signals():
        pool = start_pool(1, die_with_parent, ())
        try:
            jobs = [pool.submit(time.sleep, 30) for _ in range(4)]  # the last two wait in the pool
            while not jobs[0].running():
                time.sleep(0.01)
            print("cancelled", jobs[3].cancel())
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(30)
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
except Interrupted as stop:
    print("interrupted by", signal.Signals(stop.signum).name)
"""


def test_a_pool_broken_by_the_stop_with_a_future_cancelled_prints_nothing():
    """CPython before 3.12 (gh-107219) prints the pool manager thread's InvalidStateError here,
    under the run's error line (seen once in 40 Ctrl-Cs of a batch); :mod:`pools` ignores it."""
    done = subprocess.run(
        [sys.executable, "-c", BROKEN_WITH_A_CANCELLED_FUTURE], cwd=ROOT, env=ENV, capture_output=True, text=True,
        timeout=HANG_GUARD_S,
    )  # fmt: skip
    assert (done.returncode, done.stdout, done.stderr) == (0, "cancelled True\ninterrupted by SIGINT\n", "")


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_workers_die_with_a_killed_parent(tmp_path):
    folder = _box_and_disc(tmp_path)
    out = tmp_path / "out.jsonl"
    parent = octgrasp("batch", str(folder), "--out", str(out), "--workers", "2", *SLOW_GRASP)
    workers: list[int] = []

    def pool_started() -> bool:
        workers[:] = child_pids(parent.pid)
        return len(workers) >= 2 or parent.poll() is not None

    try:
        wait_until(pool_started, "the pool", every=0.05)
        assert len(workers) >= 2 and parent.poll() is None, "the pool never started"
        parent.kill()
        parent.wait(timeout=HANG_GUARD_S)
        # the waits below only guard against a hang: the workers die with their parent (its kill)
        wait_until(lambda: not any(is_alive(w) for w in workers), "the workers' deaths", every=0.05)
    finally:
        for w in workers:
            with contextlib.suppress(OSError):
                os.kill(w, signal.SIGKILL)
    # the kernel releases the dead run's lock once every process holding its
    # descriptor has exited (a descendant the poll above missed may take a moment)
    wait_until(lambda: _lock_free(out), "the dead run's lock", every=0.1)


def _lock_free(out: Path) -> bool:
    try:
        with OutputLock(out):
            return True
    except InputError:
        return False


# --- time limits -----------------------------------------------------------


def late_clock(real_readings: int) -> Callable[[], float]:
    """A stand-in for the deadlines' clock (:data:`runtime.deadline.clock`) that reads the real
    clock ``real_readings`` times and is infinitely late after: a time limit then passes once the
    search has reached that stage, whatever the machine's speed.  ``solve`` reads it once to set
    its limit; then the sweep reads it before each k1 row, the exact grid before each block of k1
    rows after its first."""
    readings = itertools.count()
    return lambda: time.perf_counter() if next(readings) < real_readings else math.inf


def test_a_time_limit_stops_the_sweep_after_the_row_it_passes_in(monkeypatch):
    from octgrasp_nlp.exact import sweep

    problem = load_problem(ROW1)
    monkeypatch.setattr(deadline, "clock", late_clock(2))  # set, then the limit passes during the first k1 row
    result = solve(problem, method="sweep", sweep_step=0.1, time_limit=3600.0)
    monkeypatch.undo()
    kappa1, phi1 = sweep.sweep_grid(problem.robot, 0.1)
    first_row = sweep.solve_model1(problem.robot, problem.circle, kappa1[:1], phi1)
    assert result.status == "partial" and result.stats["stopped_by_time_limit"]
    # the first row's guesses and no more (all 11 rows make 11 guesses and find 2 solutions)
    assert result.stats["guesses"] == first_row.guesses == 2 and result.solutions == []


def test_a_time_limit_stops_the_exact_grid_after_the_block_it_passes_in(monkeypatch):

    problem = load_problem(ROW1)
    rows = []
    for real_readings in (1, 2):  # set, then the limit passes during the first block, then during the second
        monkeypatch.setattr(deadline, "clock", late_clock(real_readings))
        result = solve(problem, method="exact", grid=(321, 720), time_limit=3600.0)
        assert result.status == "partial" and result.stats["stopped_by_time_limit"]
        assert result.stats["grid"][1] == 720
        rows.append(result.stats["grid"][0])
    assert 0 < rows[0] and rows[1] == 2 * rows[0] < 321  # one block of k1 rows, then two, of 321


#: Screen verdicts received before the grasp search's time limit passes (eight chunks of the pool's).
VERDICTS = 8 * SCREEN_CHUNK
#: Planes of that search (2050 pairs to screen).
PLANES = 2048


@pytest.mark.parametrize("workers", [1, 2])
def test_a_grasp_search_stops_at_its_time_limit_with_a_pool_too(monkeypatch, workers):
    """The limit passes during the screen of a PLANES-plane search, once VERDICTS verdicts are
    in (the stage reached, not a guess at how long the cuts take here: on a machine twice as
    slow they outlasted a 2.5 s limit): refinement and search do not start, the answer is
    partial with the pairs passed so far, and the search returns within a quarter of the time
    the rest of the screen would take at the pace measured before the limit (the pool's
    running chunks are short, the others cancelled; 0.04-0.05 of it measured here, two
    workers, beside six other jobs on two cores; waiting for every chunk takes more than all)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        bottle = load_object(OBJECTS / "bottle.toml")
    expired, arrived, passed = [False], [], []
    real = grasping.screened_pairs

    def staged(*args, **kwargs):  # screened_pairs, its verdicts timed and the limit passed at the VERDICTS-th
        bound = inspect.signature(real).bind(*args, **kwargs)
        verdicts = bound.arguments["verdicts"]

        def counted(pairs):
            for verdict in verdicts(pairs):
                arrived.append(time.perf_counter())
                expired[0] = len(arrived) >= VERDICTS
                passed.append(verdict)
                yield verdict

        bound.arguments["verdicts"] = counted
        return real(*bound.args, **bound.kwargs)

    # the deadlines' one clock: real until the VERDICTS-th verdict, infinitely late after
    monkeypatch.setattr(deadline, "clock", lambda: math.inf if expired[0] else time.perf_counter())
    monkeypatch.setattr(grasping, "screened_pairs", staged)
    result = grasp_object(bottle, planes=PLANES, workers=workers, time_limit=3600.0)
    returned = time.perf_counter()
    assert result.status == "partial" and result.stats["searched"] == result.stats["refined"] == 0
    assert len(arrived) == VERDICTS  # the screen stopped at the limit
    assert result.stats["screened"] == sum(passed[: VERDICTS - 1]) > 0  # those before the limit's verdict
    # seconds a verdict, from the end of the second chunk on (two workers finish chunks in pairs)
    pace = (arrived[-1] - arrived[2 * SCREEN_CHUNK - 1]) / (VERDICTS - 2 * SCREEN_CHUNK)
    rest = (result.stats["pairs"] - VERDICTS) * pace
    assert returned - arrived[-1] < rest / 4, (returned - arrived[-1], rest)


# --- input bounds ----------------------------------------------------------


@pytest.mark.parametrize("kind", ["fifo", "/dev/zero", "fifo robot", "fifo mesh"])
def test_fifos_and_devices_are_refused_without_reading(tmp_path, kind):
    fifo = tmp_path / ("m.stl" if kind == "fifo mesh" else "p.toml")
    os.mkfifo(fifo)
    args = {
        "fifo": ["solve", str(fifo)],
        "/dev/zero": ["solve", "/dev/zero"],
        "fifo robot": ["solve", ROW1, "--robot", str(fifo)],
        "fifo mesh": ["grasp", str(fifo)],
    }[kind]
    done = run(*args, preexec_fn=_limited_memory)
    assert done.returncode == 2
    one_error_line(done.stderr, "not a regular file")


def test_oversized_files_are_refused_by_their_size(tmp_path):
    text = tmp_path / "big.toml"
    with open(text, "wb") as handle:
        handle.truncate(2 << 20)  # sparse: nothing is written
    with pytest.raises(InputError, match="more than a TOML file may be"):
        load_problem(text)
    mesh = tmp_path / "big.stl"
    with open(mesh, "wb") as handle:
        handle.truncate(600 << 20)
    with pytest.raises(InputError, match="more than a mesh file may be"):
        load_mesh(mesh)


def test_huge_counts_are_clean_errors():
    done = run("solve", ROW1, "--starts", "99999999999999999999")
    assert done.returncode == 2
    one_error_line(done.stderr, "starts must be at most 100000")
    for options, field in [
        (lambda: SolveOptions(starts=10**9), "starts"),
        (lambda: GraspOptions(planes=10**9), "planes"),
        (lambda: GraspOptions(workers=100_000), "workers"),
        (lambda: GraspOptions(top=10**9), "top"),
        (lambda: GraspOptions(max_solves=10**12), "max solves"),
    ]:
        with pytest.raises(InputError, match=f"{field} must be at most"):
            options()
    done = run("grasp", str(OBJECTS / "disc.toml"), "--planes", str(10**9), preexec_fn=_limited_memory)
    assert done.returncode == 2
    one_error_line(done.stderr, "planes must be at most 100000")


@pytest.mark.parametrize(
    "flag, values, fragment",
    [
        ("--rotate", ["1e300", "0", "0"], "rotation vector"),
        ("--translate", ["1e308", "0", "0"], "translation"),
        ("--translate", ["1e5", "1e6", "0"], "translation"),
    ],
)
def test_absurd_poses_are_input_errors(capsys, flag, values, fragment):
    assert main(["grasp", str(OBJECTS / "disc.toml"), flag, *values, "--planes", "4", "--json", "-"]) == 2
    captured = capsys.readouterr()
    one_error_line(captured.err, fragment, "out of range")
    assert captured.out == ""


@pytest.mark.parametrize("line", ["center = [1e300, 0.0, 0.0]", "normal = [1e300, 1e300, 1e300]", "radius = 1e300"])
def test_absurd_circles_are_input_errors(tmp_path, capsys, line):
    key = line.split()[0]
    text = {"center": "center = [45.0, 37.5, 60.0]", "normal": "normal = [-0.55, 0.0, 0.83]", "radius": "radius = 22.5"}
    text[key] = line
    path = tmp_path / "p.toml"
    path.write_text("model = 1\n[circle]\n" + "\n".join(text.values()) + "\n")
    assert main(["solve", str(path), "--method", "exact"]) == 2
    one_error_line(capsys.readouterr().err, f"circle.{key}")


def _strict(text: str) -> dict:
    def refuse(constant: str) -> None:
        raise AssertionError(f"{constant} is not JSON")

    return json.loads(text, parse_constant=refuse)


def test_a_model3_grasp_without_a_clearance_is_valid_json(tmp_path):
    # A wheel whose rim circle passes through the base tangent to z0: Model 3,
    # no section before the circle, so no clearance to measure (null).
    wheel = tmp_path / "wheel.toml"
    wheel.write_text(
        '[object]\nshape = "cylinder"\nradius = 43.5\nheight = 4.0\n'
        f"translation = [-46.0, 0.0, 0.0]\nrotation = [{math.pi / 2!r}, 0.0, 0.0]\n"
    )
    from octgrasp_nlp import grasp

    result = grasp(wheel, wrap=0.7, planes=4, top=1)
    assert [g.model.number for g in result.grasps] == [3] and math.isnan(result.grasps[0].clearance)
    data = _strict(result.to_json())
    assert data["grasps"][0]["clearance"] is None


def test_a_mesh_trimesh_cannot_decode_is_explained_in_words(tmp_path, monkeypatch):
    # trimesh guesses a text encoding with charset_normalizer, an optional
    # package: without it, a random-bytes STL raised "No module named ...".
    monkeypatch.setitem(sys.modules, "charset_normalizer", None)
    path = tmp_path / "noise.stl"
    path.write_bytes(bytes(range(256)) * 4 + b"\xff\xfe")
    with pytest.raises(InputError) as caught:
        load_object(path)
    message = str(caught.value)
    assert "module" not in message and "charset" not in message and "STL" in message, message
