"""One time limit, as a value every stage takes: :class:`Deadline`.

The public keyword stays ``time_limit`` (seconds or None, on ``solve`` and ``grasp``); the entry
point turns it into a Deadline once (:meth:`Deadline.after`) and hands that down, so that every
stage (a sweep's k1 rows, the exact grid's blocks, the IPOPT starts, the cuts, the screen, the
searches) asks the same question the same way: :meth:`Deadline.expired`.

Every deadline reads one clock, :data:`clock` (``time.perf_counter``, seconds): a test swaps
that one name to make a limit pass at the stage it chooses, not at a wall time.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Callable

__all__ = ["NEVER", "Deadline", "clock"]

#: The clock of every deadline (seconds; read at each call, so that a test may replace it).
clock: Callable[[], float] = time.perf_counter


@dataclass(frozen=True)
class Deadline:
    """A time limit: the :data:`clock` reading after which no further stage starts.

    Attributes
    ----------
    end : float
        The clock reading (s) the limit passes at; ``math.inf``: no limit (the clock is then
        never read).
    """

    end: float = math.inf

    @classmethod
    def after(cls, seconds: float | None) -> Deadline:
        """The limit ``seconds`` (s) from now; None: no limit."""
        return cls() if seconds is None else cls(clock() + seconds)

    @property
    def limited(self) -> bool:
        """Whether there is a limit at all (a stage may then work in smaller steps)."""
        return self.end != math.inf

    def expired(self) -> bool:
        """Whether the limit has passed (never, without one)."""
        return self.limited and clock() > self.end

    def remaining(self) -> float:
        """Seconds until the limit passes, 0 once it has (``math.inf`` without one)."""
        return max(0.0, self.end - clock()) if self.limited else math.inf


#: No time limit.
NEVER = Deadline()
