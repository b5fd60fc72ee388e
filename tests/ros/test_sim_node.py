"""The `sim` node in its own process (docs/design.md#contract, docs/design.md#lock-step).

The test plays the controllers: it answers each robot's camera_scan with WheelSpeeds and
LedColour of that step, and watches /clock, /sim/swarm_state, /sim/markers and /sim/faults.
"""

import math
import time

import numpy as np
import pytest

from helpers.ros_required import import_rclpy
rclpy = import_rclpy()
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from sbot_core.world.placement import initial_placement  # noqa: E402
from sbot_core.world.params import WorldParams  # noqa: E402
from std_msgs.msg import String  # noqa: E402
from swarm_interfaces.msg import (  # noqa: E402
    CameraScan, LedColour, Proximity, SwarmState, WheelSpeeds)
from swarm_interfaces.srv import ResetWorld  # noqa: E402
from visualization_msgs.msg import MarkerArray  # noqa: E402

from helpers.ros_process import executable, start, stop_cleanly, wait_for  # noqa: E402

pytestmark = pytest.mark.ros

RELIABLE = QoSProfile(depth=200, reliability=ReliabilityPolicy.RELIABLE)
V_MAX = 0.075
T_CONTROL = 0.1
STEP_NS = 100_000_000


def stamp_ns(stamp) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


class SimProbe:
    """Watches the sim's topics and, once `answer` is set, answers every robot's scans:
    answer(i, step) -> (left, right, colour) or None for silence."""

    def __init__(self, ctx, robots: int):
        self.node = rclpy.create_node('sim_probe', context=ctx)
        self.executor = SingleThreadedExecutor(context=ctx)
        self.executor.add_node(self.node)
        n = self.node
        self.states, self.clocks, self.markers, self.faults = [], [], [], []
        self.received = []      # the monotonic time each state arrived at
        n.create_subscription(SwarmState, '/sim/swarm_state', self._on_state, RELIABLE)
        n.create_subscription(Clock, '/clock', lambda m: self.clocks.append(stamp_ns(m.clock)),
                              RELIABLE)
        n.create_subscription(MarkerArray, '/sim/markers', self.markers.append, 10)
        n.create_subscription(String, '/sim/faults', lambda m: self.faults.append(m.data),
                              RELIABLE)
        self.answer = None
        self.scans = {i: [] for i in range(robots)}
        self.proximity = {i: [] for i in range(robots)}
        self.wheel_pubs, self.led_pubs = [], []
        for i in range(robots):
            ns = f'/sbot_{i}'
            n.create_subscription(CameraScan, f'{ns}/camera_scan',
                                  lambda m, i=i: self._on_scan(i, m), RELIABLE)
            n.create_subscription(Proximity, f'{ns}/proximity', self.proximity[i].append,
                                  RELIABLE)
            self.wheel_pubs.append(n.create_publisher(WheelSpeeds, f'{ns}/wheel_speeds',
                                                      RELIABLE))
            self.led_pubs.append(n.create_publisher(LedColour, f'{ns}/led', RELIABLE))

    def _on_state(self, msg: SwarmState) -> None:
        self.states.append(msg)
        self.received.append(time.monotonic())

    def _on_scan(self, i: int, msg: CameraScan) -> None:
        self.scans[i].append(msg)
        if self.answer is not None:
            reply = self.answer(i, msg.step)
            if reply is not None:
                self.command(i, msg.step, *reply)

    def command(self, i: int, step: int, left: float, right: float, colour: int) -> None:
        self.led_pubs[i].publish(LedColour(step=step, colour=colour))
        self.wheel_pubs[i].publish(WheelSpeeds(step=step, left=left, right=right))

    def spin(self, t: float) -> None:
        self.executor.spin_once(timeout_sec=t)

    def spin_for(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.spin(0.02)

    def wait_connected(self, timeout: float = 30.0, robots: int | None = None) -> None:
        n = self.node
        pubs = self.wheel_pubs[:robots] + self.led_pubs[:robots]

        def connected():
            return (n.count_publishers('/sim/swarm_state') and n.count_publishers('/clock')
                    and all(p.get_subscription_count() for p in pubs))
        assert wait_for(connected, timeout, self.spin), 'sim not discovered'

    def state_of(self, step: int, after: int = 0):
        return next((s for s in self.states[after:] if s.step == step), None)

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()


def start_sim(tmp_path, **params):
    args = []
    for name, value in params.items():
        if isinstance(value, bool):
            value = str(value).lower()
        args += ['-p', f'{name}:={value}']
    log = tmp_path / 'sim.log'
    return start([executable('sbot_sim', 'sim'), '--ros-args', *args], log_path=log), log


def alive(proc, log) -> None:
    assert proc.poll() is None, f'sim died:\n{log.read_text()}'


def test_lockstep_publishes_steps_on_commands_clips_and_refuses(ros_ctx, tmp_path):
    proc, log = start_sim(tmp_path, robot_count=3, seed=5, lockstep=True, command_timeout=2.0,
                          retry_interval=0.2, startup_timeout=0.0, markers_every=2)
    probe = SimProbe(ros_ctx, 3)
    try:
        probe.wait_connected()
        # No controllers yet: the first step times out, every robot's fault is in the state
        # (and the silent robots are not waited for again until they answer).
        assert wait_for(lambda: any(all(r.fault for r in s.robots) for s in probe.states),
                        20, probe.spin), log.read_text()
        first = probe.states[-1]
        assert [r.name for r in first.robots] == ['sbot_0', 'sbot_1', 'sbot_2']
        assert not first.has_prey
        assert (first.nest.x, first.nest.y) == (0.0, 0.0)
        assert 'no command for step' in log.read_text()

        # Roles: the robot heading most directly away from the nest drives at 1 m/s (clipped);
        # another toggles its LED; the third answers NaN once.
        outward = [(math.cos(r.yaw) * r.x + math.sin(r.yaw) * r.y) / math.hypot(r.x, r.y)
                   for r in first.robots]
        mover = int(np.argmax(outward))
        toggler, nan_robot = [i for i in range(3) if i != mover]
        led_of = {}
        nan_step = None   # set once everyone answers
        refused_led = (LedColour.NONE, 42)   # LEDs off and no colour at all

        def answer(i, step):
            if i == mover:
                return 1.0, 1.0, LedColour.WHITE
            if i == toggler:
                if nan_step is not None and step in (nan_step + 3, nan_step + 4):
                    return 0.0, 0.0, refused_led[step - nan_step - 3]   # refused, not fatal
                led_of[step] = LedColour.BLUE if step % 2 else LedColour.RED
                return 0.0, 0.0, led_of[step]
            if step == nan_step:
                return math.nan, 0.0, LedColour.WHITE
            return 0.0, 0.0, LedColour.WHITE
        mark = len(probe.states)
        probe.answer = answer
        # The first state without faults: everyone answered the step before it in time.
        assert wait_for(lambda: any(not any(r.fault for r in s.robots)
                                    for s in probe.states[mark:]), 20, probe.spin)
        start_step = next(s.step for s in probe.states[mark:]
                          if not any(r.fault for r in s.robots))
        nan_step = start_step + 6
        assert wait_for(lambda: probe.state_of(nan_step + 6) is not None, 30, probe.spin), \
            f'stepping stalled at {probe.states[-1].step}:\n{log.read_text()}'
        probe.spin_for(0.3)
        alive(proc, log)

        steps = [s.step for s in probe.states if s.step >= start_step]
        assert steps == list(range(start_step, steps[-1] + 1)), 'a step was skipped or repeated'
        states = {s.step: s for s in probe.states}
        run = [states[k] for k in range(start_step, nan_step + 7)]
        # Every state is stamped with its simulated time; /clock advances 0.1 s per step.
        for s in run:
            assert stamp_ns(s.header.stamp) == s.step * STEP_NS
        clock = sorted(c for c in set(probe.clocks) if c >= start_step * STEP_NS)
        assert {s.step * STEP_NS for s in run} <= set(clock)
        assert all(b - a == STEP_NS for a, b in zip(clock, clock[1:])), clock
        # The LED sent for step k is what the state of step k + 1 shows; a refused colour
        # leaves the one shown before.
        for s in run:
            if s.step - 1 in led_of:
                assert s.robots[toggler].colour == led_of[s.step - 1], s.step
            elif s.step - 1 in (nan_step + 3, nan_step + 4):
                assert s.robots[toggler].colour == led_of[nan_step + 2], s.step
        assert {s.robots[toggler].colour for s in run} == {LedColour.BLUE, LedColour.RED}
        # 1 m/s is clipped to v_max: at most v_max * t_control per step (straight ahead).
        moves = [math.hypot(b.robots[mover].x - a.robots[mover].x,
                            b.robots[mover].y - a.robots[mover].y)
                 for a, b in zip(run, run[1:])]
        assert max(moves) <= V_MAX * T_CONTROL * 1.001, moves
        assert min(moves) >= V_MAX * T_CONTROL * 0.9, moves
        # Faults: none while everyone answers; the NaN command is refused, so that robot's
        # step times out, its wheels stop, and the fault is in the state and on /sim/faults.
        # Not waited for in the step after, its answer may be late once more; then it is back.
        for s in run:
            faults = [r.fault for r in s.robots]
            if s.step == nan_step + 1:
                assert faults == [i == nan_robot for i in range(3)], s.step
            elif s.step == nan_step + 2:
                assert faults[mover] is faults[toggler] is False, s.step
            else:
                assert faults == [False] * 3, s.step
        assert any(f'sbot_{nan_robot} step {nan_step}' in f for f in probe.faults), probe.faults
        text = log.read_text()
        assert f'sbot_{nan_robot}: refused non-finite wheel speeds' in text
        assert f'sbot_{toggler}: refused LED colour 0' in text
        assert f'sbot_{mover}: wheel speeds' in text and 'clipped' in text

        # Every robot's sensors were published for every step, and look like the s-bot's.
        for i in range(3):
            scan_steps = {m.step for m in probe.scans[i]}
            prox_steps = {m.step for m in probe.proximity[i]}
            assert set(range(start_step, nan_step + 6)) <= scan_steps & prox_steps, i
            scan = probe.scans[i][-1]
            assert len(scan.ranges) == len(scan.colours) == 360
            assert scan.range_max == pytest.approx(0.5)
            assert scan.header.frame_id == f'sbot_{i}/base_link'
            assert len(probe.proximity[i][-1].activations) == 16
        # Markers: first a DELETEALL (a viewer shows this step's markers only), then the nest,
        # three robots in their LED colours, three headings (no prey).
        assert probe.markers, 'no /sim/markers'
        m = probe.markers[-1]
        assert m.markers[0].action == m.markers[0].DELETEALL
        by_ns = {}
        for marker in m.markers[1:]:
            by_ns.setdefault(marker.ns, []).append(marker)
        assert sorted((ns, len(v)) for ns, v in by_ns.items()) == [
            ('headings', 3), ('nest', 1), ('sbots', 3)]
    finally:
        stop_cleanly(proc, log, probe)


def test_reset_world_service(ros_ctx, tmp_path):
    proc, log = start_sim(tmp_path, robot_count=3, seed=1, lockstep=True, command_timeout=0.3,
                          startup_timeout=0.0, markers_every=0)
    # The probe answers every robot at once: lock-stepped to it, the sim neither floods the
    # topics nor waits out timeouts.
    probe = SimProbe(ros_ctx, 5)
    probe.answer = lambda i, step: (0.0, 0.0, LedColour.WHITE)
    client = probe.node.create_client(ResetWorld, '/sim/reset_world')
    try:
        probe.wait_connected(robots=3)
        assert client.wait_for_service(timeout_sec=20.0)

        def reset(seed, robot_count, prey_distance):
            mark = len(probe.states)
            future = client.call_async(ResetWorld.Request(
                seed=seed, robot_count=robot_count, prey_distance=prey_distance))
            assert wait_for(future.done, 15, probe.spin), 'reset_world did not answer'
            return future.result(), mark

        def first_state_after(mark, robots, has_prey):
            def found():
                return next((s for s in probe.states[mark:] if s.step == 0
                             and len(s.robots) == robots and s.has_prey == has_prey), None)
            assert wait_for(lambda: found() is not None, 15, probe.spin), \
                [(s.step, len(s.robots)) for s in probe.states[mark:]]
            return found()

        assert wait_for(lambda: probe.states and probe.states[-1].step >= 2, 20, probe.spin)
        res, mark = reset(11, 5, 1.8)
        assert res.success and res.step == 0, res.message
        a = first_state_after(mark, 5, True)
        assert math.hypot(a.prey.x, a.prey.y) == pytest.approx(1.8)
        assert all(math.hypot(r.x, r.y) <= 0.5 + 1e-9 for r in a.robots)
        # The placement is the seed's (sbot_core.placement), as a headless run would have it.
        expected = initial_placement(WorldParams(), 5, 11, 1.8)
        assert np.allclose([(r.x, r.y, r.yaw) for r in a.robots], expected.poses, atol=1e-9)

        res, mark = reset(12, 2, 0.0)
        assert res.success, res.message
        b = first_state_after(mark, 2, False)
        # The world goes on from step 0 after a reset.
        assert wait_for(lambda: probe.states[-1].step >= 2 and len(probe.states[-1].robots) == 2,
                        15, probe.spin)

        res, mark = reset(11, 5, 1.8)
        assert res.success, res.message
        c = first_state_after(mark, 5, True)
        assert [(r.x, r.y, r.yaw) for r in c.robots] == [(r.x, r.y, r.yaw) for r in a.robots]
        assert (c.prey.x, c.prey.y) == (a.prey.x, a.prey.y)
        assert [(r.x, r.y) for r in b.robots] != [(r.x, r.y) for r in a.robots[:2]]

        # Refused requests: a success False with the reason; the world runs on unchanged.
        for bad, words in (((3, 0, 0.0), 'robot_count'), ((3, 4, math.nan), 'prey_distance'),
                           ((3, 2, 0.1), 'prey'), ((3, 4, 1e300), 'prey_distance'),
                           ((3, 4, 0.3), 'start area'), ((3, 501, 1.8), 'robot_count')):
            res, mark = reset(*bad)
            assert not res.success and words in res.message, (bad, res.message)
            assert wait_for(lambda: len(probe.states) > mark + 2, 15, probe.spin), \
                f'sim stopped after refusing {bad}:\n{log.read_text()}'
            alive(proc, log)
            after = probe.states[mark:]
            assert all(len(s.robots) == 5 and s.has_prey for s in after), bad
            steps = [s.step for s in after]
            assert all(b == a + 1 for a, b in zip(steps, steps[1:])), (bad, steps)
    finally:
        stop_cleanly(proc, log, probe)


def test_free_running_steps_on_its_own_with_the_latest_command(ros_ctx, tmp_path):
    rtf = 5.0
    launched = time.monotonic()
    proc, log = start_sim(tmp_path, robot_count=2, seed=9, lockstep=False,
                          real_time_factor=rtf, command_timeout=100.0, markers_every=0)
    probe = SimProbe(ros_ctx, 2)
    try:
        probe.wait_connected()
        assert wait_for(lambda: len(probe.states) >= 3, 20, probe.spin)
        begin = probe.states[-1]
        # One command, once, for robot 0 (no step to answer: free-running, step 0 as a driver
        # would send); robot 1 never gets any.
        probe.command(0, 0, V_MAX, V_MAX, LedColour.GREEN)
        probe.spin_for(2.0)
        end = probe.states[-1]
        alive(proc, log)
        steps = [s.step for s in probe.states]
        assert steps == list(range(steps[0], steps[-1] + 1))
        assert all(stamp_ns(s.header.stamp) == s.step * STEP_NS for s in probe.states)
        # Paced by the wall clock: step k is never sent before k * t_control / rtf after the
        # sim started (later than this test's start), whatever the load. How closely it keeps
        # up with real_time_factor is a benchmark's figure (bench/bench_pacing.py).
        for state, received in zip(probe.states, probe.received):
            assert state.step * T_CONTROL / rtf <= received - launched, (state.step, received)
        moved = [math.hypot(e.x - b.x, e.y - b.y) for b, e in zip(begin.robots, end.robots)]
        # The one command kept driving robot 0 (seed 9's robot 0 heads straight out, robot 1 is
        # behind it).
        expect = (end.step - begin.step - 2) * V_MAX * T_CONTROL
        assert moved[0] >= 0.8 * expect > 0, (moved, expect)
        assert moved[1] == 0.0
        assert end.robots[0].colour == LedColour.GREEN
        assert not any(r.fault for r in end.robots)
    finally:
        stop_cleanly(proc, log, probe)


def test_the_first_step_waits_up_to_startup_timeout_for_late_links(ros_ctx, tmp_path):
    """Step 0's answers may come late while links are still being matched (many processes):
    up to startup_timeout they are waited for, not faulted after command_timeout."""
    proc, log = start_sim(tmp_path, robot_count=2, seed=3, lockstep=True, command_timeout=0.5,
                          retry_interval=0.2, startup_timeout=8.0, markers_every=0)
    probe = SimProbe(ros_ctx, 2)
    try:
        probe.wait_connected()
        assert wait_for(lambda: all(probe.scans.values()), 20, probe.spin), log.read_text()
        probe.spin_for(2.0)                     # four command timeouts: still waited for
        assert probe.state_of(1) is None, 'stepped without the robots\' answers'
        probe.answer = lambda i, step: (0.01, 0.01, LedColour.WHITE)
        assert wait_for(lambda: probe.state_of(3) is not None, 20, probe.spin), log.read_text()
        for step in (1, 2, 3):
            assert not any(r.fault for r in probe.state_of(step).robots), step
        assert not probe.faults and 'no command for step' not in log.read_text()
        # Later steps keep command_timeout: a robot silent from now on is faulted quickly.
        probe.answer = lambda i, step: None if i == 1 else (0.0, 0.0, LedColour.WHITE)
        assert wait_for(lambda: probe.faults, 10, probe.spin), log.read_text()
        alive(proc, log)
    finally:
        stop_cleanly(proc, log, probe)
