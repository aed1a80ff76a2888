"""Worker processes that never outlive the process that started them.

:func:`die_with_parent` is called by the initializer of every process pool
of the package (:func:`pools.start_pool`): on Linux
the kernel sends the worker SIGTERM when its parent dies, however it dies
(``kill -9`` included: ``prctl(PR_SET_PDEATHSIG)``); elsewhere a daemon
thread polls the parent's pid.  A worker leaves SIGINT to its parent (a
Ctrl-C reaches the whole process group; the parent decides) and dies on
SIGTERM.  :func:`stop_children` ends a process's pool workers at once, for a
parent that is being interrupted and cannot wait for their current jobs.
:func:`usable_cpus` is how many workers a run starts unless told.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import multiprocessing
import os
import signal
import sys
import threading
import time

from .deadline import Deadline

_PR_SET_PDEATHSIG = 1  # <linux/prctl.h>
#: The signals a run stops on (:mod:`interrupts`), blocked while a pool forks.
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)
#: Seconds between two looks at the parent's pid where prctl is missing.
WATCH_SECONDS = 0.5


def usable_cpus() -> int:
    """The CPUs this process may run on: its affinity mask (``taskset``, a container's cpuset),
    which ``os.cpu_count`` ignores; ``os.cpu_count`` where there is no mask (macOS, Windows)."""
    if hasattr(os, "sched_getaffinity"):
        return max(1, len(os.sched_getaffinity(0)))
    return os.cpu_count() or 1


def _kernel_kills_orphans(signum: int) -> bool:
    """Ask Linux to send ``signum`` to this process when its parent dies."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        return libc.prctl(_PR_SET_PDEATHSIG, signum, 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


def _watch_parent(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(WATCH_SECONDS)
    os._exit(1)  # the parent is gone: nothing left to work for


def die_with_parent() -> None:
    """Pool initializer: end this worker when its parent process ends.

    SIGTERM gets its default action (death) and SIGINT is ignored (the parent
    stops its workers itself, see :func:`stop_children`); both are then
    unblocked (a pool forks with them blocked, :func:`interrupts.held_signals`:
    a SIGTERM sent meanwhile kills the worker here).  The parent-death
    signal is SIGTERM on Linux, a watchdog thread elsewhere.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if hasattr(signal, "pthread_sigmask"):  # forked inside interrupts.held_signals: lift the block
        signal.pthread_sigmask(signal.SIG_UNBLOCK, STOP_SIGNALS)
    parent_process = multiprocessing.parent_process()
    parent = parent_process.pid if parent_process is not None and parent_process.pid else os.getppid()
    if not _kernel_kills_orphans(signal.SIGTERM):
        threading.Thread(target=_watch_parent, args=(parent,), name="die-with-parent", daemon=True).start()
    if os.getppid() != parent:  # the parent died before the request took effect
        os._exit(1)


def stop_children(timeout: float = 1.0) -> None:
    """Terminate this process's multiprocessing children (pool workers) and
    wait up to ``timeout`` seconds for them, killing those still alive."""
    children = multiprocessing.active_children()
    for child in children:
        child.terminate()
    grace = Deadline.after(timeout)
    for child in children:
        child.join(grace.remaining())
        if child.is_alive():
            child.kill()
