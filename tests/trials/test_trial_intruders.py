"""A trial says when a node other than a robot's controller commanded a robot: `experiment
trial` lists the intruders in its result and exits 3 unless --allow-intruders, and the bag
keeps the sim's reports. The intruder is a real foreign process in the trial's domain."""

import json
from pathlib import Path
import subprocess
import sys

import psutil
import pytest

from sbot_core.bags.reader import iter_messages

from helpers.trial_process import (
    command_line, experiment, kill_all, wait_for_stepping)

pytestmark = [pytest.mark.ros, pytest.mark.slow]

INJECTOR = Path(__file__).resolve().parents[1] / 'helpers' / 'injector.py'
# Free-running at real time: about 25 s of wall time, enough for the foreign node to start (a
# few seconds on a loaded machine: 12 s were not always enough), be discovered and be seen by
# the sim's watch (every 0.5 s).
TRIAL = ('trial', '--robots', '2', '--seed', '3', '--duration', '25', '--free-running',
         '--real-time-factor', '1.0', '--json')


def _trial_with_an_intruder(tmp_path, *options) -> tuple[int, dict, str]:
    """Run a trial, inject commands for robot 0 from a foreign node from the time it steps
    until it ends; the exit code, the JSON result and stderr. The injector keeps at it as a
    hostile process would: one that lives less than discovery takes (seconds on a loaded
    host) can go unseen by the graph, and no watch of the graph can name it."""
    bag = tmp_path / 'bag'
    proc = experiment(*TRIAL, '--bag', str(bag), *options)
    children = []
    injector, injector_err = None, ''
    try:
        wait_for_stepping(tmp_path / 'bag_logs', proc, settle_s=0.0)
        children = psutil.Process(proc.pid).children(recursive=True)
        (sim,) = [p for p in children if 'sbot_sim' in command_line(p)]
        # Everything a same-host process needs to join: the sim's own environment.
        injector = subprocess.Popen([sys.executable, str(INJECTOR), '120'], env=sim.environ(),
                                    stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        out, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate(timeout=30)
        if injector is not None:
            injector.terminate()
            _, injector_err = injector.communicate(timeout=30)
        kill_all(children)
    assert injector is not None
    assert injector.returncode == 0, injector_err    # it ran, and stopped cleanly
    return proc.returncode, json.loads(out.strip().splitlines()[-1]), err


def _assert_names_the_injector(result: dict, bag) -> None:
    assert result['intruders'], result
    first = result['intruders'][0]
    assert (first['node'], first['namespace'], first['topic']) == \
        ('injector', '/', '/sbot_0/wheel_speeds'), first
    recorded = [json.loads(m.data) for _, _, m in iter_messages(bag, ['/sim/intruders'])]
    assert [r['node'] for r in recorded] == ['injector'], recorded


def test_a_trial_with_an_intruder_names_it_and_exits_3(tmp_path):
    code, result, err = _trial_with_an_intruder(tmp_path)
    assert code == 3, err
    _assert_names_the_injector(result, tmp_path / 'bag')
    assert 'intruder: /injector on /sbot_0/wheel_speeds' in err
    assert '--allow-intruders' in err


def test_allow_intruders_exits_0_and_still_names_them(tmp_path):
    code, result, err = _trial_with_an_intruder(tmp_path, '--allow-intruders')
    assert code == 0, err
    _assert_names_the_injector(result, tmp_path / 'bag')
