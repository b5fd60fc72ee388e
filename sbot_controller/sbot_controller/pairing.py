"""The controller's pairing of a step's camera scan with its proximity reading, without ROS.

The simulator sends each step's Proximity and CameraScan on two topics, so either may come
first, and the controller steps once per scan with the proximity of the same step:

- a scan whose proximity is there is stepped at once; otherwise it waits for it;
- the proximity it waits for releases it;
- a waiting scan is stepped with the latest proximity, whatever its step, when a newer scan
  comes or after `timeout` (a free-running driver's readings need not come in pairs); the same
  scan sent again is not newer, and goes on waiting;
- a scan of the step answered last is a lock-stepped simulator asking again (a command was
  lost): it is answered again, never stepped twice. Not step 0, with which a reset world
  starts over.

Messages are anything with a `step`; the clock is passed in (monotonic seconds).
Both sides of the protocol: docs/design.md#lock-step.
"""

from collections.abc import Callable
from dataclasses import dataclass, field
import time
from typing import Any, NamedTuple, Protocol

#: [s] How long a scan waits for the Proximity of its own step before the latest one is used.
PAIRING_TIMEOUT = 2.0


class Stepped(Protocol):
    step: int


class Pair(NamedTuple):
    """A scan to step now, with the proximity to step it with (None: none came yet)."""

    scan: Any
    proximity: Any


@dataclass
class ScanDecision:
    """What a scan's arrival calls for, in this order: answer the last step again, or step
    these pairs."""

    repeat: bool = False
    steps: list[Pair] = field(default_factory=list)


class ScanProximityPairing:

    def __init__(self, timeout: float = PAIRING_TIMEOUT,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.timeout = timeout
        self.clock = clock
        self.proximity: Stepped | None = None           # the latest one
        self._waiting: tuple[Stepped, float] | None = None   # a scan and when it came
        self.last_step: int | None = None               # of the last scan stepped

    @property
    def waiting(self) -> Stepped | None:
        """The scan waiting for its proximity, if any."""
        return None if self._waiting is None else self._waiting[0]

    def _pair(self, scan: Stepped) -> Pair:
        self.last_step = scan.step
        return Pair(scan, self.proximity)

    def on_proximity(self, proximity: Stepped) -> list[Pair]:
        self.proximity = proximity
        if self._waiting is not None and self._waiting[0].step == proximity.step:
            scan, _ = self._waiting
            self._waiting = None
            return [self._pair(scan)]
        return []

    def on_scan(self, scan: Stepped) -> ScanDecision:
        if self.last_step is not None and scan.step != 0 and scan.step == self.last_step:
            return ScanDecision(repeat=True)
        decision = ScanDecision()
        if self._waiting is not None and self._waiting[0].step == scan.step:
            # The same step sent again (a lock-stepped simulator asking a robot that has not
            # answered): not a newer scan. It goes on waiting for its own proximity, from
            # when it first came; stepping it now with another step's proximity would make a
            # loaded ROS trial differ from the same trial headless.
            return decision
        if self._waiting is not None:
            # A newer scan supersedes one still waiting for its proximity.
            decision.steps.append(self._pair(self._waiting[0]))
            self._waiting = None
        if self.proximity is None or self.proximity.step != scan.step:
            self._waiting = (scan, self.clock())
        else:
            decision.steps.append(self._pair(scan))
        return decision

    def expire(self) -> list[Pair]:
        """The waiting scan, once it has waited longer than `timeout`."""
        if self._waiting is not None and self.clock() - self._waiting[1] > self.timeout:
            scan, _ = self._waiting
            self._waiting = None
            return [self._pair(scan)]
        return []
