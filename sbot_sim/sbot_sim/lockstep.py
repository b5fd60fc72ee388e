"""The simulator's lock-step rules, without ROS: what a step waits for, when a robot's sensors
are sent again, and which robots are faulted.

A step waits for every robot's WheelSpeeds and LedColour of that step, up to command_timeout,
sending its sensors again to every robot still pending each retry_interval. The first step
after the start waits up to the start-up timeout too: with many processes, links are still
being matched on the controllers' side seconds after the sim sees them.

A robot that misses the timeout is faulted (its wheels stop) and from then on *silent*: it is
not waited for, so that one dead controller does not slow every step down by command_timeout,
until it answers a step again, that one or a later one, late or not. When every robot is silent
nothing is waited for and a step is too short for any answer to be in time, so a late answer
counts as alive; the robot is waited for again from the next step.

The clock is passed in (monotonic seconds): the sim gives time.monotonic, tests a fake one.
Both sides of the protocol: docs/design.md#lock-step.
"""

from collections.abc import Callable
from dataclasses import dataclass, field
import time
from typing import NamedTuple


class Wait(NamedTuple):
    """What to do now while a step gathers its answers."""

    done: bool                  # every awaited robot answered, or the step timed out
    resend: tuple[int, ...]     # robots whose sensors to send again now


@dataclass
class StepOutcome:
    """A gathered step: whose answers came, and who changed between answering and silent."""

    step: int
    timeout: float                                          # [s] the step waited up to this
    faults: list[bool] = field(default_factory=list)        # per robot: no answer in time
    newly_silent: list[int] = field(default_factory=list)   # missed this step, report them
    answering_again: list[int] = field(default_factory=list)


class Lockstep:
    """The answers and silences of a lock-stepped world's robots, across steps."""

    def __init__(self, command_timeout: float, retry_interval: float,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.command_timeout = command_timeout
        self.retry_interval = retry_interval
        self.clock = clock
        self.robots = 0
        self._wheels_step: list[int] = []
        self._led_step: list[int] = []
        #: Silent robot -> the step it missed.
        self._silent: dict[int, int] = {}
        self._first_timeout: float | None = None

    def reset(self, robots: int) -> None:
        """A new world: no answers yet (any to the old world's steps are void), nobody silent.
        Its first step waits no longer than any other unless `start` says so."""
        self.robots = robots
        self._wheels_step = [-1] * robots
        self._led_step = [-1] * robots
        self._silent = {}
        self._first_timeout = None

    def start(self, startup_timeout: float) -> None:
        """Stepping starts: the next step waits up to `startup_timeout` as well."""
        self._first_timeout = startup_timeout

    def on_wheels(self, robot: int, step: int) -> None:
        """Robot `robot` sent (valid) WheelSpeeds for `step`."""
        if robot < self.robots:
            self._wheels_step[robot] = step

    def on_led(self, robot: int, step: int) -> None:
        """Robot `robot` sent a (valid) LedColour for `step`."""
        if robot < self.robots:
            self._led_step[robot] = step

    def answered(self, robot: int, step: int) -> bool:
        return self._wheels_step[robot] == step and self._led_step[robot] == step

    @property
    def silent(self) -> dict[int, int]:
        """Silent robot -> the step it missed (a copy)."""
        return dict(self._silent)

    def gather(self, step: int) -> 'Gathering':
        """Start waiting for the answers to `step` (its sensors have just been sent)."""
        timeout = self.command_timeout
        if self._first_timeout is not None:
            timeout = max(timeout, self._first_timeout)
            self._first_timeout = None
        return Gathering(self, step, timeout)


class Gathering:
    """One step's wait for its answers: poll it until done, then finish it."""

    def __init__(self, lockstep: Lockstep, step: int, timeout: float) -> None:
        self.lockstep = lockstep
        self.step = step
        self.timeout = timeout
        self._start = self._last_send = lockstep.clock()
        self._pending = set(range(lockstep.robots)) - set(lockstep._silent)

    def poll(self) -> Wait:
        ls = self.lockstep
        self._pending = {i for i in self._pending if not ls.answered(i, self.step)}
        if not self._pending:
            return Wait(True, ())
        now = ls.clock()
        if now - self._start > self.timeout:
            return Wait(True, ())
        if now - self._last_send > ls.retry_interval:
            self._last_send = now
            return Wait(False, tuple(sorted(self._pending)))
        return Wait(False, ())

    def finish(self) -> StepOutcome:
        """Fault the robots without an answer; a new silence, or one that ends, is in the
        outcome."""
        ls = self.lockstep
        outcome = StepOutcome(self.step, self.timeout)
        for i in range(ls.robots):
            fault = not ls.answered(i, self.step)
            if fault and i not in ls._silent:
                ls._silent[i] = self.step
                outcome.newly_silent.append(i)
            elif i in ls._silent and (not fault or ls._wheels_step[i] >= ls._silent[i]):
                del ls._silent[i]
                outcome.answering_again.append(i)
            outcome.faults.append(fault)
        return outcome
