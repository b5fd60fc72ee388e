"""The launch files' nodes, with no manager: their Node actions (from the stand-in of launch's
API) run as real processes with the command lines launch_ros gives them. A launched trial's sim
starts by itself once the recorder and the controllers are there, and the bag holds the very
trial the headless run computes, step for step; the sim alone with launched controllers keeps
the driver contract."""

import json
import subprocess

import numpy as np
import pytest
import rclpy
from rclpy.qos import qos_profile_sensor_data, QoSProfile, ReliabilityPolicy

from helpers import launch_standin
from helpers.ros_process import executable, REPO, start, stop, wait_for
from sbot_core.bags.series import read_swarm_states
from sbot_core.experiments.bag_scoring import score_bag
from sbot_core.experiments.headless import run_headless
from sbot_core.experiments.trial_spec import TrialSpec
from std_msgs.msg import UInt64
from swarm_interfaces.msg import CameraScan

pytestmark = [pytest.mark.ros, pytest.mark.slow]

LAUNCH = REPO / 'experiment_manager' / 'launch'
TRIAL = LAUNCH / 'trial.launch.py'
SPEC = TrialSpec(strategy='moving', robots=3, prey_distance=1.8, duration=8.0, seed=5,
                 p_expl_to_chain=0.05)
ARGUMENTS = {'strategy': 'moving', 'robots': '3', 'prey_distance': '1.8', 'duration': '8',
             'seed': '5', 'p_expl_to_chain': '0.05'}


def test_a_launched_trial_records_the_headless_trial(tmp_path, monkeypatch, ros_domain):
    launch_standin.install(monkeypatch)
    bag = tmp_path / 'launched'
    nodes = launch_standin.run(TRIAL, {**ARGUMENTS, 'bag': str(bag)})
    assert [n.executable for n in nodes] == ['recorder', 'controller', 'controller',
                                             'controller', 'sim']
    rclpy.init()
    node = rclpy.create_node('launched_trial_probe')
    recorded = []
    steps = node.create_subscription(
        UInt64, '/recorder/swarm_state_step', lambda m: recorded.append(m.data),
        QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))
    procs = []
    try:
        for i, launched in enumerate(nodes):
            if launched.executable == 'sim':
                # This probe hears the recorder's progress only once matched, and a lock-stepped
                # trial of 80 steps can be over in a second: the sim (free to start whenever
                # its recorder and controllers are there) is started once the probe listens.
                assert wait_for(lambda: steps.get_publisher_count() > 0, timeout=120,
                                spin=lambda t: rclpy.spin_once(node, timeout_sec=t)), \
                    'the recorder never published its progress'
            procs.append(start(launch_standin.command(launched, tmp_path),
                               log_path=tmp_path / f'{i}_{launched.executable}.log'))
        done = wait_for(lambda: recorded and recorded[-1] >= SPEC.steps, timeout=180,
                        spin=lambda t: rclpy.spin_once(node, timeout_sec=t))
        logs = {p.name: p.read_text() for p in tmp_path.glob('*.log')}
        assert done, f'the recorder reached step {recorded[-1:] or None}: {logs}'
    finally:
        # Ctrl-C, as `ros2 launch` passes it on: the recorder closes the bag.
        codes = [stop(p, timeout=30) for p in reversed(procs)]
        node.destroy_node()
        rclpy.shutdown()
    assert codes[-1] == 0, 'the recorder did not close the bag cleanly'
    series = read_swarm_states(bag)
    headless = run_headless(SPEC, record=True)
    steps, poses, colours = headless.record.arrays()
    assert list(series.steps) == list(steps), 'the bag misses or repeats steps'
    np.testing.assert_array_equal(series.positions, poses[:, :, :2])
    np.testing.assert_array_equal(series.colours, colours)
    assert score_bag(bag) == headless.score


def test_launched_controllers_beside_the_launched_sim_keep_the_driver_contract(
        tmp_path, monkeypatch, ros_domain):
    """controller.launch.py beside a driver: here the sim of sim.launch.py, checked by
    experiment check-driver as a real s-bot's driver would be."""
    launch_standin.install(monkeypatch)
    (sim,) = launch_standin.run(LAUNCH / 'sim.launch.py', {'robots': '2', 'lockstep': 'false',
                                                           'duration': '120'})
    controllers = [node for robot in (0, 1) for node in launch_standin.run(
        LAUNCH / 'controller.launch.py', {'robot': str(robot), 'params_dir': str(tmp_path)})]
    assert [c.namespace for c in controllers] == ['/sbot_0', '/sbot_1']
    procs = [start(launch_standin.command(node, tmp_path), log_path=tmp_path / f'{i}.log')
             for i, node in enumerate([sim, *controllers])]
    rclpy.init()
    probe = rclpy.create_node('launched_driver_probe')
    scans = []
    probe.create_subscription(CameraScan, '/sbot_1/camera_scan', scans.append,
                              qos_profile_sensor_data)
    try:
        # The check measures rates over its window: start it once the sim publishes (its
        # start-up takes seconds on a loaded machine, longer than the window).
        started = wait_for(lambda: len(scans) >= 3, timeout=120,
                           spin=lambda t: rclpy.spin_once(probe, timeout_sec=t))
        assert started, 'the launched sim never published /sbot_1/camera_scan'
        out = subprocess.run([executable('experiment_manager', 'experiment'), 'check-driver',
                              '--namespace', '/sbot_1', '--duration', '3', '--wait', '60',
                              '--json'], capture_output=True, text=True, timeout=120)
    finally:
        probe.destroy_node()
        rclpy.shutdown()
        for proc in reversed(procs):
            stop(proc)
    result = json.loads(out.stdout)
    assert out.returncode == 0 and result['ok'], result
