"""Stopping on SIGINT and SIGTERM, inside IPOPT too.

CasADi checks for signals while IPOPT iterates, and when the Python handler
raises (a KeyboardInterrupt) it stops IPOPT, prints
``WARNING("KeyboardInterruptException")`` on stderr and *returns* (status
``NonIpopt_Exception_Thrown``): the exception is swallowed, and a multistart
would go on and report a complete run.  So the handlers here record the
signal in a module-level flag, and every IPOPT call runs inside
:func:`native_call`: during the call the handlers only record (IPOPT ends
its current solve, bounded by its ``max_iter``; about 10 ms on the OctArm's
NLP, and no warning), and after it :class:`Interrupted` is raised when the
flag is set.  Outside native calls the handlers raise at once, so Python
code stops at its next bytecode.

- :func:`stop_on_signals` (the command line) turns SIGINT and SIGTERM into
  :class:`Interrupted` for the whole run and stops pool workers at once
  (:func:`processes.stop_children`); a second signal while stopping ends the
  process by the signal's default action.
- Without it (a script), :func:`native_call` still catches a Ctrl-C during
  IPOPT, so that a KeyboardInterrupt reaches the caller instead of a result.

A handler that raises can land where Python cannot propagate an exception:
a fork's hooks (``os.register_at_fork``: logging's lock release, run when a
pool forks its workers), a ``__del__``, a weakref callback.  Python then
prints "Exception ignored in ..." with a traceback and goes on as if no
signal had come.  So pools fork inside :func:`held_signals` (the signals wait
at the kernel until the fork is done: :mod:`pools`), and within
:func:`stop_on_signals` an :class:`Interrupted` lost that way is asked for
again: sent once more to the main thread a moment later, it is raised at a
later bytecode, and nothing is printed.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time
from contextlib import contextmanager
from typing import Any, Iterator

from .processes import STOP_SIGNALS, stop_children

#: The signal received and not yet acted upon (None: none).
_pending: int | None = None
#: Inside a :func:`native_call`: the handlers record and do not raise.
_native = False
#: The signal was sent again by :func:`_ask_again` (an Interrupted was lost): not a second one.
_again = False


class Interrupted(KeyboardInterrupt):
    """The run was stopped by a signal.

    Attributes
    ----------
    signum : int
        ``signal.SIGINT`` or ``signal.SIGTERM``; a command exits with
        ``128 + signum`` (130, 143).
    """

    def __init__(self, signum: int) -> None:
        super().__init__(f"interrupted by {signal.Signals(signum).name}")
        self.signum = signum


def interrupted() -> int | None:
    """The signal that asked the run to stop, or None."""
    return _pending


def _stop(signum: int, frame: Any) -> None:
    """The command line's handler: record, stop the workers, raise."""
    global _pending, _again
    if _pending is not None and not _again:  # a second signal while stopping: die of it
        signal.signal(signum, signal.SIG_DFL)
        os.kill(os.getpid(), signum)
        return
    _pending, _again = signum, False
    stop_children(0.5)
    if not _native:
        raise Interrupted(signum)


#: Seconds a lost signal waits before it is sent again: time for the main thread to leave the hook
#: that lost it (a fork's hooks take microseconds); one handled inside a hook again is sent again.
AGAIN_AFTER_S = 0.01


def _ask_again(signum: int) -> None:
    """Send the signal once more to the main thread, from a helper thread, after a moment: sent
    at once, it would be handled while the main thread still waits in ``Thread.start``, in the
    hook that lost it."""
    global _again
    time.sleep(AGAIN_AFTER_S)
    if _pending is None:  # the run ended meanwhile (stop_on_signals left): nothing to stop
        return
    _again = True
    signal.pthread_kill(threading.main_thread().ident, signum)  # type: ignore[arg-type]


def _lost_or_shown(unraisable: Any, show: Any) -> None:
    """``sys.unraisablehook`` within :func:`stop_on_signals`: an :class:`Interrupted` raised where
    it cannot propagate is asked for again; anything else is shown by ``show`` (the previous hook)."""
    if isinstance(unraisable.exc_value, Interrupted) and _pending is not None:
        threading.Thread(target=_ask_again, args=(_pending,), name="interrupt-again", daemon=True).start()
        return
    show(unraisable)


@contextmanager
def held_signals() -> Iterator[None]:
    """Within the block, SIGINT and SIGTERM wait at the kernel (blocked), and are handled when it
    ends: around a fork, whose hooks would lose an exception (see the module docstring).  The
    children inherit the block; :func:`processes.die_with_parent` lifts it.  Main thread with
    ``pthread_sigmask`` only (elsewhere a no-op)."""
    if not hasattr(signal, "pthread_sigmask") or threading.current_thread() is not threading.main_thread():
        yield
        return
    before = signal.pthread_sigmask(signal.SIG_BLOCK, STOP_SIGNALS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, before)  # a waiting signal is handled here


def _record(signum: int, frame: Any) -> None:
    """The handler during one IPOPT call of a script: record."""
    global _pending
    _pending = signum


@contextmanager
def stop_on_signals() -> Iterator[None]:
    """Within the block, SIGINT and SIGTERM raise :class:`Interrupted` (also
    from inside IPOPT, see the module docstring); the previous handlers come
    back afterwards.  Main thread only (elsewhere a no-op)."""
    global _pending, _again
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _pending, _again = None, False
    previous = {s: signal.signal(s, _stop) for s in STOP_SIGNALS}
    shown = sys.unraisablehook
    sys.unraisablehook = lambda unraisable: _lost_or_shown(unraisable, shown)
    try:
        yield
    finally:
        sys.unraisablehook = shown
        for signum, handler in previous.items():
            signal.signal(signum, handler)
        _pending, _again = None, False  # acted upon: later calls in this process start afresh


@contextmanager
def native_call() -> Iterator[None]:
    """Around a call into native code that swallows KeyboardInterrupt (IPOPT
    through CasADi): after it, raise :class:`Interrupted` if a signal came.

    When SIGINT still has Python's default handler (a script, main thread),
    a recording handler stands in for the call and the flag is cleared once
    raised, so that the caller may catch the KeyboardInterrupt and go on.
    """
    global _pending, _native
    main = threading.current_thread() is threading.main_thread()
    own = main and signal.getsignal(signal.SIGINT) is signal.default_int_handler
    if own:
        signal.signal(signal.SIGINT, _record)
    outer, _native = _native, main
    try:
        yield
    finally:
        _native = outer
        if own:
            signal.signal(signal.SIGINT, signal.default_int_handler)
    signum = _pending
    if signum is not None:
        if own:
            _pending = None
        raise Interrupted(signum)
