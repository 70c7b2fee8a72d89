"""Respawn back-off: how long to wait before restarting a node that died.

The first respawn waits ``initial`` seconds; each further quick death doubles the delay up
to ``maximum``. A node that ran for at least ``stable_after`` seconds before dying counts as
having been stable, so the delay starts again from ``initial``. Pure logic, no processes.
"""

from __future__ import annotations

from dataclasses import dataclass, field

STABLE_RUN_TIME = 10.0  # s a node must run before its back-off resets
MIN_DOUBLED = 0.1  # s: a respawn_delay of 0 restarts at once, then doubles from this


@dataclass
class Backoff:
    """Delay sequence ``initial, 2*initial, 4*initial, ... <= maximum`` (seconds)."""

    initial: float
    maximum: float
    stable_after: float = STABLE_RUN_TIME
    _next: float = field(init=False)

    def __post_init__(self) -> None:
        self._next = self.initial

    def next_delay(self, ran_for: float) -> float:
        """Delay before the next start, given how long (s) the dead process had run."""
        if ran_for >= self.stable_after:
            self._next = self.initial
        delay = self._next
        self._next = min(max(self._next * 2.0, self.initial, MIN_DOUBLED), self.maximum)
        return delay
