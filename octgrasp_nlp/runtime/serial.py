"""One call of the package's numerical entry points at a time in a process.

The solvers behind them are shared process-wide: one CasADi/IPOPT function per robot, model and
objective (``optim.nlp.cached_nlp``), Newton's (``optim.newton``), one HiGHS instance
(``grasping.wrenchspace``), and the FCL, libigl and rtree structures of an object that callers
pass again.  None of them may run in two threads at once: two threads calling ``solve`` crashed
the process (a segmentation fault in CasADi), and two calling ``grasp`` made HiGHS fail and a load
margin come back 0 (a user's trial, 2026-12-22).  So the entry points (``solve``, ``compare``,
``grasp``, ``grasp_object``, ``Planner.update``, ``plan_approach``, the physics check) hold
:data:`LOCK` while they run: called from several threads, they run one after another, each with
the answer it gives alone.  For searches in parallel, use processes (``workers=N``, a batch on
Dask): each has its own solvers.

The lock is re-entrant (an entry point calls others), and a process forked while it is held (the
search's workers) starts with a fresh one (:func:`os.register_at_fork`): the thread that held it
does not exist there.  The batch drivers do not take it: an in-process Dask worker thread could
then never get it while the driver waits for it.
"""

from __future__ import annotations

import functools
import os
import threading
from typing import Any, Callable, TypeVar

__all__ = ["LOCK", "serialised"]

#: Held by an entry point while it runs (re-entrant).
LOCK = threading.RLock()

F = TypeVar("F", bound=Callable[..., Any])


def _fresh_lock() -> None:
    global LOCK
    LOCK = threading.RLock()


if hasattr(os, "register_at_fork"):  # POSIX; where there is no fork there is nothing to do
    os.register_at_fork(after_in_child=_fresh_lock)


def serialised(function: F) -> F:
    """``function`` run while holding :data:`LOCK` (the module docstring)."""

    @functools.wraps(function)
    def run_alone(*args: Any, **kwargs: Any) -> Any:
        with LOCK:  # the module's lock as it is now: a forked child's is fresh
            return function(*args, **kwargs)

    return run_alone  # type: ignore[return-value]
