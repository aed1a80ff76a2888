"""numba's ``njit``, its compiled code cached on disk where there is somewhere to cache it.

The search's hot loops are compiled by numba on first use and cached (``cache=True``) beside
their modules, or in ``~/.cache`` when the package's directory is read-only, or where
``NUMBA_CACHE_DIR`` says.  With none of those writable (a read-only install run by a user
without a home: a service account, a read-only container) numba refuses to cache, and
``njit(cache=True)`` raises when the module is imported; the loops are then compiled without a
cache, in every process again (10-30 s), and a warning on the ``octgrasp_nlp`` logger (one
``warning:`` line in the command line) says how to give numba a cache.
"""

from __future__ import annotations

import logging
from typing import Any, Callable

from numba import njit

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
