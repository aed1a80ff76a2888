"""numba's ``njit``, its compiled code cached on disk where there is somewhere to cache it.

The search's hot loops are compiled by numba on first use and cached (``cache=True``) beside
their modules, or in ``~/.cache`` when the package's directory is read-only, or where
``NUMBA_CACHE_DIR`` says.  With none of those writable (a read-only install run by a user
without a home: a service account, a read-only container) numba refuses to cache, and
``njit(cache=True)`` raises when the module is imported; the loops are then compiled without a
cache, in every process again (10-30 s), and a warning on the ``octgrasp_nlp`` logger (one
``warning:`` line in the command line) says how to give numba a cache.

The first run after an install compiles them (10-30 s); :func:`announce_compilation` lets the
command line say so, on a terminal, as it begins, instead of leaving the run silent that long.
"""

from __future__ import annotations

import logging
import os
from typing import Any, Callable

from numba import njit
from numba.core import event

_log = logging.getLogger("octgrasp_nlp")
#: Whether the warning of a missing cache was given (once a process).
_WARNED: list[bool] = []


def compiled(function: Callable | None = None, *, error_model: str = "python") -> Any:
    """``numba.njit(cache=True, error_model=error_model)``, or without the cache where numba
    finds nowhere to write one (a warning, once a process).  Use as ``@compiled`` or
    ``@compiled(error_model="numpy")`` (a division by zero gives inf or NaN, as numpy's does)."""

    def decorate(f: Callable) -> Any:
        try:
            return njit(cache=True, error_model=error_model)(f)
        except RuntimeError as error:
            if "cannot cache" not in str(error):
                raise
            if not _WARNED:
                _WARNED.append(True)
                _log.warning(
                    "numba has nowhere to cache octgrasp's compiled loops (the package's directory and "
                    "~/.cache are not writable): each process compiles them again, 10-30 s; set "
                    "NUMBA_CACHE_DIR to a writable directory"
                )
            return njit(error_model=error_model)(f)

    return decorate if function is None else decorate(function)


#: What :func:`announce_compilation` says, once, as numba first compiles one of the package's loops.
COMPILING_NOTE = "note: compiling octgrasp's loops (numba): once after an install, 10-30 s; later runs read them"


class _FirstCompilation(event.Listener):
    """A numba event listener that calls ``say`` at the first compilation (not a read from the
    cache: numba sends no "numba:compile" event for those) of a function whose module begins with
    ``prefix``, in the process that installed it (not in the pool workers forked from it)."""

    def __init__(self, say: Callable[[str], None], prefix: str) -> None:
        self.say, self.prefix, self.pid, self.said = say, prefix, os.getpid(), False

    def on_start(self, ev: event.Event) -> None:
        module = getattr(getattr(ev.data.get("dispatcher"), "py_func", None), "__module__", "") or ""
        if not self.said and os.getpid() == self.pid and module.startswith(self.prefix):
            self.said = True
            self.say(COMPILING_NOTE)

    def on_end(self, ev: event.Event) -> None:
        pass


#: The listeners installed by :func:`announce_compilation`, by prefix (one each a process).
_ANNOUNCERS: dict[str, _FirstCompilation] = {}


def announce_compilation(say: Callable[[str], None], prefix: str = "octgrasp_nlp.") -> None:
    """Have ``say`` called with :data:`COMPILING_NOTE` once, when numba first compiles (rather
    than reads from its cache) a loop of a module whose name begins with ``prefix``, in this
    process; for the rest of the process.  Called again (the command line's ``main`` run twice
    in one process), the first ``say`` stays: the note is still said once."""
    if prefix not in _ANNOUNCERS:
        _ANNOUNCERS[prefix] = _FirstCompilation(say, prefix)
        event.register("numba:compile", _ANNOUNCERS[prefix])
