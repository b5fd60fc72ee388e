"""A trial as trial.launch.py starts it, with no manager: its Node actions (from the stand-in
of launch's API) run as real processes with the command lines launch_ros gives them. The sim
starts by itself once the recorder and the controllers are there, and the bag holds the very
trial the headless run computes, step for step."""

import numpy as np
import pytest
import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
import yaml

from experiment_manager.graph.processes import executable
from helpers import launch_standin
from helpers.ros_process import REPO, start, stop, wait_for
from sbot_core.bags.series import read_swarm_states
from sbot_core.experiments.bag_scoring import score_bag
from sbot_core.experiments.headless import run_headless
from sbot_core.experiments.trial_spec import TrialSpec
from std_msgs.msg import UInt64

pytestmark = [pytest.mark.ros, pytest.mark.slow]

TRIAL = REPO / 'experiment_manager' / 'launch' / 'trial.launch.py'
SPEC = TrialSpec(strategy='moving', robots=3, prey_distance=1.8, duration=8.0, seed=5,
                 p_expl_to_chain=0.05)
ARGUMENTS = {'strategy': 'moving', 'robots': '3', 'prey_distance': '1.8', 'duration': '8',
             'seed': '5', 'p_expl_to_chain': '0.05'}


def launch_ros_command(node, params_dir) -> list[str]:
    """What launch_ros.actions.Node execs: the executable, its arguments, then --ros-args with
    the namespace and one --params-file per entry (a dict written as a `/**` file)."""
    cmd = [str(executable(node.package, node.executable)), *node.arguments, '--ros-args']
    if node.namespace:
        cmd += ['-r', f'__ns:={node.namespace}']
    for i, entry in enumerate(node.parameters):
        if isinstance(entry, dict):
            path = params_dir / f'launch_params_{id(node)}_{i}.yaml'
            path.write_text(yaml.safe_dump({'/**': {'ros__parameters': entry}}))
            entry = path
        cmd += ['--params-file', str(entry)]
    return cmd


def test_a_launched_trial_records_the_headless_trial(tmp_path, monkeypatch, ros_domain):
    launch_standin.install(monkeypatch)
    bag = tmp_path / 'launched'
    nodes = launch_standin.run(TRIAL, {**ARGUMENTS, 'bag': str(bag)})
    assert [n.executable for n in nodes] == ['recorder', 'controller', 'controller',
                                             'controller', 'sim']
    rclpy.init()
    node = rclpy.create_node('launched_trial_probe')
    recorded = []
    node.create_subscription(UInt64, '/recorder/swarm_state_step',
                             lambda m: recorded.append(m.data),
                             QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))
    procs = []
    try:
        for i, launched in enumerate(nodes):
            procs.append(start(launch_ros_command(launched, tmp_path),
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
