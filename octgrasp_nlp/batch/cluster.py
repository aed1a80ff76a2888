"""Batch jobs on Dask: a LocalCluster on this machine or an existing cluster.

:func:`dask_results` runs a batch's jobs on ``dask.distributed`` and yields
each job's record as it arrives (``as_completed``: completion order, not job
order); the batch (:mod:`batch`) writes them, so the output is one JSONL
written by the client, with the batch's keys, resume and lock.

- ``"local"``: a ``LocalCluster`` of ``workers`` processes, one thread each,
  started and closed by the run, its scheduler and its dashboard listening
  on this machine only (127.0.0.1; the dashboard elsewhere when asked).  Its
  workers ignore SIGINT (a Ctrl-C reaches the whole process group; this
  process stops them, see :mod:`interrupts`), and die when this process
  dies, even by SIGKILL (distributed's nanny pipe).
- an address (``"tcp://host:8786"``): ``Client(address)`` on a running
  cluster, whose workers must import this octgrasp and read the mesh paths
  (a shared file system).
- a ``Client``: used as it is, not closed.

Each job is submitted once with ``retries`` (for an exception in the job;
a job's own failures are error records and never raise); a job whose worker
is lost (killed, out of memory) is rerun by the scheduler on another worker,
up to ``distributed.scheduler.allowed-failures`` times (3): at its fourth
loss it becomes an error record (``KilledWorker``).  A future completes once, so no
record is written twice.  A failure of the cluster itself (a worker that
cannot unpickle the job, a lost scheduler) stops the run with an InputError;
the records written so far stay, and a later run resumes after them.

This module imports dask at once: :mod:`batch` imports it only for a Dask run.
"""

from __future__ import annotations

import contextlib
import gc
import importlib.util
import logging
import signal
import threading
import time
from typing import Any, Callable, Generator, Iterator, Sequence

import dask
from dask.distributed import Client, KilledWorker, LocalCluster, as_completed

from ..core.errors import InputError
from ..runtime.interrupts import interrupted

#: The scheduler argument that starts a LocalCluster.
LOCAL = "local"
#: Retries of a job that raised (a lost worker's jobs are rescheduled anyway).
RETRIES = 2
#: Seconds to reach a scheduler (a scheduler is up or not: Dask's default 30 s is long to wait for a typo).
CONNECT_SECONDS = 10.0
#: Seconds between two looks at the cluster's size (for the progress bar).
SIZE_SECONDS = 2.0
#: Where a LocalCluster's dashboard listens unless asked otherwise: this machine only (Dask's
#: ":8787" is every interface, where anyone on the network sees the jobs and the mesh paths),
#: any free port (other runs may hold 8787).
DASHBOARD = "127.0.0.1:0"
#: Dask's settings of a client's TLS (dask config; DASK_DISTRIBUTED__COMM__TLS__CA_FILE and so on).
TLS_SETTINGS = ("distributed.comm.tls.ca-file", "distributed.comm.tls.client.cert", "distributed.comm.tls.client.key")


def dask_setup(worker: Any) -> None:
    """Worker preload (``preload=["octgrasp_nlp.cluster"]``): leave SIGINT to the client.

    A Ctrl-C on a terminal reaches every process of the group; the client
    decides (it stops the run and its cluster), so a worker restarted by its
    nanny must not die of it with a traceback either.
    """
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)


@contextlib.contextmanager
def _quiet(level: int = logging.CRITICAL) -> Iterator[None]:
    """distributed's loggers at ``level`` within the block, and silent on their own
    handlers once a signal asked the run to stop (closing a cluster whose workers
    were stopped logs what the user asked for as errors; so does the scheduler,
    when a result being gathered is lost with its stopped worker)."""
    loggers = [logging.getLogger(name) for name in ("distributed", "tornado", "asyncio")]
    levels = [logger.level for logger in loggers]
    handlers = [handler for logger in loggers for handler in logger.handlers]
    for logger in loggers:
        logger.setLevel(level)
    for handler in handlers:
        handler.addFilter(_before_a_stop)
    try:
        yield
    finally:
        for logger, old in zip(loggers, levels):
            logger.setLevel(old)
        for handler in handlers:
            handler.removeFilter(_before_a_stop)


def _before_a_stop(record: logging.LogRecord) -> bool:
    """A logging filter: pass records until a signal asks the run to stop."""
    return interrupted() is None


@contextlib.contextmanager
def _closing(thing: Any) -> Iterator[Any]:
    """``thing`` (a Client, a LocalCluster or None), closed after the block, quietly."""
    try:
        yield thing
    finally:
        if thing is not None:
            with _quiet():
                thing.close()


def local_cluster(workers: int, dashboard: str = DASHBOARD) -> LocalCluster:
    """A LocalCluster as ``--scheduler local`` starts it: ``workers`` processes of one thread each,
    its dashboard at ``dashboard`` (HOST:PORT; by default 127.0.0.1 and any free port), distributed's
    logs at ERROR, workers that leave SIGINT to this process.

    glibc's trimming of freed memory is left at its default (no ``MALLOC_TRIM_THRESHOLD_``
    unless this process's environment sets one): Dask's 64 kB makes the search's many small
    arrays about 10 % slower, and one job per process has no memory to give back meanwhile.
    The workers' statistical profiler is off (the dashboard's profile page stays empty).
    """
    # Started with SIGINT ignored, which the spawned workers inherit (a Python
    # handler would not be): none dies of a Ctrl-C before its preload runs.
    main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN) if main else None
    try:
        settings = {
            "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
            # The statistical profiler samples each worker's thread every 10 ms: CPU a plain run does not spend.
            "distributed.worker.profile.enabled": False,
        }
        with dask.config.set(settings):
            return LocalCluster(
                n_workers=workers,
                threads_per_worker=1,
                processes=True,
                dashboard_address=dashboard,
                preload=[__name__],
                silence_logs=logging.ERROR,  # a lost worker is rerun, not a line on the user's stderr
            )
    except Exception as exc:  # (a signal is a KeyboardInterrupt: it passes)
        raise InputError(f"cannot start a local Dask cluster of {workers} worker(s): {exc}") from None
    finally:
        if main:
            signal.signal(signal.SIGINT, previous)


@contextlib.contextmanager
def dask_client(scheduler: Any, workers: int, dashboard: str | None = None) -> Iterator[Client]:
    """A client for ``scheduler`` (``"local"``: a LocalCluster of ``workers`` with its dashboard at
    ``dashboard``, default :data:`DASHBOARD`; an address or a ``Client``), closed after the block
    with its LocalCluster (a given Client is left open)."""
    if isinstance(scheduler, Client):
        yield scheduler
        return
    if not isinstance(scheduler, str) or not scheduler:
        raise InputError(f"scheduler must be 'local' or a Dask scheduler's address, got {scheduler!r}")
    with (
        _quiet(logging.ERROR),
        _closing(local_cluster(workers, dashboard or DASHBOARD) if scheduler == LOCAL else None) as cluster,
    ):
        client, reason = None, ""
        try:
            client = Client(cluster if cluster is not None else scheduler, timeout=CONNECT_SECONDS)
        except (OSError, TimeoutError, ValueError, TypeError) as exc:  # TypeError: tls:// without TLS settings
            reason = f"{_first_line(exc)}{_tls_hint(scheduler)}"
        if client is None:
            # The half-made Client lives on in the failure's traceback; were it collected later, inside
            # the next Client's start (a script trying again), its __del__ would deadlock that start
            # (distributed 2026.11): raised outside the handler, with no context, it is collected now.
            gc.collect()
            raise InputError(f"cannot reach the Dask scheduler at {scheduler}: {reason}")
        with _closing(client):
            yield client


def _first_line(exc: BaseException) -> str:
    return str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__


def _tls_hint(scheduler: str) -> str:
    """What a ``tls://`` address needs, when Dask's settings do not give a client certificate."""
    if not scheduler.startswith("tls://") or dask.config.get(TLS_SETTINGS[1], None):
        return ""
    return f" (a tls:// scheduler needs Dask's TLS settings: {', '.join(TLS_SETTINGS)})"


def describe(client: Client, local: bool) -> list[str]:
    """Lines about the cluster for the user: its workers and dashboard (stderr)."""
    threads = client.nthreads()
    lines = [f"dask: {len(threads)} worker(s), {sum(threads.values())} thread(s); dashboard {client.dashboard_link}"]
    if local and importlib.util.find_spec("bokeh") is None:
        lines[0] += " (serves pages once bokeh is installed: pip install bokeh)"
    if any(n > 1 for n in threads.values()):
        lines.append("warning: some Dask workers run several threads: one job per process is what octgrasp expects")
    return lines


def record_of(future: Any) -> dict[str, Any]:
    """A finished future's record; a job that kept killing its workers is an error record."""
    try:
        return future.result()
    except KilledWorker as exc:
        tries = getattr(exc, "allowed_failures", 3) + 1
        return {
            "status": "error",
            "error": f"every Dask worker that ran it died ({tries} tries: a crash or out of memory)",
        }
    except Exception as exc:
        raise InputError(
            f"the Dask cluster failed to run a job ({type(exc).__name__}: {str(exc)[:200]}); "
            "do its workers import this octgrasp and see the mesh files?"
        ) from None


def dask_results(
    jobs: Sequence[Any],
    work: Callable[[Any], dict[str, Any]],
    scheduler: Any,
    workers: int,
    on_message: Callable[[str], None] | None = None,
    dashboard: str | None = None,
) -> Generator[tuple[int, dict[str, Any], int], None, None]:
    """Run ``work(job)`` for every job on Dask; yield ``(index, record, running)`` as each finishes.

    Parameters
    ----------
    jobs : sequence
        Picklable jobs (:class:`jobs.Job`).
    work : callable
        Picklable (a module's function or a partial of one): job -> record.
    scheduler : "local", str or Client
    workers : int
        Worker processes of a LocalCluster.
    on_message : callable, optional
        Called with lines about the cluster (its dashboard's address).
    dashboard : str, optional
        HOST:PORT of a LocalCluster's dashboard (default :data:`DASHBOARD`: this machine only).

    Yields
    ------
    index : int
        Of the job in ``jobs``.
    record : dict
    running : int
        Jobs still running (at most the cluster's threads).
    """
    with dask_client(scheduler, workers, dashboard) as client:
        for line in describe(client, scheduler == LOCAL):
            if on_message is not None:
                on_message(line)
        futures = {client.submit(work, job, pure=False, retries=RETRIES): i for i, job in enumerate(jobs)}
        threads, looked = sum(client.nthreads().values()), time.monotonic()
        try:
            for future in as_completed(futures):
                index = futures.pop(future)
                record = record_of(future)
                future.release()
                if time.monotonic() - looked > SIZE_SECONDS:
                    threads, looked = sum(client.nthreads().values()), time.monotonic()
                yield index, record, min(len(futures), threads)
        finally:
            if futures:
                with _quiet():
                    client.cancel(list(futures))
