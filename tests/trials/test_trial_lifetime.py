"""A trial's processes live no longer than its manager, however the manager ends, and its ROS
domain stays leased for as long as any of them lives."""

import contextlib
from pathlib import Path
import signal
import subprocess
import time
from typing import Iterator

import psutil
import pytest

from sbot_core.bags.recovery import scan_mcap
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


def _flushed_states(bag: Path, timeout: float = 60.0) -> int:
    """The SwarmState messages in the whole records of the bag's MCAP file, once there are
    more than ten of them or the timeout is over."""
    deadline = time.monotonic() + timeout
    found = 0
    while time.monotonic() < deadline:
        for mcap in bag.glob('*.mcap'):
            scan = scan_mcap(mcap)
            state = {cid for cid, (_, topic, _, _) in scan.channels.items()
                     if topic == '/sim/swarm_state'}
            found = sum(1 for cid, _, _ in scan.messages if cid in state)
        if found > 10:
            break
        time.sleep(0.5)
    return found


@contextlib.contextmanager
def stepping_trial(tmp_path, minimum_children: int = 5
                   ) -> Iterator[tuple[subprocess.Popen, list, Path]]:
    """A 3-robot trial once it steps: the manager, its children (sim, recorder, controllers)
    and the bag; whatever the test does to them, nothing of it outlives the test."""
    bag = tmp_path / 'bag'
    proc = experiment(*TRIAL, '--bag', str(bag))
    children: list = []
    try:
        wait_for_stepping(tmp_path / 'bag_logs', proc, settle_s=1.0)
        children = psutil.Process(proc.pid).children(recursive=True)
        assert len(children) >= minimum_children, 'expected sim, recorder and 3 controllers'
        yield proc, children, bag
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate(timeout=30)
        for child in living(children):
            with contextlib.suppress(psutil.NoSuchProcess):
                child.resume()
        kill_all(children)


def test_children_die_with_a_killed_manager_and_keep_the_domain_until_they_are_gone(
        tmp_path):
    with stepping_trial(tmp_path) as (proc, children, bag):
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


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM])
def test_a_second_signal_does_not_abort_the_clean_up(tmp_path, sig):
    with stepping_trial(tmp_path) as (proc, children, bag):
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


@pytest.mark.parametrize('victim', ['sim', 'recorder'])
def test_a_killed_sim_or_recorder_fails_the_trial_and_leaves_a_readable_bag(tmp_path, victim):
    with stepping_trial(tmp_path) as (proc, children, bag):
        domain = domain_of(children)
        mark = 'sbot_sim' if victim == 'sim' else f'bag:={bag}'
        (target,) = [p for p in children if mark in command_line(p)]
        # What the recorder had flushed is what the manager rebuilds: kill it once a chunk
        # of states is on disk (seconds of stepping on a loaded machine).
        assert _flushed_states(bag) > 10, 'the recorder never flushed a chunk of states'
        target.kill()
        _, err = proc.communicate(timeout=90)
        # A failed trial (exit 1) with one line that names the process, not a traceback.
        assert proc.returncode == 1, err
        assert f'the {victim} process exited with -9' in err, err
        assert 'Traceback' not in err, err
        left = wait_gone(children, timeout=10.0)
        assert not left, f'left behind: {[command_line(p) for p in left]}'
        assert not domain_leased(domain)
        # The sim killed: the recorder closed the bag. The recorder killed: the manager
        # rebuilt the bag from what it had flushed. Either way it reads without gaps.
        _assert_finished_bag(bag)
