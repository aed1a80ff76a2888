"""Batch manifests, Dask as the engine and graspability maps (issue 12).

One LocalCluster of 2 worker processes serves the module (started once; its
workers import this worktree's package, as the test process's sys.path is
handed to spawned processes).  The jobs are the disc of problems/objects cut
by 4 planes (about 0.7 s each) and boxes out of reach (milliseconds).
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import pytest
import trimesh

from helpers import HANG_GUARD_S, child_pids, is_alive, wait_until
from octgrasp_nlp import InputError, grasp_batch
from octgrasp_nlp.batch.jobs import ManifestError, collect_jobs, job_keys, object_key
from octgrasp_nlp.batch.reach import reach_map
from octgrasp_nlp.cli.commands import main

distributed = pytest.importorskip("dask.distributed")
dask = pytest.importorskip("dask")

ROOT = Path(__file__).resolve().parents[1]
DISC = ROOT / "problems" / "objects" / "disc.toml"
ENV = dict(os.environ, PYTHONPATH=str(ROOT))
#: Four small jobs: the disc where its file puts it, moved, turned, and out of reach.
JOBS = [
    {"mesh": "disc.toml", "planes": 4},
    {"mesh": "disc.toml", "planes": 4, "at": [40, 30, 60]},
    {"mesh": "disc.toml", "planes": 4, "at": [30, 37.5, 60], "rotation": [0, 0.3, 0]},
    {"mesh": "disc.toml", "planes": 4, "at": [400, 30, 60]},
]


@pytest.fixture(scope="module")
def client():
    from octgrasp_nlp.batch.cluster import local_cluster  # needs dask (skipped above without it)

    with local_cluster(2) as cluster, distributed.Client(cluster) as dask_client:  # as --scheduler local makes it
        yield dask_client


def manifest(folder: Path, jobs: list[dict], name: str = "jobs.jsonl") -> Path:
    folder.mkdir(exist_ok=True)
    (folder / "disc.toml").write_text(DISC.read_text() + "mass = 0.4\n")  # light enough to be held
    path = folder / name
    path.write_text("".join(json.dumps(job) + "\n" for job in jobs))
    return path


def lines(out: Path) -> list[str]:
    """The records of a batch output, as their lines, sorted by key."""
    found = [line for line in out.read_text().splitlines() if '"format": "octgrasp-batch"' not in line]
    return sorted(found, key=lambda line: json.loads(line)["key"])


def far_box(path: Path, x: float) -> Path:
    box = trimesh.creation.box(extents=[20, 20, 20])
    box.apply_translation([x, 0, 0])
    box.export(path)
    return path


@pytest.fixture(scope="module")
def in_process(tmp_path_factory):
    """The four jobs' manifest, and the header and records of the plain in-process run (the reference);
    records name their files, so every engine's run reads this manifest (into another output)."""
    folder = tmp_path_factory.mktemp("reference")
    out = folder / "out.jsonl"
    grasp_batch(manifest(folder, JOBS), out, timing=False)
    return folder / "jobs.jsonl", out.read_text().splitlines()[0], lines(out)


def slower(jobs: Path) -> Path:
    """The four jobs and a slower one (2 s), last: a run still runs after its first record."""
    path = jobs.with_name("more.jsonl")
    path.write_text(jobs.read_text() + json.dumps({"mesh": "disc.toml", "planes": 24}) + "\n")
    return path


# --- the manifest ----------------------------------------------------------


def test_bad_manifest_lines_are_all_reported_by_number_before_anything_runs(tmp_path, capsys):
    path = manifest(tmp_path, [{"mesh": "disc.toml", "planes": 4}])
    with path.open("a") as handle:
        handle.write("\n")  # line 2: blank, skipped
        handle.write('{"mesh": "disc.toml", "plnes": 4}\n')
        handle.write('{"mesh": "objects/none.stl"}\n')
        handle.write('{"mesh": "disc.toml", "at": [1, 2, 3], "translation": [1, 2, 3]}\n')
        handle.write("{not json\n")
        handle.write('{"mesh": "disc.toml", "planes": 4}\n')  # line 1 again
        handle.write('{"mesh": "disc.toml", "wrap": 3, "max-solves": 2}\n')
    out = tmp_path / "out.jsonl"
    with pytest.raises(ManifestError) as caught:
        grasp_batch(path, out)
    errors = caught.value.errors
    assert [e.split(":")[0] for e in errors] == [f"line {n}" for n in (3, 4, 5, 6, 7, 8)]
    assert errors[0].startswith(
        "line 3: unknown key 'plnes' (did you mean planes? known: mesh, units, scale, translation, rotation, at, "
    )
    assert errors[1] == f"line 4: mesh not found: objects/none.stl (looked for {tmp_path}/objects/none.stl)"
    assert errors[2].startswith("line 5: at and translation both given")
    assert errors[4] == "line 7: the same job as line 1 (same mesh, pose and options)"
    assert errors[5] == "line 8: wrap must be in (0, 2], got 3.0"
    assert str(caught.value).startswith(f"{path}: 6 bad lines, nothing run: line 3: unknown key 'plnes'")
    assert str(caught.value).endswith("; " + errors[-1]) and not out.exists()  # all six named (up to 10)
    assert main(["batch", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("error: ") and "line 4: mesh not found" in err


def test_csv_manifests_name_their_columns_and_cells(tmp_path):
    shutil.copy(DISC, tmp_path / "disc.toml")
    (tmp_path / "a.csv").write_text("mesh,at,plnes\ndisc.toml,1 2 3,4\n")
    with pytest.raises(InputError, match=r"a.csv line 1: unknown key 'plnes' \(did you mean planes\?"):
        collect_jobs(tmp_path / "a.csv", {})
    (tmp_path / "b.csv").write_text("mesh,at,planes,wrap-rule\ndisc.toml,40 30 60,4,paper\ndisc.toml,,x,\n")
    with pytest.raises(InputError, match=r"b.csv line 3: planes must be an integer, got 'x'"):
        collect_jobs(tmp_path / "b.csv", {})
    (tmp_path / "c.csv").write_text('mesh,at,planes\ndisc.toml,"[40, 30, 60]",4\n,,\ndisc.toml,,4\n')
    (tmp_path / "c.jsonl").write_text(
        '{"mesh": "disc.toml", "at": [40, 30, 60], "planes": 4}\n{"mesh": "disc.toml", "planes": 4}\n'
    )
    jobs = collect_jobs(tmp_path / "c.csv", {})
    assert [job.own for job in jobs] == [{"at": [40.0, 30.0, 60.0], "planes": 4}, {"planes": 4}]
    assert job_keys(jobs) == job_keys(collect_jobs(tmp_path / "c.jsonl", {}))  # one job, one key, either format


def test_keys_hold_pose_and_options_and_an_edited_line_alone_is_redone(tmp_path, monkeypatch):
    folder = tmp_path / "objs"
    folder.mkdir()
    far_box(folder / "far.stl", 500.0)
    out = tmp_path / "out.jsonl"
    assert len(grasp_batch(folder, out, planes=4)) == 1
    jobs = [{"mesh": "objs/far.stl"}, {"mesh": "objs/far.stl", "at": [600, 0, 0]}, {"mesh": "objs/far.stl", "top": 2}]
    path = tmp_path / "jobs.jsonl"
    path.write_text("".join(json.dumps(job) + "\n" for job in jobs))
    written = grasp_batch(path, out, planes=4)  # the mesh alone has the folder's key: done already
    key = object_key(folder / "far.stl")
    assert [r["key"] for r in written] == [f'{key}?{{"at":[600.0,0.0,0.0]}}', f'{key}?{{"top":2}}']
    assert [r["job"] for r in written] == [{"at": [600.0, 0.0, 0.0]}, {"top": 2}] and written[0]["point"][0] == 600
    jobs[1]["at"] = [700, 0, 0]
    path.write_text("".join(json.dumps(job) + "\n" for job in jobs))
    assert [r["job"] for r in grasp_batch(path, out, planes=4)] == [{"at": [700.0, 0.0, 0.0]}]
    assert grasp_batch(path, out, planes=4) == []
    monkeypatch.chdir(tmp_path)  # a list of jobs: paths relative to the current folder
    listed = grasp_batch([{"mesh": "objs/far.stl", "max-solves": 3}, "objs/far.stl"], out, planes=4)
    assert [r["job"] for r in listed] == [{"max_solves": 3}]
    with pytest.raises(
        ManifestError, match=r"^jobs: 2 bad jobs, nothing run: job 1: unknown key 'tpo' .*; job 2: no mesh"
    ):
        grasp_batch([{"mesh": "objs/far.stl", "tpo": 3}, {"at": [1, 2, 3]}], out, planes=4)


# --- Dask --------------------------------------------------------------------


def test_records_are_the_same_bytes_whatever_the_engine(tmp_path, client, in_process):
    jobs, header, reference = in_process
    assert len(reference) == 4 and {json.loads(r)["status"] for r in reference} == {"ok", "infeasible"}
    for name, scheduler in (("client", client), ("address", client.scheduler.address)):
        out = tmp_path / f"{name}.jsonl"
        said: list[str] = []
        grasp_batch(jobs, out, timing=False, scheduler=scheduler, on_message=said.append)
        assert out.read_text().splitlines()[0] == header  # one header: a run on either engine resumes the other
        assert lines(out) == reference
        assert said[0].startswith("dask: 2 worker(s), 2 thread(s); dashboard http")


def test_a_worker_killed_mid_run_loses_nothing(tmp_path, client):
    jobs = [{"mesh": "disc.toml", "planes": 8, "seed": seed} for seed in range(4)]
    pids = list(client.run(os.getpid).values())
    killed: list[int] = []

    def kill_one(record: dict) -> None:
        if not killed:  # both workers are busy with the next jobs now
            os.kill(pids[0], signal.SIGKILL)
            killed.append(pids[0])

    out = tmp_path / "out.jsonl"
    written = grasp_batch(manifest(tmp_path, jobs), out, timing=False, scheduler=client, on_record=kill_one)
    assert killed and pids[0] not in client.run(os.getpid).values()
    keys = [json.loads(line)["key"] for line in lines(out)]
    assert len(keys) == 4 == len(set(keys)) == len(written)  # every job once, none twice
    assert {r["status"] for r in written} == {"ok"}


def _octgrasp(*args: str) -> subprocess.Popen:
    command = [sys.executable, "-m", "octgrasp_nlp", *args]
    return subprocess.Popen(command, cwd=ROOT, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_for_records(out: Path, proc: subprocess.Popen, count: int) -> None:
    def written() -> bool:
        return proc.poll() is not None or (out.exists() and out.read_text().count('"key"') >= count)

    wait_until(written, f"{count} record(s)", every=0.02)
    assert proc.poll() is None, f"the run ended before {count} record(s): {proc.poll()}"


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_resume_after_the_client_is_killed_writes_every_record_once(tmp_path, in_process):
    out = tmp_path / "out.jsonl"
    jobs, _, reference = in_process
    jobs = slower(jobs)
    proc = _octgrasp("batch", str(jobs), "--out", str(out), "--no-timing", "--scheduler", "local", "--workers", "2")
    try:
        _wait_for_records(out, proc, 1)
        workers = child_pids(proc.pid)
        proc.kill()
        proc.wait(timeout=HANG_GUARD_S)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert workers
    wait_until(lambda: not any(is_alive(w) for w in workers), "the workers' deaths", every=0.05)  # died with it
    before = len(lines(out))
    assert 1 <= before < 5
    written = grasp_batch(jobs, out, timing=False)  # the in-process engine resumes a Dask run's output
    assert len(written) == 5 - before
    found = lines(out)
    assert len(found) == 5 == len({json.loads(line)["key"] for line in found})  # every record once
    assert set(reference) < set(found)  # the local cluster's records are the in-process run's bytes


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_ctrl_c_stops_a_local_cluster_run_and_its_workers_cleanly(tmp_path, in_process):
    out = tmp_path / "out.jsonl"
    command = [sys.executable, "-m", "octgrasp_nlp", "batch", str(slower(in_process[0])), "--out", str(out)]
    proc = subprocess.Popen(
        [*command, "--scheduler", "local", "--workers", "2"],
        cwd=ROOT, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
    )  # fmt: skip
    try:
        _wait_for_records(out, proc, 1)
        workers = child_pids(proc.pid)
        os.killpg(proc.pid, signal.SIGINT)  # as a Ctrl-C does: to the whole process group
        _, err = proc.communicate(timeout=HANG_GUARD_S)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130
    said = err.splitlines()
    assert said[0].startswith("dask: 2 worker(s)") and said[-1].startswith("error: interrupted by SIGINT")
    assert all(line.startswith("warning: ") for line in said[1:-1]) and "Traceback" not in err, err
    assert workers
    wait_until(lambda: not any(is_alive(w) for w in workers), "the workers' deaths", every=0.05)
    assert out.read_text().endswith("\n")  # whole lines only


def _listening(port: int) -> list[str]:
    """The addresses this process listens on at ``port`` (a LocalCluster's scheduler runs here)."""
    import psutil  # distributed's own dependency

    found = psutil.Process().net_connections(kind="inet")
    return sorted({c.laddr.ip for c in found if c.status == psutil.CONN_LISTEN and c.laddr.port == port})


def _port(address: str) -> int:
    return int(address.rsplit(":", 1)[1].split("/")[0])


def test_a_local_clusters_scheduler_and_dashboard_listen_on_this_machine_only(client):
    """Dask's default dashboard address (":8787", as this package gave ":0" before issue 20) listens on
    every interface (0.0.0.0), where anyone on the network sees the jobs and the mesh paths."""
    dashboard, scheduler = _port(client.dashboard_link), _port(client.scheduler.address)
    assert _listening(dashboard) == ["127.0.0.1"]
    assert _listening(scheduler) == ["127.0.0.1"]


def test_a_dashboard_address_asked_for_is_where_it_listens(tmp_path):
    import socket

    with socket.socket() as probe:  # a port free now (the kernel hands out another one after)
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    far_box(tmp_path / "far.stl", 500.0)
    seen: list[tuple[str, list[str]]] = []
    grasp_batch(
        tmp_path / "far.stl", tmp_path / "out.jsonl", planes=4, scheduler="local", workers=1,
        dashboard=f"127.0.0.1:{port}", on_message=lambda line: seen.append((line, _listening(port))),
    )  # fmt: skip
    assert seen[0][0].startswith(f"dask: 1 worker(s), 1 thread(s); dashboard http://127.0.0.1:{port}/status")
    assert seen[0][1] == ["127.0.0.1"]  # listening while the cluster runs
    assert _listening(port) == []  # and closed with it


@pytest.mark.parametrize(
    "extra, fragment",
    [
        (["--scheduler", "local", "--dashboard", "8787"], "argument --dashboard: the address must be HOST:PORT"),
        (["--scheduler", "local", "--dashboard", "localhost:http"], "must be HOST:PORT"),
        (["--scheduler", "local", "--dashboard", "127.0.0.1:70000"], "must be HOST:PORT"),
        (["--scheduler", "tcp://127.0.0.1:1", "--dashboard", "127.0.0.1:0"], "a dashboard address is for a local"),
        (["--dashboard", "127.0.0.1:0"], "a dashboard address is for a local cluster"),
    ],
)
def test_a_bad_dashboard_is_one_error_before_the_output_is_touched(tmp_path, capsys, extra, fragment):
    far_box(tmp_path / "far.stl", 500.0)
    out = tmp_path / "out.jsonl"
    assert main(["batch", str(tmp_path / "far.stl"), "--out", str(out), *extra]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("error: ") and fragment in err, err
    assert not out.exists()


def _tls_pair(folder: Path) -> tuple[str, str]:
    """A self-signed certificate for 127.0.0.1 (its own CA) and its key, PEM files."""
    if shutil.which("openssl") is None:
        pytest.skip("no openssl to make a certificate")
    cert, key = folder / "cert.pem", folder / "key.pem"
    subprocess.run(
        ["openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "1", "-subj", "/CN=127.0.0.1",
         "-addext", "subjectAltName=IP:127.0.0.1", "-keyout", str(key), "-out", str(cert)],
        check=True, capture_output=True,
    )  # fmt: skip
    return str(cert), str(key)


def test_a_tls_scheduler_runs_jobs_with_dasks_own_tls_settings(tmp_path):
    """The docs' remote example: a tls:// scheduler and worker, the client's certificate in Dask's
    config (distributed.comm.tls.*); without it, one error naming those settings (was a traceback)."""
    cert, key = _tls_pair(tmp_path)
    tls = ["--tls-ca-file", cert, "--tls-cert", cert, "--tls-key", key]
    info = tmp_path / "scheduler.json"
    scheduler = subprocess.Popen(
        [sys.executable, "-m", "distributed.cli.dask_scheduler", "--protocol", "tls", "--host", "127.0.0.1",
         "--port", "0", "--dashboard-address", "127.0.0.1:0", "--scheduler-file", str(info), *tls],
        env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )  # fmt: skip
    worker = None
    try:
        wait_until(lambda: info.exists() and bool(info.read_text().strip()), "the scheduler's file", every=0.1)
        address = json.loads(info.read_text())["address"]
        assert address.startswith("tls://127.0.0.1:")
        worker = subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_worker", "--scheduler-file", str(info),
             "--nworkers", "1", "--nthreads", "1", *tls],
            env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        )  # fmt: skip
        far_box(tmp_path / "far.stl", 500.0)
        out = tmp_path / "out.jsonl"
        with pytest.raises(InputError, match=r"needs Dask's TLS settings: distributed.comm.tls.ca-file, "):
            grasp_batch(tmp_path / "far.stl", out, planes=4, scheduler=address)
        settings = {
            "distributed.comm.tls.ca-file": cert,
            "distributed.comm.tls.client.cert": cert,
            "distributed.comm.tls.client.key": key,
        }
        said: list[str] = []
        with dask.config.set(settings):  # the job waits for the worker
            written = grasp_batch(tmp_path / "far.stl", out, planes=4, scheduler=address, on_message=said.append)
        assert [r["status"] for r in written] == ["infeasible"] and said[0].startswith("dask: ")
    finally:
        for proc in (worker, scheduler):
            if proc is not None:
                proc.terminate()
                proc.wait(timeout=HANG_GUARD_S)


_AFTER_A_STOP = """
import logging, signal
from octgrasp_nlp.batch import cluster
from octgrasp_nlp.runtime import interrupts
log = logging.getLogger("distributed.scheduler")
with cluster._quiet(logging.ERROR):
    log.error("before the stop")
    interrupts._pending = signal.SIGINT
    log.error("Couldn't gather keys: {'run_job-1': 'queued'}")
interrupts._pending = None
log.error("after the block")
"""


def test_distributed_errors_after_a_stop_do_not_reach_stderr():
    """Once a signal asked the run to stop, the scheduler's errors about what the stop did (a
    result lost with its stopped worker: "Couldn't gather keys", seen once in the test above) are
    not the user's; before the stop, and after the block, an error reaches stderr (in a process
    of its own: distributed's stderr handler, as the command line has it)."""
    done = subprocess.run(
        [sys.executable, "-c", _AFTER_A_STOP], env=ENV, capture_output=True, text=True, timeout=HANG_GUARD_S
    )
    assert done.returncode == 0, done.stderr
    assert "before the stop" in done.stderr and "after the block" in done.stderr
    assert "gather" not in done.stderr


def test_a_job_that_kills_every_worker_it_runs_on_is_an_error_record():
    from octgrasp_nlp.batch.cluster import record_of  # needs dask (skipped above without it)

    class Lost:
        def result(self):
            raise distributed.KilledWorker("octgrasp-job", None, 3)

    assert record_of(Lost()) == {
        "status": "error",
        "error": "every Dask worker that ran it died (4 tries: a crash or out of memory)",
    }


def test_without_a_scheduler_dask_is_never_imported(tmp_path):
    far_box(tmp_path / "far.stl", 500.0)
    code = (
        "import sys; from octgrasp_nlp import grasp_batch; "
        f"grasp_batch({str(tmp_path / 'far.stl')!r}, {str(tmp_path / 'out.jsonl')!r}, planes=4); "
        "print(sorted(m for m in ('dask', 'distributed') if m in sys.modules))"
    )
    done = subprocess.run([sys.executable, "-c", code], env=ENV, capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[]"


def test_a_missing_dask_is_one_clear_error_before_the_output_is_touched(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "octgrasp_nlp.batch.cluster", None)  # as if dask were not installed
    far_box(tmp_path / "far.stl", 500.0)
    with pytest.raises(InputError, match=r"needs dask.distributed .*pip install 'dask\[distributed\]'"):
        grasp_batch(tmp_path / "far.stl", tmp_path / "out.jsonl", scheduler="local")
    assert not (tmp_path / "out.jsonl").exists()
    with pytest.raises(InputError, match="workers sizes a local cluster"):
        grasp_batch(tmp_path / "far.stl", tmp_path / "out.jsonl", scheduler="tcp://127.0.0.1:1", workers=4)


# --- reach -------------------------------------------------------------------


def test_reach_maps_a_small_box_and_draws_it(tmp_path, client):
    out, png = tmp_path / "reach.jsonl", tmp_path / "reach.png"
    box = (30, 170, 0, 140, 50, 120)  # most points out of the arm's reach: searched in milliseconds
    found = reach_map(DISC, box, 70, out, scheduler=client, plot=png, planes=4, timing=False, mass=0.4)
    assert found.points.shape == (18, 3) and len(found.written) == 18  # 3 x 3 x 2 points
    records = [json.loads(line) for line in out.read_text().splitlines()]
    assert records[0]["options"]["records"] == "reach" and records[0]["options"]["planes"] == 4
    first = records[1]
    assert set(first) >= {"at", "rotation", "status", "grasps", "epsilon", "load_margin", "file", "key"}
    assert sorted(tuple(r["at"]) for r in records[1:]) == sorted(map(tuple, found.points.tolist()))
    graspable, best, counts, decided = found.per_point()
    assert 0 < graspable.sum() < 18 and decided.all()
    assert all(r["epsilon"] is None for r in records[1:] if r["grasps"] == 0)
    assert png.read_bytes().startswith(b"\x89PNG")
    # a grasp batch never resumes into a map
    with pytest.raises(InputError, match="holds reach-map records, not grasp-batch ones"):
        grasp_batch(DISC, out, planes=4)


def test_reach_cli_writes_the_map_and_resumes(tmp_path, capsys):
    out, png = tmp_path / "reach.jsonl", tmp_path / "reach.png"
    args = ["reach", str(DISC), "--box", "300", "310", "0", "0", "60", "60", "--step", "10", "--out", str(out)]
    assert main([*args, "--plot", str(png), "--rotations", "2"]) == 0
    said = capsys.readouterr().out.splitlines()
    assert said[-1] == f"{DISC}: graspable at 0 of 2 grid points; records in {out}"
    assert json.loads(out.read_text().splitlines()[0])["options"]["planes"] == 32  # reach's default
    assert len(lines(out)) == 4 and png.read_bytes().startswith(b"\x89PNG")
    assert main([*args, "--rotations", "2"]) == 0 and len(lines(out)) == 4  # resumed: nothing redone
