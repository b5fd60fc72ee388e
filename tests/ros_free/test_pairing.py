"""The controller's scan/proximity pairing on a fake clock counted in milliseconds: each scan
is stepped once, with the proximity of its own step when it comes in time."""

from dataclasses import dataclass

from sbot_controller.pairing import Pair, PAIRING_TIMEOUT, ScanProximityPairing


class FakeClock:
    def __init__(self) -> None:
        self.ms = 0

    def __call__(self) -> float:
        return self.ms / 1000.0


@dataclass(frozen=True)
class Scan:
    step: int


@dataclass(frozen=True)
class Prox:
    step: int


def pairing(clock: FakeClock) -> ScanProximityPairing:
    return ScanProximityPairing(clock=clock)


def test_proximity_first_then_its_scan_is_stepped_at_once():
    p = pairing(FakeClock())
    assert p.on_proximity(Prox(1)) == []
    decision = p.on_scan(Scan(1))
    assert not decision.repeat
    assert decision.steps == [Pair(Scan(1), Prox(1))]
    assert p.waiting is None and p.last_step == 1


def test_a_scan_first_waits_for_its_proximity():
    p = pairing(FakeClock())
    p.on_proximity(Prox(1))
    p.on_scan(Scan(1))
    decision = p.on_scan(Scan(2))           # the proximity of step 2 is still on its way
    assert decision.steps == [] and p.waiting == Scan(2)
    assert p.on_proximity(Prox(2)) == [Pair(Scan(2), Prox(2))]
    assert p.waiting is None


def test_a_proximity_of_another_step_releases_nothing():
    p = pairing(FakeClock())
    p.on_scan(Scan(3))
    assert p.on_proximity(Prox(2)) == []
    assert p.waiting == Scan(3)


def test_a_newer_scan_steps_the_waiting_one_with_the_latest_proximity_first():
    p = pairing(FakeClock())
    p.on_proximity(Prox(4))
    p.on_scan(Scan(5))                      # waits for Prox(5), which is lost
    decision = p.on_scan(Scan(6))
    assert decision.steps == [Pair(Scan(5), Prox(4))]
    assert p.waiting == Scan(6)
    # ... and when the newer one's proximity is there, both in order.
    p = pairing(FakeClock())
    p.on_scan(Scan(5))
    p.on_proximity(Prox(6))
    assert p.on_scan(Scan(6)).steps == [Pair(Scan(5), Prox(6)), Pair(Scan(6), Prox(6))]


def test_the_waiting_scan_sent_again_goes_on_waiting_for_its_own_proximity():
    """A loaded lock-stepped simulator sends a step's sensors again before the first proximity
    has come: the scan is the same step, not a newer one, and it is stepped once, with the
    proximity of its own step (stepping it with step 4's would break bit-equality with the
    headless trial)."""
    clock = FakeClock()
    p = pairing(clock)
    p.on_proximity(Prox(4))
    p.on_scan(Scan(4))
    assert p.on_scan(Scan(5)).steps == []          # Prox(5) still on its way
    clock.ms += 500
    again = p.on_scan(Scan(5))                      # the simulator asks again
    assert again.steps == [] and not again.repeat and p.waiting == Scan(5)
    assert p.on_proximity(Prox(5)) == [Pair(Scan(5), Prox(5))]
    assert p.on_proximity(Prox(5)) == []            # the resent proximity: nothing more
    assert p.on_scan(Scan(5)).repeat                # and a late copy of the scan is a repeat
    # It still expires from its first arrival, not from the copy's.
    p.on_scan(Scan(6))
    clock.ms += int(PAIRING_TIMEOUT * 1000) - 100
    p.on_scan(Scan(6))
    clock.ms += 200
    assert p.expire() == [Pair(Scan(6), Prox(5))]


def test_a_waiting_scan_is_stepped_after_the_timeout_not_before():
    clock = FakeClock()
    p = pairing(clock)
    p.on_proximity(Prox(0))
    clock.ms = 1_000
    p.on_scan(Scan(1))
    timeout_ms = round(PAIRING_TIMEOUT * 1000)
    clock.ms = 1_000 + timeout_ms
    assert p.expire() == []                 # exceeded, not reached
    clock.ms += 1
    assert p.expire() == [Pair(Scan(1), Prox(0))]
    assert p.expire() == [] and p.waiting is None
    # Its proximity, late, steps nothing more.
    assert p.on_proximity(Prox(1)) == []


def test_a_scan_without_any_proximity_yet_is_stepped_with_none_on_expiry():
    clock = FakeClock()
    p = pairing(clock)
    p.on_scan(Scan(1))
    clock.ms = 2_001
    assert p.expire() == [Pair(Scan(1), None)]


def test_the_step_answered_last_asked_again_is_a_repeat_not_a_second_step():
    p = pairing(FakeClock())
    p.on_proximity(Prox(7))
    p.on_scan(Scan(7))
    decision = p.on_scan(Scan(7))
    assert decision.repeat and decision.steps == []
    assert p.last_step == 7
    # The next step is stepped normally.
    p.on_proximity(Prox(8))
    assert p.on_scan(Scan(8)).steps == [Pair(Scan(8), Prox(8))]


def test_step_0_again_is_a_new_world_and_is_stepped():
    p = pairing(FakeClock())
    p.on_proximity(Prox(0))
    p.on_scan(Scan(0))
    decision = p.on_scan(Scan(0))
    assert not decision.repeat
    assert decision.steps == [Pair(Scan(0), Prox(0))]


def test_a_repeat_is_the_last_step_stepped_even_when_stepped_late():
    clock = FakeClock()
    p = pairing(clock)
    p.on_scan(Scan(3))
    clock.ms = 2_500
    p.expire()                              # step 3 stepped without its proximity
    assert p.on_scan(Scan(3)).repeat
    # A scan of an older step than the last one is stepped (only the last is a repeat).
    p.on_proximity(Prox(2))
    assert p.on_scan(Scan(2)).steps == [Pair(Scan(2), Prox(2))]


def test_nothing_waits_before_the_first_scan():
    p = pairing(FakeClock())
    assert p.expire() == [] and p.on_proximity(Prox(1)) == []
    assert p.last_step is None and p.proximity == Prox(1)
