"""The simulator's lock-step rules on a fake clock counted in milliseconds: what a step waits
for, when sensors go out again, which robots are faulted and which fall silent."""

from sbot_sim.lockstep import Lockstep, StepOutcome

TICK_MS = 50          # the sim spins 50 ms between polls


class FakeClock:
    def __init__(self) -> None:
        self.ms = 0

    def __call__(self) -> float:
        return self.ms / 1000.0


def lockstep(robots: int, clock: FakeClock, timeout_ms: int = 500,
             retry_ms: int = 200) -> Lockstep:
    rules = Lockstep(timeout_ms / 1000.0, retry_ms / 1000.0, clock)
    rules.reset(robots)
    return rules


def answer(rules: Lockstep, robot: int, step: int) -> None:
    rules.on_led(robot, step)
    rules.on_wheels(robot, step)


class Step:
    """Drive one step's gathering as the sim does: poll, spin a tick, deliver what is due.
    `answers`: ms after the step's start -> [(robot, step answered)]."""

    def __init__(self, rules: Lockstep, clock: FakeClock, step: int, answers=None) -> None:
        self.resent: list[tuple[int, tuple[int, ...]]] = []     # (ms, robots)
        start = clock.ms
        due = sorted((answers or {}).items())
        gathering = rules.gather(step)
        while True:
            while due and due[0][0] <= clock.ms - start:
                for robot, answered in due.pop(0)[1]:
                    answer(rules, robot, answered)
            wait = gathering.poll()
            if wait.done:
                break
            if wait.resend:
                self.resent.append((clock.ms - start, wait.resend))
            clock.ms += TICK_MS
        self.waited_ms = clock.ms - start
        self.outcome: StepOutcome = gathering.finish()


def test_a_step_everyone_answers_waits_for_nothing_more():
    clock = FakeClock()
    rules = lockstep(3, clock)
    for i in range(3):
        answer(rules, i, 0)
    s = Step(rules, clock, 0)
    assert s.waited_ms == 0 and s.resent == []
    assert s.outcome == StepOutcome(0, 0.5, [False] * 3, [], [])


def test_the_step_waits_for_the_last_answer_and_resends_only_to_who_is_pending():
    clock = FakeClock()
    rules = lockstep(3, clock)
    s = Step(rules, clock, 4, {0: [(0, 4), (2, 4)], 450: [(1, 4)]})
    assert s.waited_ms == 450
    # Every retry interval, strictly after it: at 250 ms and 450 ms would be the next.
    assert s.resent == [(250, (1,))]
    assert s.outcome.faults == [False] * 3


def test_both_commands_make_an_answer_and_only_of_this_step():
    clock = FakeClock()
    rules = lockstep(2, clock)
    rules.on_wheels(0, 1)            # no LED
    rules.on_led(1, 1)
    rules.on_wheels(1, 0)            # the wheels of the step before
    s = Step(rules, clock, 1)
    assert s.outcome.faults == [True, True]


def test_the_timeout_is_exceeded_not_reached():
    clock = FakeClock()
    rules = lockstep(1, clock, timeout_ms=500)
    gathering = rules.gather(0)
    clock.ms = 500
    assert not gathering.poll().done
    clock.ms = 501
    assert gathering.poll().done
    assert gathering.finish().faults == [True]


def test_a_robot_that_misses_the_timeout_is_faulted_and_then_not_waited_for():
    clock = FakeClock()
    rules = lockstep(3, clock, timeout_ms=500, retry_ms=200)
    s = Step(rules, clock, 7, {0: [(0, 7), (1, 7)]})
    assert s.waited_ms == 550                 # the first poll past 500 ms
    assert s.outcome.faults == [False, False, True]
    assert s.outcome.newly_silent == [2]      # reported once
    assert [robots for _, robots in s.resent] == [(2,), (2,)]
    assert rules.silent == {2: 7}
    # Step 8: the others answer at once; robot 2 is not waited for, stays faulted, is not
    # reported again.
    s = Step(rules, clock, 8, {0: [(0, 8), (1, 8)]})
    assert s.waited_ms == 0 and s.resent == []
    assert s.outcome.faults == [False, False, True]
    assert s.outcome.newly_silent == [] and s.outcome.answering_again == []


def _robot_1_silent_at(step: int) -> tuple[FakeClock, object]:
    """Two robots; robot 1 does not answer `step` and is silent from then on."""
    clock = FakeClock()
    rules = lockstep(2, clock)
    Step(rules, clock, step, {0: [(0, step)]})
    assert rules.silent == {1: step}
    return clock, rules


def test_a_silent_robot_that_answers_in_time_is_back_at_once():
    clock, rules = _robot_1_silent_at(3)
    s = Step(rules, clock, 4, {0: [(0, 4), (1, 4)]})
    assert s.outcome.faults == [False, False]
    assert s.outcome.answering_again == [1]
    assert rules.silent == {}


def test_a_late_answer_counts_as_alive_and_the_robot_is_waited_for_again():
    clock, rules = _robot_1_silent_at(5)
    # Step 6: robot 1 answers step 5, the one it missed, too late for step 6.
    s = Step(rules, clock, 6, {0: [(0, 6), (1, 5)]})
    assert s.outcome.faults == [False, True]
    assert s.outcome.answering_again == [1]
    # Step 7 waits for it again: its answer at 300 ms is in time.
    s = Step(rules, clock, 7, {0: [(0, 7)], 300: [(1, 7)]})
    assert s.waited_ms == 300 and s.outcome.faults == [False, False]


def test_an_answer_older_than_the_missed_step_does_not_end_a_silence():
    clock, rules = _robot_1_silent_at(5)
    s = Step(rules, clock, 6, {0: [(0, 6), (1, 4)]})
    assert s.outcome.answering_again == [] and rules.silent == {1: 5}


def test_when_every_robot_is_silent_nothing_is_waited_for_and_late_answers_revive():
    clock = FakeClock()
    rules = lockstep(2, clock, timeout_ms=500)
    Step(rules, clock, 0)
    assert rules.silent == {0: 0, 1: 0}
    # Both answer step 0 while step 1 is being sent: no wait, late, yet alive again.
    answer(rules, 0, 0)
    answer(rules, 1, 0)
    s = Step(rules, clock, 1)
    assert s.waited_ms == 0
    assert s.outcome.faults == [True, True] and s.outcome.answering_again == [0, 1]
    s = Step(rules, clock, 2, {100: [(0, 2), (1, 2)]})
    assert s.waited_ms == 100 and s.outcome.faults == [False, False]


def test_the_first_step_after_the_start_waits_up_to_the_start_up_timeout():
    clock = FakeClock()
    rules = lockstep(2, clock, timeout_ms=500)
    rules.start(8.0)
    s = Step(rules, clock, 0, {3000: [(0, 0), (1, 0)]})
    assert s.waited_ms == 3000 and s.outcome.timeout == 8.0
    assert s.outcome.faults == [False, False]
    # Later steps: command_timeout again.
    s = Step(rules, clock, 1, {0: [(0, 1)]})
    assert s.outcome.timeout == 0.5 and s.waited_ms == 550
    assert s.outcome.faults == [False, True]


def test_the_start_up_timeout_never_shortens_the_command_timeout():
    clock = FakeClock()
    rules = lockstep(1, clock, timeout_ms=500)
    rules.start(0.0)
    assert rules.gather(0).timeout == 0.5


def test_a_reset_forgets_answers_and_silences():
    clock = FakeClock()
    rules = lockstep(2, clock)
    rules.start(8.0)
    answer(rules, 0, 0)
    Step(rules, clock, 0)            # robot 1 silent
    assert rules.silent == {1: 0}
    rules.reset(3)
    assert rules.silent == {}
    # The old world's answer to step 0 is no answer to the new world's step 0, which waits
    # command_timeout only (start was for the first world).
    s = Step(rules, clock, 0, {100: [(1, 0), (2, 0)]})
    assert s.outcome.timeout == 0.5
    assert s.outcome.faults == [True, False, False]


def test_answers_of_robots_beyond_the_world_are_ignored():
    clock = FakeClock()
    rules = lockstep(1, clock)
    answer(rules, 5, 0)
    answer(rules, 0, 0)
    assert Step(rules, clock, 0).outcome.faults == [False]
