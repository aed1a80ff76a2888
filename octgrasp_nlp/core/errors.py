"""Exceptions for the two ways a request can fail before any solving.

:class:`InputError` is bad user input (a malformed file, an unknown name, a
number out of range).  :class:`UnsupportedMethod` is a valid request that the
chosen method cannot serve (the paper's sweep on Model 3, say); it is not a
``ValueError``, so that code asking "does this method handle that?" can never
mistake a bad input for an answer.  The CLI prints either after ``error:`` and
exits with code 2.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable


def did_you_mean(key: str, known: Iterable[str], named: bool = False) -> str | None:
    """``did you mean K?`` for the known key K nearest to an unknown ``key`` (``key: did you mean K?``
    when ``named``: one of several unknown keys), None when none is near."""
    close = difflib.get_close_matches(str(key), list(known), n=1, cutoff=0.6)
    if not close:
        return None
    return f"{key}: did you mean {close[0]}?" if named else f"did you mean {close[0]}?"


class InputError(ValueError):
    """A problem, robot, pin or option that cannot be used.

    The message is one line meant for the user; the CLI prints it after
    ``error:`` and exits with code 2.
    """


class UnsupportedMethod(Exception):
    """A method asked for a problem it does not handle.

    Attributes
    ----------
    method : str
        The method asked for.
    supported : tuple of str
        The methods that do handle the problem (never empty: ``nlp`` handles
        every problem).
    """

    def __init__(self, message: str, method: str, supported: tuple[str, ...]) -> None:
        super().__init__(message)
        self.method = method
        self.supported = supported
