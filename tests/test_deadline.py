"""The one time limit (:mod:`octgrasp_nlp.runtime.deadline`), on a clock the test sets."""

from __future__ import annotations

import math

import pytest

from octgrasp_nlp.runtime import deadline
from octgrasp_nlp.runtime.deadline import NEVER, Deadline


class Clock:
    """A clock that reads ``now`` (s) and counts its readings."""

    def __init__(self, now: float) -> None:
        self.now, self.readings = now, 0

    def __call__(self) -> float:
        self.readings += 1
        return self.now


def test_a_deadline_passes_after_its_seconds_on_the_clock(monkeypatch):
    clock = Clock(100.0)
    monkeypatch.setattr(deadline, "clock", clock)
    limit = Deadline.after(2.5)
    assert limit.end == 102.5 and limit.limited
    assert not limit.expired() and limit.remaining() == pytest.approx(2.5)
    clock.now = 102.5  # at the end itself the limit has not passed yet
    assert not limit.expired() and limit.remaining() == 0.0
    clock.now = 102.6
    assert limit.expired() and limit.remaining() == 0.0


@pytest.mark.parametrize("limit", [Deadline.after(None), NEVER, Deadline()])
def test_no_limit_never_expires_and_never_reads_the_clock(monkeypatch, limit):
    clock = Clock(math.inf)
    monkeypatch.setattr(deadline, "clock", clock)
    assert not limit.limited and not limit.expired() and limit.remaining() == math.inf
    assert clock.readings == 0  # a stage without a limit costs no clock reading
