"""`experiment check-driver` against the sim with a controller (every check passes) and against
a driver that breaks the contract (each fault named)."""

import json
from pathlib import Path
import subprocess
import sys

import pytest

from helpers.ros_required import import_rclpy
import_rclpy()

from helpers.ros_process import executable, start, stop  # noqa: E402

pytestmark = pytest.mark.ros
HELPERS = Path(__file__).resolve().parents[1] / 'helpers'


def _check(namespace: str, seconds: float = 3.0, wait: float = 60.0) -> tuple[int, dict]:
    out = subprocess.run([executable('experiment_manager', 'experiment'), 'check-driver',
                          '--namespace', namespace, '--duration', str(seconds), '--wait',
                          str(wait), '--json'],
                         capture_output=True, text=True, timeout=120)
    return out.returncode, json.loads(out.stdout)


def test_the_sim_with_a_controller_keeps_the_contract(ros_domain, tmp_path):
    sim = start([executable('sbot_sim', 'sim'), '--ros-args', '-p', 'robot_count:=1',
                 '-p', 'lockstep:=false'], log_path=tmp_path / 'sim.log')
    controller = start([executable('sbot_controller', 'controller'), '--ros-args', '-r',
                        '__ns:=/sbot_0'], log_path=tmp_path / 'controller.log')
    try:
        code, result = _check('/sbot_0')
    finally:
        stop(controller)
        stop(sim)
    assert code == 0 and result['ok'], result
    answers = next(c for c in result['checks'] if c['name'] == 'controller answers')
    assert 'not checked' not in answers['detail']


def test_the_check_waits_for_a_driver_that_starts_after_it(ros_domain, tmp_path):
    """The listening window opens at the driver's first message, not when the check starts: a
    check started before its driver (or before discovery found it) measures the driver."""
    command = [executable('experiment_manager', 'experiment'), 'check-driver', '--namespace',
               '/sbot_0', '--duration', '3', '--wait', '60', '--json']
    check = subprocess.Popen(command, stdout=subprocess.PIPE, text=True)
    sim = start([executable('sbot_sim', 'sim'), '--ros-args', '-p', 'robot_count:=1',
                 '-p', 'lockstep:=false'], log_path=tmp_path / 'sim.log')
    try:
        out, _ = check.communicate(timeout=90)
    finally:
        if check.poll() is None:
            check.kill()
        stop(sim)
    result = json.loads(out)
    assert check.returncode == 0 and result['ok'], result


def test_no_driver_fails_the_rates_once_the_wait_is_over(ros_domain):
    code, result = _check('/sbot_9', 1.0, wait=1.0)
    assert code == 1
    failed = {c['name']: c['detail'] for c in result['checks'] if not c['ok']}
    assert set(failed) == {'camera_scan rate', 'proximity rate'}, failed
    assert '0 messages' in failed['camera_scan rate']


def test_a_driver_that_breaks_the_contract_gets_each_fault_named(ros_domain, tmp_path):
    driver = start([sys.executable, HELPERS / 'bad_driver.py', '/sbot_4'],
                   log_path=tmp_path / 'driver.log')
    try:
        code, result = _check('/sbot_4', 4.0)
    finally:
        stop(driver)
    assert code == 1 and not result['ok']
    failed = {c['name']: c['detail'] for c in result['checks'] if not c['ok']}
    assert set(failed) >= {'camera_scan rate', 'proximity rate', 'camera_scan size',
                           'camera_scan angles', 'camera_scan units', 'proximity sensors',
                           'camera_scan frame', 'camera_scan stamps', 'step pairing'}, failed
    assert 'degrees' in failed['camera_scan angles']
    assert 'centimetres' in failed['camera_scan units']
    assert '8 directions' in failed['proximity sensors']
