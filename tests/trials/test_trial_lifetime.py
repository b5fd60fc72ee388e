"""A trial's processes live no longer than its manager, however the manager ends, and its ROS
domain stays leased for as long as any of them lives."""

import signal
import time

import psutil
import pytest

from sbot_core.bags.series import read_swarm_states

from helpers.trial_process import (
    command_line, domain_leased, domain_of, experiment, kill_all, living, wait_for_stepping,
    wait_gone)

pytestmark = [pytest.mark.ros, pytest.mark.slow]

TRIAL = ('trial', '--robots', '3', '--prey-distance', '1.8', '--seed', '8',
         '--duration', '1000', '--json')


def _assert_finished_bag(bag) -> None:
    assert (bag / 'metadata.yaml').exists(), 'the bag was not closed'
    series = read_swarm_states(bag)
    assert len(series) > 10
    assert list(series.steps) == list(range(len(series))), 'steps missing in the bag'


def test_children_die_with_a_killed_manager_and_keep_the_domain_until_they_are_gone(
        tmp_path):
    bag = tmp_path / 'bag'
    proc = experiment(*TRIAL, '--bag', str(bag))
    children = []
    try:
        wait_for_stepping(tmp_path / 'bag_logs', proc, settle_s=1.0)
        children = psutil.Process(proc.pid).children(recursive=True)
        assert len(children) >= 5, 'expected sim, recorder and 3 controllers'
        domain = domain_of(children)
        recorder = [p for p in children if f'bag:={bag}' in command_line(p)]
        assert len(recorder) == 1
        # Stopped, the recorder cannot act on the signal its manager's death sends it: it
        # outlives the others for as long as this test wants.
        recorder[0].suspend()
        proc.kill()
        proc.communicate(timeout=30)
        others = [p for p in children if p not in recorder]
        left = wait_gone(others, timeout=10.0)
        assert not left, f'left behind: {[command_line(p) for p in left]}'
        assert living(recorder), 'premise: the stopped recorder still runs'
        for _ in range(10):
            assert domain_leased(domain), 'the domain was released while its recorder runs'
            time.sleep(0.2)
        recorder[0].resume()
        assert not wait_gone(recorder, timeout=30.0), 'the recorder outlived its manager'
        # Its last threads may still be on their way out when its main thread is done.
        deadline = time.monotonic() + 5.0
        while domain_leased(domain) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not domain_leased(domain), 'the domain is still leased with nothing in it'
        # The recorder ended on its death signal as on Ctrl-C: the bag is finished.
        _assert_finished_bag(bag)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate(timeout=30)
        for child in living(children):
            try:
                child.resume()
            except psutil.NoSuchProcess:
                pass
        kill_all(children)


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM])
def test_a_second_signal_does_not_abort_the_clean_up(tmp_path, sig):
    bag = tmp_path / 'bag'
    proc = experiment(*TRIAL, '--bag', str(bag))
    children = []
    try:
        wait_for_stepping(tmp_path / 'bag_logs', proc, settle_s=1.0)
        children = psutil.Process(proc.pid).children(recursive=True)
        assert len(children) >= 5, 'expected sim, recorder and 3 controllers'
        domain = domain_of(children)
        proc.send_signal(sig)
        time.sleep(0.3)
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=90)
        assert proc.returncode == 128 + sig, err
        assert 'Traceback' not in err, err
        # Everything was stopped before the manager exited, the bag closed, the domain freed.
        left = living(children)
        assert not left, f'left behind: {[command_line(p) for p in left]}'
        _assert_finished_bag(bag)
        assert not domain_leased(domain)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate(timeout=30)
        kill_all(children)
