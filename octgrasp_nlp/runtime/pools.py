"""The package's process pools: forked whole with the stop signals held, quiet when stopped.

:func:`start_pool` is how the package starts a pool.  Two things can go
wrong when a run is stopped (SIGINT, SIGTERM: :mod:`interrupts`) while a pool
is in use, and both print a traceback under the run's one ``error:`` line:

- A signal handled while the pool forks runs its handler inside a fork
  hook (``os.register_at_fork``, e.g. logging's lock release), where the
  :class:`interrupts.Interrupted` it raises cannot propagate.  So the
  workers are forked at once, inside :func:`interrupts.held_signals`; the
  signal waits at the kernel and is handled as the fork ends.
- CPython before 3.12 (gh-107219): a pool that breaks (its workers killed
  by :func:`processes.stop_children`) while one of its futures is cancelled
  kills its manager thread with ``InvalidStateError`` in
  ``Future.set_exception``.  CPython 3.12 ignores that error there;
  :func:`start_pool` installs a ``threading.excepthook`` that ignores it
  in a pool's manager thread (and only there) on older versions.
"""

from __future__ import annotations

import multiprocessing
import sys
import threading
from concurrent.futures import InvalidStateError, ProcessPoolExecutor
from typing import Any, Callable

from .interrupts import held_signals

#: Marks the excepthook installed here, so that it is installed once.
_MARK = "_octgrasp_pool_race"


def _ignore_cancelled_future_race() -> None:
    """On CPython < 3.12, ignore gh-107219's ``InvalidStateError`` in pool manager threads."""
    shown = threading.excepthook
    if sys.version_info >= (3, 12) or getattr(shown, _MARK, False):
        return

    def hook(args: threading.ExceptHookArgs) -> None:
        in_pool = args.thread is not None and type(args.thread).__module__ == "concurrent.futures.process"
        if not (in_pool and isinstance(args.exc_value, InvalidStateError)):
            shown(args)

    setattr(hook, _MARK, True)
    threading.excepthook = hook


def start_pool(count: int, initializer: Callable[..., None], initargs: tuple[Any, ...]) -> ProcessPoolExecutor:
    """A pool of ``count`` worker processes, started now.

    Parameters
    ----------
    count : int
        Workers.
    initializer, initargs
        Run in each worker as it starts; it must call
        :func:`processes.die_with_parent`, which unblocks the signals the
        workers are forked with.

    Returns
    -------
    concurrent.futures.ProcessPoolExecutor
        With start method fork (Linux before Python 3.14), its workers forked
        now, all at the first job, with SIGINT and SIGTERM held; with spawn or
        forkserver (no fork of this process) as the pool starts them.
    """
    _ignore_cancelled_future_race()
    if multiprocessing.get_start_method() != "fork":  # spawn, forkserver: this process does not fork
        return ProcessPoolExecutor(count, initializer=initializer, initargs=initargs)
    with held_signals():  # a signal during the fork's hooks would be lost (see the module docstring)
        pool = ProcessPoolExecutor(count, initializer=initializer, initargs=initargs)
        pool.submit(int)  # a job that does nothing: it forks the workers
    return pool
