"""The driver contract's checks on plain values (driver_check.py), without ROS."""

import math

from experiment_manager.driver_check import Answer, check, Observation, Reading, Scan

STEP = 0.1


def good(n: int = 30, first_step: int = 1) -> Observation:
    obs = Observation(n * STEP)
    for k in range(n):
        t, step = k * STEP, first_step + k
        obs.scans.append(Scan(t, 5.0 + t, 'sbot_0/base_link', step, 0.0, 2 * math.pi / 360,
                              0.5, [math.inf] * 359 + [0.3], [0] * 359 + [5]))
        obs.proximity.append(Reading(t, 5.0 + t, 'sbot_0/base_link', step,
                                     [j * math.pi / 8 for j in range(16)], [0.0] * 16))
        obs.answers.append(Answer(t + 0.01, 5.0 + t, step, 0.075, -0.03))
    return obs


def failed(obs: Observation) -> dict:
    return {c.name: c.detail for c in check(obs) if not c.ok}


def test_a_driver_that_keeps_the_contract_passes_every_check():
    assert failed(good()) == {}
    assert len(check(good())) == 14


def test_each_fault_is_named_with_its_figures():
    obs = good()
    obs.scans[3].angle_increment = -2 * math.pi / 360
    obs.scans[4].ranges[0] = -0.1
    obs.proximity[5].activations[2] = 1.5
    obs.answers[6].left = 0.2
    found = failed(obs)
    assert 'clockwise' in found['camera_scan angles']
    assert 'message 3' in found['camera_scan angles']
    assert 'range -0.1' in found['camera_scan units']
    assert 'activation 1.5' in found['proximity activations']
    assert 'beyond v_max' in found['controller answers']


def test_rates_stamps_and_pairing():
    slow = good()
    for k, (s, p) in enumerate(zip(slow.scans, slow.proximity)):
        s.time = p.time = k * 0.5
    assert {'camera_scan rate', 'proximity rate'} <= set(failed(slow))
    frozen = good()
    for s in frozen.scans:
        s.stamp = 0.0
    assert 'every header.stamp is 0' in failed(frozen)['camera_scan stamps']
    mixed = good()
    for p in mixed.proximity:
        p.step = 0
    assert 'step 0 (free-running)' in failed(mixed)['step pairing']
    free = good()
    for m in free.scans + free.proximity:
        m.step = 0
    assert 'step pairing' not in failed(free)


def test_an_answer_to_a_scan_before_the_check_listened_is_no_fault():
    obs = good(first_step=10)
    obs.answers.insert(0, Answer(0.0, 4.9, 9, 0.0, 0.0))
    assert failed(obs) == {}
