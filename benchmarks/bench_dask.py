"""Throughput of a batch on Dask (1 and 2 workers) against the plain in-process run.

    python benchmarks/bench_dask.py [--jobs 48] [--rounds 6] [--planes 8] [--quiet-wait 120] [--check]

The jobs: problems/objects/disc.toml with ``--planes`` cutting planes and a
different NLP seed each (a search of about a second), in manifests of
``jobs / rounds`` lines.  Each round runs its manifest with
:func:`batch.grasp_batch` three times, each into an output of its own: in
this process, on a LocalCluster of one worker process, and on one of two
(both clusters started once, and every process that runs jobs has done one
before: imports, CasADi's NLP builds).  Interleaving the engines round by
round spreads the load of other processes on the machine over all three, and
each engine's turn waits (up to ``--quiet-wait`` s) for an idle machine; the
CPU other processes used meanwhile is printed (from /proc/stat: Linux).
Printed: wall time and jobs per second per engine, the speed-up of 2 workers
over 1, Dask's overhead per job against the in-process run (the wall time
difference per job, and as a share of the in-process time per job; and the
same in CPU seconds of every process involved: this one, which also runs the
LocalCluster's scheduler, and the workers), the clusters' start-up, the
load average before each round, and whether the three engines wrote the
same records (without wall times).  Goals (issue 12): at least 1.7 times the
throughput with 2 workers, under 5 % overhead.  The machine has 2 cores and
other sessions may load it; ``--check`` exits 1 when a goal is missed.
"""

from __future__ import annotations

import argparse
import contextlib
import functools
import json
import math
import os
import platform
import shutil
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from dask.distributed import Client

from octgrasp_nlp import grasp_batch
from octgrasp_nlp.batch.cluster import local_cluster
from octgrasp_nlp.batch.jobs import Job
from octgrasp_nlp.batch.runner import run_job
from octgrasp_nlp.solving.results import without_timing

ROOT = Path(__file__).resolve().parents[1]
DISC = ROOT / "problems" / "objects" / "disc.toml"
GOAL_SPEEDUP = 1.7
GOAL_OVERHEAD = 0.05


def _load() -> str:
    return "load average %.2f, %.2f, %.2f" % os.getloadavg()


def _records(out: Path) -> list[str]:
    """The records of an output without wall times, sorted (their order is the engine's)."""
    entries = [json.loads(line) for line in out.read_text().splitlines()[1:]]
    return sorted(json.dumps(without_timing(e), allow_nan=False) for e in entries)


def _warm(planes: int) -> functools.partial:
    """One job, run where the batch's jobs will run, so that imports and NLP builds are not timed."""
    job = Job(DISC, {"seed": 10_000})
    pose = dict.fromkeys(("translation", "rotation", "grasp_point", "units", "at"))
    return functools.partial(run_job, job, None, pose, {"planes": planes, "workers": 1}, False)


def _busy_seconds() -> float:
    """CPU seconds the whole machine has been busy (not idle nor waiting), from /proc/stat."""
    fields = [int(v) for v in Path("/proc/stat").read_text().splitlines()[0].split()[1:]]
    return (sum(fields) - fields[3] - fields[4]) / os.sysconf("SC_CLK_TCK")


def _wait_for_quiet(limit: float) -> float:
    """Wait (up to ``limit`` s) until the machine is idle for a second; returns the busy share then."""
    deadline = time.monotonic() + limit
    while True:
        busy = _busy_seconds()
        time.sleep(1.0)
        share = (_busy_seconds() - busy) / (os.cpu_count() or 1)
        if share < 0.1 or time.monotonic() > deadline:
            return share


def _cpu_seconds() -> float:
    """CPU seconds of this process (user and system), of any process (sent to Dask workers too)."""
    times = os.times()
    return times.user + times.system


@dataclass
class Engine:
    """One way to run the batches, and what its rounds took."""

    name: str
    client: Client | None = None
    start_up: float = 0.0
    wall: float = 0.0
    cpu: float = 0.0
    others: float = 0.0
    records: list[str] = field(default_factory=list)

    def run(self, manifest: Path, out: Path, planes: int) -> None:
        cpu, busy = _cpu_seconds() + self._workers_cpu(), _busy_seconds()
        started = time.perf_counter()
        grasp_batch(manifest, out, scheduler=self.client, planes=planes)
        self.wall += time.perf_counter() - started
        used = _cpu_seconds() + self._workers_cpu() - cpu
        self.cpu += used
        self.others += max(0.0, _busy_seconds() - busy - used)  # other processes' CPU meanwhile
        self.records += _records(out)

    def _workers_cpu(self) -> float:
        return 0.0 if self.client is None else sum(self.client.run(_cpu_seconds).values())


def _cluster(stack: contextlib.ExitStack, workers: int, planes: int) -> Engine:
    started = time.perf_counter()
    cluster = stack.enter_context(local_cluster(workers))  # as --scheduler local starts it
    client = stack.enter_context(Client(cluster))
    client.run(_warm(planes))  # on every worker
    return Engine(f"Dask, {workers} worker{'s' if workers > 1 else ''}", client, time.perf_counter() - started)


def _report(engines: list[Engine], jobs: int) -> tuple[float, float]:
    """Print the table and the figures; returns (speed-up, wall overhead share)."""
    here, one, two = engines
    print("| engine | wall s | jobs/s | CPU s | other processes' CPU s meanwhile | start-up s |")
    print("|---|---|---|---|---|---|")
    for e in engines:
        print(f"| {e.name} | {e.wall:.2f} | {jobs / e.wall:.3f} | {e.cpu:.2f} | {e.others:.2f} | {e.start_up:.2f} |")
    per_job, overhead, cpu_overhead = here.wall / jobs, (one.wall - here.wall) / jobs, (one.cpu - here.cpu) / jobs
    speedup = one.wall / two.wall
    print(f"speed-up of 2 workers over 1: {speedup:.2f} (goal >= {GOAL_SPEEDUP})")
    print(
        f"Dask's overhead per job (1 worker against in-process): wall {overhead * 1000:+.1f} ms, "
        f"{overhead / per_job:+.1%} of {per_job:.3f} s (goal < {GOAL_OVERHEAD:.0%}); "
        f"CPU {cpu_overhead * 1000:+.1f} ms, {cpu_overhead / (here.cpu / jobs):+.1%}"
    )
    same = here.records == one.records == two.records
    print(f"same records on every engine (without wall times): {same}")
    return speedup, overhead / per_job if same else math.inf


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=48)
    parser.add_argument("--rounds", type=int, default=6)
    parser.add_argument("--planes", type=int, default=8)
    parser.add_argument("--quiet-wait", type=float, default=120.0, help="wait up to S s for an idle machine")
    parser.add_argument("--check", action="store_true", help="exit 1 if a goal is missed")
    args = parser.parse_args()
    size = args.jobs // args.rounds
    print(f"# {platform.node()} ({platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()})")
    jobs = size * args.rounds
    print(f"# python benchmarks/bench_dask.py --jobs {jobs} --rounds {args.rounds} --planes {args.planes}")
    with tempfile.TemporaryDirectory() as folder, contextlib.ExitStack() as stack:
        work = Path(folder)
        shutil.copy(DISC, work / "disc.toml")
        _warm(args.planes)()
        engines = [Engine("in-process"), _cluster(stack, 1, args.planes), _cluster(stack, 2, args.planes)]
        for r in range(args.rounds):
            print(f"# round {r + 1}: {_load()}")
            manifest = work / f"jobs{r}.jsonl"
            seeds = range(r * size, (r + 1) * size)
            lines = (json.dumps({"mesh": "disc.toml", "seed": s}, allow_nan=False) + "\n" for s in seeds)
            manifest.write_text("".join(lines))
            for i, engine in enumerate(engines):
                busy = _wait_for_quiet(args.quiet_wait)
                if busy >= 0.1:
                    print(f"# {engine.name}: the machine is {busy:.0%} busy after waiting {args.quiet_wait:g} s")
                engine.run(manifest, work / f"out{r}-{i}.jsonl", args.planes)
        print(f"# after: {_load()}")
        speedup, overhead = _report(engines, jobs)
    missed = speedup < GOAL_SPEEDUP or overhead >= GOAL_OVERHEAD
    return 1 if args.check and missed else 0


if __name__ == "__main__":
    raise SystemExit(main())
