"""`experiment replay BAG`: a live subscriber in another process receives the bag's
messages in order, paced by --rate, on the bag's sim time (/clock recorded or synthesized)."""

import os
from pathlib import Path
import signal
import subprocess
import sys
import time

import pytest

from helpers.ros_required import import_rclpy
rclpy = import_rclpy()
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
import swarm_interfaces.msg as sm  # noqa: E402

from helpers.replay_bag import stamp_of, STEPS, write_bag  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
DELAY_S = 0.5
EXPERIMENT = REPO / 'install' / 'experiment_manager' / 'lib' / 'experiment_manager' / 'experiment'
QOS = QoSProfile(depth=200, reliability=ReliabilityPolicy.RELIABLE)

pytestmark = pytest.mark.ros


class Listener:
    """A node on sim time that logs what arrives: (step, sim time [ns], wall time [s]).
    Without `leds`, /sbot_0/led is subscribed to only by `watch_leds`."""

    def __init__(self, leds: bool = True) -> None:
        self.context = rclpy.Context()
        rclpy.init(context=self.context,   # ROS_DOMAIN_ID: the test's own (ros_domain)
                   signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
        self.node = rclpy.create_node('replay_listener', context=self.context,
                                      parameter_overrides=[
                                          Parameter('use_sim_time', Parameter.Type.BOOL, True)])
        self.states, self.leds, self.clocks = [], [], []
        now = lambda: self.node.get_clock().now().nanoseconds  # noqa: E731
        self.node.create_subscription(
            sm.SwarmState, '/sim/swarm_state',
            lambda m: self.states.append((m.step, now(), time.monotonic())), QOS)
        self.node.create_subscription(Clock, '/clock', lambda m: self.clocks.append(
            m.clock.sec * 1_000_000_000 + m.clock.nanosec), QOS)
        if leds:
            self.watch_leds()
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def watch_leds(self) -> None:
        self.node.create_subscription(sm.LedColour, '/sbot_0/led',
                                      lambda m: self.leds.append(m.step), QOS)

    def spin_until(self, done, timeout: float) -> None:
        deadline = time.monotonic() + timeout
        while not done() and time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.01)
        for _ in range(20):   # whatever is still queued
            self.executor.spin_once(timeout_sec=0.01)

    def sim_now(self) -> int:
        return self.node.get_clock().now().nanoseconds

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


@pytest.fixture
def listener(ros_domain):
    node = Listener()
    yield node
    node.close()


@pytest.fixture
def late_listener(ros_domain):
    """A listener whose /sbot_0/led subscription the test makes when it wants: a replay that
    waits for subscribers cannot start before."""
    node = Listener(leds=False)
    yield node
    node.close()


@pytest.fixture
def replay():
    """Start `experiment replay` processes; any still running at the end is killed."""
    started = []

    def start(bag: Path, *options, domain: int) -> subprocess.Popen:
        proc = _replay(bag, *options, domain=domain)
        started.append(proc)
        return proc

    yield start
    for proc in started:
        if proc.poll() is None:
            proc.kill()
            proc.wait(5)


def _replay(bag: Path, *options, domain: int) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, str(EXPERIMENT), 'replay', str(bag), '--domain-id', str(domain),
         '--wait-for-subscribers', '--delay', str(DELAY_S), *options],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env={**os.environ, 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'})


def test_replay_delivers_every_message_in_order_on_synthesized_sim_time(
        tmp_path, late_listener, replay, ros_domain):
    listener = late_listener
    bag = write_bag(tmp_path / 'no_clock')
    proc = replay(bag, '--rate', '4', domain=ros_domain)
    # The replay is up and waits for a subscriber on every topic: its start is after `gate`.
    listener.spin_until(lambda: listener.node.count_publishers('/sbot_0/led') > 0, 30)
    gate = time.monotonic()
    listener.watch_leds()
    listener.spin_until(lambda: proc.poll() is not None and len(listener.states) == STEPS, 40)
    out, err = proc.communicate(timeout=10)
    assert proc.returncode == 0, err
    assert f'published {2 * STEPS} messages' in err and '/clock from the timestamps' in err

    assert [s for s, _, _ in listener.states] == list(range(STEPS))
    assert listener.leds == list(range(STEPS))
    # /clock: one per distinct timestamp, in order, before the messages stamped with it
    assert listener.clocks == [stamp_of(k) for k in range(STEPS)]
    # The listener's sim time follows the bag's timestamps, forward only. Which /clock it has
    # handled when a state arrives on its own topic depends on how busy the machine is.
    seen = [sim_ns for _, sim_ns, _ in listener.states]
    assert seen == sorted(seen)
    assert set(seen) <= {0} | {stamp_of(k) for k in range(STEPS)}, seen
    assert listener.sim_now() == stamp_of(STEPS - 1)
    # Paced by the bag's timestamps / rate: no message is sent before its time (the delay after
    # the last subscriber came, then its timestamp's offset / rate), whatever the load. How
    # closely the replay keeps to its rate is a benchmark's figure (bench/bench_pacing.py).
    for step, _, received in listener.states:
        due = DELAY_S + (stamp_of(step) - stamp_of(0)) / 1e9 / 4
        assert received - gate >= due, (step, received - gate, due)


def test_replay_uses_the_recorded_clock_and_topic_selection(
        tmp_path, listener, replay, ros_domain):
    bag = write_bag(tmp_path / 'with_clock', clock_every=3)
    proc = replay(bag, '--rate', '6', '--topics', '/sim/swarm_state', domain=ros_domain)
    listener.spin_until(lambda: proc.poll() is not None and len(listener.states) == STEPS, 40)
    _, err = proc.communicate(timeout=10)
    assert proc.returncode == 0, err
    assert [s for s, _, _ in listener.states] == list(range(STEPS))
    assert listener.leds == []                                   # not selected
    assert listener.clocks == [stamp_of(k) for k in range(0, STEPS, 3)]   # recorded, not made
    assert listener.sim_now() == stamp_of(27)


def test_replay_stops_cleanly_on_ctrl_c(tmp_path, listener, replay, ros_domain):
    bag = write_bag(tmp_path / 'slow')
    proc = replay(bag, '--rate', '0.5', domain=ros_domain)     # 6 s of replay
    listener.spin_until(lambda: len(listener.states) >= 3, 30)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=10)
    assert proc.returncode == 130, err
    assert 'stopped after' in err and 'Traceback' not in err
    assert 3 <= len(listener.states) < STEPS
