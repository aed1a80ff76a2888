"""Throughput of a batch on Dask (1 and 2 workers) against the plain in-process run.

    python benchmarks/bench_dask.py [--jobs 48] [--planes 8] [--check]

The jobs: problems/objects/disc.toml with ``--planes`` cutting planes and a
different NLP seed each (a search of about a second), from one manifest.
Three runs of :func:`batch.grasp_batch` on the same manifest, each into an
output of its own, each after every process that runs jobs has done one
(imports, CasADi's NLP builds): in this process, on a LocalCluster of one
worker process, and on one of two.  Printed: jobs per second, the speed-up of
2 workers over 1, Dask's overhead per job against the in-process run (wall
time difference per job, and as a share of the in-process time per job), the
cluster's start-up, and whether the three outputs hold the same records
(without wall times).  Goals (issue 12): at least 1.7 times the throughput
with 2 workers, under 5 % overhead.  The machine has 2 cores and other
sessions may load it: the load average is printed before and after, and
``--check`` exits 1 when a goal is missed.
"""

from __future__ import annotations

import argparse
import functools
import json
import logging
import os
import platform
import shutil
import tempfile
import time
from pathlib import Path

from dask.distributed import Client, LocalCluster

from octgrasp_nlp import grasp_batch
from octgrasp_nlp.batch import run_job
from octgrasp_nlp.jobs import Job
from octgrasp_nlp.results import without_timing

ROOT = Path(__file__).resolve().parents[1]
DISC = ROOT / "problems" / "objects" / "disc.toml"
GOAL_SPEEDUP = 1.7
GOAL_OVERHEAD = 0.05


def _load() -> str:
    return "load average %.2f, %.2f, %.2f" % os.getloadavg()


def _records(out: Path) -> list[str]:
    entries = [json.loads(line) for line in out.read_text().splitlines()[1:]]
    return sorted(json.dumps(without_timing(e)) for e in entries)


def _warm(planes: int) -> functools.partial:
    """One job, run where the batch's jobs will run, so that imports and NLP builds are not timed."""
    job = Job(DISC, {"seed": 10_000})
    pose = dict.fromkeys(("translation", "rotation", "grasp_point", "units", "at"))
    return functools.partial(run_job, job, None, pose, {"planes": planes, "workers": 1}, False)


def _run(manifest: Path, out: Path, planes: int, scheduler=None) -> tuple[float, list[dict]]:
    started = time.perf_counter()
    written = grasp_batch(manifest, out, scheduler=scheduler, planes=planes)
    return time.perf_counter() - started, written


def _on_dask(workers: int, manifest: Path, out: Path, planes: int) -> tuple[float, float, list[dict]]:
    """(cluster start-up s, batch wall s, records) on a LocalCluster of ``workers`` processes."""
    started = time.perf_counter()
    cluster = LocalCluster(
        n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0", silence_logs=logging.ERROR
    )
    with cluster, Client(cluster) as client:
        client.run(_warm(planes))  # on every worker
        start_up = time.perf_counter() - started
        wall, written = _run(manifest, out, planes, client)
    return start_up, wall, written


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=48)
    parser.add_argument("--planes", type=int, default=8)
    parser.add_argument("--check", action="store_true", help="exit 1 if a goal is missed")
    args = parser.parse_args()
    print(f"# {platform.node()} ({platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()})")
    print(f"# python benchmarks/bench_dask.py --jobs {args.jobs} --planes {args.planes}")
    print(f"# before: {_load()}")
    with tempfile.TemporaryDirectory() as folder:
        work = Path(folder)
        shutil.copy(DISC, work / "disc.toml")
        manifest = work / "jobs.jsonl"
        manifest.write_text("".join(json.dumps({"mesh": "disc.toml", "seed": s}) + "\n" for s in range(args.jobs)))
        _warm(args.planes)()
        here, written = _run(manifest, work / "here.jsonl", args.planes)
        seconds = sum(r["seconds"] for r in written)
        start1, one, _ = _on_dask(1, manifest, work / "one.jsonl", args.planes)
        start2, two, _ = _on_dask(2, manifest, work / "two.jsonl", args.planes)
        same = _records(work / "here.jsonl") == _records(work / "one.jsonl") == _records(work / "two.jsonl")
    per_job = here / args.jobs
    overhead = (one - here) / args.jobs
    speedup = one / two
    print(f"# after: {_load()}")
    print("| engine | wall s | jobs/s | start-up s |")
    print("|---|---|---|---|")
    print(f"| in-process | {here:.2f} | {args.jobs / here:.3f} | - |")
    print(f"| Dask, 1 worker | {one:.2f} | {args.jobs / one:.3f} | {start1:.2f} |")
    print(f"| Dask, 2 workers | {two:.2f} | {args.jobs / two:.3f} | {start2:.2f} |")
    print(f"searches alone (the records' seconds, in-process): {seconds:.2f} s, {seconds / args.jobs:.3f} s per job")
    print(f"speed-up of 2 workers over 1: {speedup:.2f} (goal >= {GOAL_SPEEDUP})")
    print(
        f"Dask's overhead per job: {overhead * 1000:+.1f} ms, {overhead / per_job:+.1%} of {per_job:.3f} s "
        f"(goal < {GOAL_OVERHEAD:.0%})"
    )
    print(f"same records on every engine (without wall times): {same}")
    missed = speedup < GOAL_SPEEDUP or overhead / per_job >= GOAL_OVERHEAD or not same
    return 1 if args.check and missed else 0


if __name__ == "__main__":
    raise SystemExit(main())
