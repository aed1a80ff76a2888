"""Progress bars on stderr: a batch's jobs, and a grasp search's stages.

Each is a tqdm bar, only when asked (the command line asks when stderr is a
terminal and ``--quiet`` is not given).

- :class:`BatchProgress`: jobs done, failed and running, and the time left;
  lines printed meanwhile go through :meth:`BatchProgress.say`, which clears
  the bar first and draws it again after, so that records printed on stdout
  and the bar never overwrite each other.
- :class:`SearchProgress`: one bar through a search's stages (cutting the
  planes, screening and refining the circles, searching them), each with
  its items done of all and the time it has left.
"""

from __future__ import annotations

import os
import sys
from typing import Any, Callable, Iterable, Iterator, TypeVar

from tqdm import tqdm

T = TypeVar("T")

#: ``track(items, stage, total, unit)``: the items, counted as a stage of a progress bar
#: (:meth:`SearchProgress.track`); :func:`untracked` counts nothing.
Track = Callable[[Iterable[Any], str, int, str], Iterable[Any]]


#: The terminal size the bars assume where the terminal reports none: columns, rows.
FALLBACK_SIZE = (80, 24)


def bar_size() -> dict[str, Any]:
    """tqdm's size arguments: the terminal's, followed as it is resized; or a fixed
    :data:`FALLBACK_SIZE` where stderr's terminal reports 0 columns (a pseudo-terminal nobody
    gave a size: ``script`` run without a terminal around it, some IDE consoles), on which tqdm
    draws nothing at all (it takes the terminal for -1 rows high)."""
    try:
        columns = os.get_terminal_size(sys.stderr.fileno()).columns
    except (OSError, ValueError, AttributeError):  # not a terminal, or stderr replaced
        columns = 0
    if columns > 0:
        return {"dynamic_ncols": True}
    return {"ncols": FALLBACK_SIZE[0], "nrows": FALLBACK_SIZE[1]}


def untracked(items: Iterable[T], stage: str, total: int, unit: str) -> Iterable[T]:
    """A :data:`Track` that counts nothing: the items alone."""
    return items


class BatchProgress:
    """Counts of a batch run, drawn as a bar when ``shown``.

    Parameters
    ----------
    total : int
        Jobs this run will do.
    shown : bool
        Draw a bar on stderr (tqdm: done / total, the rate and the time left).

    Attributes
    ----------
    done, failed, running : int
        Jobs finished (error records included), finished with an error record,
        and running now.
    """

    def __init__(self, total: int, shown: bool) -> None:
        self.total, self.done, self.failed, self.running = total, 0, 0, 0
        self.bar: Any = tqdm(total=total, desc="jobs", unit="job", **bar_size()) if shown else None

    def __enter__(self) -> BatchProgress:
        return self

    def __exit__(self, *exc: object) -> None:
        if self.bar is not None:
            self.bar.close()

    def finished(self, record: dict[str, Any], running: int) -> None:
        """Count one finished job (``record``'s status) with ``running`` jobs still running."""
        self.done += 1
        self.failed += record.get("status") == "error"
        self.running = running
        if self.bar is not None:
            self.bar.set_postfix_str(f"failed {self.failed}, running {running}", refresh=False)
            self.bar.update(1)

    def say(self, write: Callable[[], None]) -> None:
        """Run ``write`` (which prints) with the bar cleared meanwhile."""
        if self.bar is None:
            write()
            return
        with tqdm.external_write_mode():
            write()

    def saying(self, write: Callable[[str], None]) -> Callable[[str], None]:
        """``write`` (a function printing a line) with the bar cleared meanwhile."""
        return lambda line: self.say(lambda: write(line))


class SearchProgress:
    """One grasp search's stages on one bar, drawn when ``shown``: ``NAME: STAGE`` and the
    items done of all (circles, planes), the rate and the time the stage has left.

    Parameters
    ----------
    name : str
        The object's name, first on the bar.
    shown : bool
        Draw the bar on stderr; otherwise every method does nothing.
    """

    def __init__(self, name: str, shown: bool) -> None:
        self.name, self.shown = name, shown
        self.bar: Any = None  # drawn from the first stage on

    def close(self) -> None:
        """Take the bar off the terminal (it leaves no line behind)."""
        if self.bar is not None:
            self.bar.close()

    def stage(self, what: str, total: int, unit: str = "circle") -> None:
        """Start a stage of ``total`` items (its count and clock from zero)."""
        if not self.shown:
            return
        if self.bar is None:
            desc = f"{self.name}: {what}"
            self.bar = tqdm(total=total, desc=desc, unit=unit, leave=False, file=sys.stderr, **bar_size())
            return
        self.bar.unit = unit
        self.bar.set_description_str(f"{self.name}: {what}", refresh=False)
        self.bar.reset(total=total)

    def advance(self, done: int = 1) -> None:
        """Count ``done`` more items of the stage as done; a stage done is drawn done (tqdm skips
        drawing an update that comes soon after another, or is smaller than those before it)."""
        if self.bar is not None and done:
            self.bar.update(done)
            if self.bar.total is not None and self.bar.n >= self.bar.total:
                self.bar.refresh()

    def track(self, items: Iterable[T], what: str, total: int, unit: str = "circle") -> Iterator[T]:
        """``items`` (``total`` of them) as a stage: each one counted once the consumer asks for the next."""
        self.stage(what, total, unit)
        for item in items:
            yield item
            self.advance()
