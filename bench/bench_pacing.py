"""Wall-clock pacing: the free-running sim against its real_time_factor, `experiment replay`
against its --rate.

Why a benchmark: how closely a process keeps to the wall clock depends on how loaded the
machine is, so the functional tests only check what load cannot break (neither runs ahead of
its schedule); the figures, and the tolerances those tests used to apply, are here.

    python bench/bench_pacing.py                  # both
    python bench/bench_pacing.py --seconds 10     # a longer free-running window
"""

import argparse
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / 'src'))

from experiment_manager.graph.processes import executable  # noqa: E402
from experiment_manager.ros_domain import lease_domain, local_ros_env  # noqa: E402

T_CONTROL = 0.1                 # [s] per step
SIM_RTF = 5.0
SIM_TOLERANCE = (0.5, 1.3)      # measured / expected steps per second
REPLAY_BAG = REPO / 'bags' / 'examples' / 'goal_search_failure'   # 40 s
REPLAY_RATE = 10.0
REPLAY_TOLERANCE = (0.69, 2.2)  # measured / expected span


class StateListener:
    """(step, header stamp [ns], wall time [s]) of every /sim/swarm_state received."""

    def __init__(self, domain_id: int) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from rosgraph_msgs.msg import Clock
        from swarm_interfaces.msg import SwarmState
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain_id,
                   signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
        self.node = rclpy.create_node('pacing_listener', context=self.context)
        self.received = []
        self.node.create_subscription(
            SwarmState, '/sim/swarm_state', lambda m: self.received.append(
                (m.step, m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec,
                 time.monotonic())),
            QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))
        # A replay waits for a subscriber on every topic it publishes, /clock included.
        self.node.create_subscription(Clock, '/clock', lambda m: None, 10)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def spin_until(self, done, timeout: float) -> bool:
        deadline = time.monotonic() + timeout
        while not done() and time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.01)
        return done()

    def close(self) -> None:
        import rclpy
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


def _start(cmd: list, env: dict) -> subprocess.Popen:
    return subprocess.Popen([str(c) for c in cmd], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)


def _stop(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGINT)
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(5)


def _verdict(ratio: float, tolerance: tuple[float, float]) -> bool:
    return tolerance[0] <= ratio <= tolerance[1]


def sim_pacing(domain_id: int, env: dict, seconds: float) -> bool:
    listener = StateListener(domain_id)
    sim = _start([executable('sbot_sim', 'sim'), '--ros-args', '-p', 'robot_count:=2',
                  '-p', 'lockstep:=false', '-p', f'real_time_factor:={SIM_RTF}',
                  '-p', 'markers_every:=0'], env)
    try:
        if not listener.spin_until(lambda: len(listener.received) >= 10, 60):
            print('sim: no /sim/swarm_state')
            return False
        mark = len(listener.received)
        listener.spin_until(lambda: False, seconds)
        window = listener.received[mark:]
    finally:
        _stop(sim)
        listener.close()
    (first, _, t0), (last, _, t1) = window[0], window[-1]
    rate, expected = (last - first) / (t1 - t0), SIM_RTF / T_CONTROL
    ok = _verdict(rate / expected, SIM_TOLERANCE)
    print(f'free-running sim, real_time_factor {SIM_RTF:g}: {rate:.1f} steps/s over '
          f'{t1 - t0:.1f} s, expected {expected:.0f} ({rate / expected:.2f}x; '
          f'{"PASS" if ok else "FAIL"} {SIM_TOLERANCE[0]}-{SIM_TOLERANCE[1]}x)')
    return ok


def replay_pacing(domain_id: int, env: dict) -> bool:
    listener = StateListener(domain_id)
    replay = _start([executable('experiment_manager', 'experiment'), 'replay', REPLAY_BAG,
                     '--topics', '/sim/swarm_state', '--rate', REPLAY_RATE,
                     '--domain-id', domain_id, '--wait-for-subscribers', '--delay', '0.5'], env)
    try:
        finished = listener.spin_until(lambda: replay.poll() is not None, 120)
        listener.spin_until(lambda: False, 0.5)
    finally:
        _stop(replay)
        listener.close()
    if not finished or len(listener.received) < 2:
        print(f'replay: {len(listener.received)} messages received')
        return False
    (_, s0, t0), (_, s1, t1) = listener.received[0], listener.received[-1]
    span, expected = t1 - t0, (s1 - s0) / 1e9 / REPLAY_RATE
    ok = _verdict(span / expected, REPLAY_TOLERANCE)
    print(f'replay at {REPLAY_RATE:g}x: {len(listener.received)} states in {span:.2f} s, '
          f'expected {expected:.2f} s ({span / expected:.2f}x; '
          f'{"PASS" if ok else "FAIL"} {REPLAY_TOLERANCE[0]}-{REPLAY_TOLERANCE[1]}x)')
    return ok


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--seconds', type=float, default=4.0,
                        help='free-running window measured [s]')
    args = parser.parse_args()
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    with lease_domain() as lease:
        env = local_ros_env(lease.domain_id)
        ok = sim_pacing(lease.domain_id, env, args.seconds)
        ok &= replay_pacing(lease.domain_id, env)
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main())
