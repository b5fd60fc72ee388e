"""The `controller` node in its own process, fed over DDS (docs/design.md#contract,
docs/design.md#controller).

Each test starts the installed executable as `ros2 run` would, in its own ROS domain, talks to
it from a test node (camera_scan + proximity in; wheel_speeds, led, status out) and compares its
answers with the core controller stepped in this process on the same readings: the node is a
thin shell, so its float32 wheel speeds must be bit-equal to the core's.
"""

import array
import math
import time

import numpy as np
import pytest

from helpers.ros_required import import_rclpy
rclpy = import_rclpy()
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rclpy.parameter_client import AsyncParameterClient  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from sbot_core import colours as C  # noqa: E402
from sbot_core.controller.controller import Controller  # noqa: E402
from sbot_core.controller.params import ControllerParams  # noqa: E402
from sbot_core.controller.readings import CameraReading, ProximityReading  # noqa: E402
from swarm_interfaces.msg import (  # noqa: E402
    CameraScan, ControllerStatus, LedColour, Proximity, WheelSpeeds)

from helpers.ros_process import executable, start, stop, stop_cleanly, wait_for  # noqa: E402,E501

pytestmark = pytest.mark.ros

NS = '/sbot_3'
INC = float(np.float32(2.0 * math.pi / 360))   # the s-bot camera's increment, as float32
R_BODY = 0.12                                  # nest / prey radius [m]
R_SBOT = 0.059
PROX_ANGLES = np.asarray([2.0 * math.pi * j / 16 for j in range(16)], dtype=np.float32)
STAMP = (12, 345_000_000)
RELIABLE = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)
V_MAX = np.float32(0.075)


# --- constructed readings --------------------------------------------------------------------

def scan_arrays(objects) -> tuple[np.ndarray, np.ndarray]:
    """ranges, colours of a 360-bearing scan seeing cylinders (colour, bearing_deg, d, radius):
    d is the distance from this robot's centre to the body's nearest surface point; nearer
    bodies occlude farther ones; nothing beyond d_camera = 0.5 m is seen."""
    ranges = np.full(360, np.inf)
    cols = np.zeros(360, dtype=np.uint8)
    for colour, bearing_deg, d, radius in objects:
        centre = d + radius
        half = math.asin(min(1.0, radius / centre))
        for k in range(360):
            theta = math.remainder(k * INC - math.radians(bearing_deg), 2 * math.pi)
            if abs(theta) >= half:
                continue
            r = centre * math.cos(theta) - math.sqrt(
                max(0.0, radius ** 2 - (centre * math.sin(theta)) ** 2))
            if r <= 0.5 and r < ranges[k]:
                ranges[k], cols[k] = r, colour
    return ranges.astype(np.float32), cols


def nest_at(bearing_deg: float, d: float) -> list:
    return [(C.NEST, bearing_deg, d, R_BODY)]


class Reading:
    """One step's camera scan and proximity, as messages and as core readings."""

    def __init__(self, step: int, objects=(), activations=None, *, ranges=None, colours=None,
                 angle_increment: float = INC, prox_angles=None):
        if ranges is None:
            ranges, colours = scan_arrays(objects)
        self.step = step
        self.ranges = np.asarray(ranges, dtype=np.float32)
        self.colours = np.asarray(colours, dtype=np.uint8)
        self.angle_increment = angle_increment
        self.prox_angles = PROX_ANGLES if prox_angles is None else np.asarray(
            prox_angles, dtype=np.float32)
        self.activations = (np.zeros(16, np.float32) if activations is None
                            else np.asarray(activations, dtype=np.float32))

    def messages(self) -> tuple[CameraScan, Proximity]:
        scan = CameraScan(step=self.step, angle_min=0.0, angle_increment=self.angle_increment,
                          range_max=0.5)
        scan.header.stamp.sec, scan.header.stamp.nanosec = STAMP[0] + self.step, STAMP[1]
        scan.header.frame_id = 'sbot_3/base_link'
        scan.ranges = array.array('f', self.ranges.tobytes())
        scan.colours = array.array('B', self.colours.tobytes())
        prox = Proximity(step=self.step)
        prox.header = scan.header
        prox.angles = array.array('f', self.prox_angles.tobytes())
        prox.activations = array.array('f', self.activations.tobytes())
        return scan, prox

    def readings(self) -> tuple[CameraReading, ProximityReading]:
        stamp_ns = (STAMP[0] + self.step) * 1_000_000_000 + STAMP[1]
        return (CameraReading(self.ranges, self.colours, 0.0, self.angle_increment, 0.5,
                              self.step, stamp_ns),
                ProximityReading(self.prox_angles, self.activations, self.step, stamp_ns))


# --- the test's side of the graph ------------------------------------------------------------

class Probe:
    """A test node in NS's topics: publishes scans and proximity, collects the answers."""

    def __init__(self, ctx, ns: str = NS, name: str = 'probe'):
        self.ns = ns
        self.node = rclpy.create_node(name + ns.replace('/', '_'), context=ctx)
        self.executor = SingleThreadedExecutor(context=ctx)
        self.executor.add_node(self.node)
        self.scan_pub = self.node.create_publisher(CameraScan, f'{ns}/camera_scan', RELIABLE)
        self.prox_pub = self.node.create_publisher(Proximity, f'{ns}/proximity', RELIABLE)
        self.wheels, self.leds, self.statuses = [], [], []
        self.node.create_subscription(WheelSpeeds, f'{ns}/wheel_speeds',
                                      self._stamped(self.wheels), RELIABLE)
        self.node.create_subscription(LedColour, f'{ns}/led', self._stamped(self.leds),
                                      RELIABLE)
        self.node.create_subscription(ControllerStatus, f'{ns}/status',
                                      self._stamped(self.statuses), RELIABLE)

    @staticmethod
    def _stamped(store):
        return lambda m: store.append((time.monotonic(), m))

    def spin(self, t: float) -> None:
        self.executor.spin_once(timeout_sec=t)

    def wait_connected(self, timeout: float = 30.0) -> None:
        def connected():
            n = self.node
            return (self.scan_pub.get_subscription_count() > 0
                    and self.prox_pub.get_subscription_count() > 0
                    and n.count_publishers(f'{self.ns}/wheel_speeds') > 0
                    and n.count_publishers(f'{self.ns}/led') > 0
                    and n.count_publishers(f'{self.ns}/status') > 0)
        assert wait_for(connected, timeout, self.spin), f'{self.ns}: controller not discovered'
        self.spin(0.3)   # let the node's side of the matching settle too

    def clear(self) -> None:
        self.wheels.clear()
        self.leds.clear()
        self.statuses.clear()

    def send(self, reading: Reading) -> None:
        scan, prox = reading.messages()
        self.prox_pub.publish(prox)
        self.scan_pub.publish(scan)

    def answer_for(self, step: int, after: float = 0.0):
        def first(store):
            return next((m for t, m in store if m.step == step and t >= after), None)
        got = first(self.wheels), first(self.leds), first(self.statuses)
        return got if all(g is not None for g in got) else None

    def ask(self, reading: Reading, timeout: float = 10.0, resend: float = 1.0):
        """(WheelSpeeds, LedColour, ControllerStatus) answering `reading`; the node's
        subscriptions are best effort, so the step is re-sent until it is answered."""
        self.clear()
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            self.send(reading)
            if wait_for(lambda: self.answer_for(reading.step) is not None,
                        min(resend, deadline - time.monotonic()), self.spin):
                self.spin(0.05)
                return self.answer_for(reading.step)
        raise AssertionError(f'{self.ns}: no answer for step {reading.step}')

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()


def start_controller(tmp_path, *params: str, ns: str = NS, name: str = 'controller'):
    args = []
    for p in params:
        args += ['-p', p]
    log = tmp_path / f'{name}.log'
    proc = start([executable('sbot_controller', 'controller'), '--ros-args',
                  '-r', f'__ns:={ns}', *args], log_path=log)
    return proc, log


def check_running(proc, log) -> None:
    assert proc.poll() is None, f'controller died:\n{log.read_text()}'


def assert_same_as_core(answer, out, step: int) -> None:
    """The node's answer equals the in-process core's ControlOutput `out`, bit for bit."""
    wheels, led, status = answer
    assert wheels.step == led.step == status.step == step
    assert (wheels.header.stamp.sec, wheels.header.stamp.nanosec) == (STAMP[0] + step, STAMP[1])
    assert (wheels.left, wheels.right) == (out.command.left, out.command.right), \
        f'step {step}: node {wheels.left, wheels.right}, core {out.command}'
    assert led.colour == out.colour
    assert status.state == int(out.state)
    assert status.colour == out.colour
    assert status.input_ok and status.fault == ''


# --- tests -----------------------------------------------------------------------------------

def test_answers_like_the_core_controller(ros_ctx, tmp_path):
    """A scan with only the nest at the right at d_expl: a forward explorer circles it
    clockwise, straight ahead at v_max; then a sequence stays equal to the core's, through a
    probabilistic aggregation (condition 1) drawn from the seeded generator."""
    params = ControllerParams(strategy='moving', p_expl_to_chain=0.3)
    proc, log = start_controller(tmp_path, 'strategy:=moving', 'p_expl_to_chain:=0.3',
                                 'seed:=7', 'sensor_timeout:=60.0')
    probe = Probe(ros_ctx)
    try:
        probe.wait_connected()
        core = Controller(params, seed=7)
        first = Reading(1, nest_at(-90.0, 0.15))
        wheels, led, status = answer = probe.ask(first)
        assert_same_as_core(answer, core.step(*first.readings()), 1)
        assert wheels.left == wheels.right == V_MAX       # F_mp = (1, 0): circling clockwise
        assert led.colour == LedColour.WHITE
        assert status.state == ControllerStatus.FORWARD_EXPLORER
        assert wheels.header.frame_id == 'sbot_3/base_link'

        rng = np.random.default_rng(123)
        trace = []
        for step in range(2, 12):
            # The nest seen at 0.42 m (>= d_chain) from step 3 on, so condition 1 (u < 0.3,
            # seed 7 draws 0.225 at its 4th step) turns the explorer into a BLUE member.
            bearing, d = float(rng.uniform(-180, 180)), 0.42 if step >= 3 else 0.2
            objects = nest_at(bearing, d)
            if step % 3 == 0:
                objects.append((C.WHITE, bearing + 120.0, 0.1, R_SBOT))
            reading = Reading(step, objects, rng.uniform(0, 0.4, 16))
            answer = probe.ask(reading)
            out = core.step(*reading.readings())
            assert_same_as_core(answer, out, step)
            trace.append(out.colour)
        assert C.BLUE in trace and trace[0] == C.WHITE, trace   # the scenario did aggregate
        check_running(proc, log)
    finally:
        stop_cleanly(proc, log, probe)


def test_malformed_input_stops_wheels_and_node_keeps_answering(ros_ctx, tmp_path):
    proc, log = start_controller(tmp_path, 'seed:=3', 'sensor_timeout:=60.0')
    probe = Probe(ros_ctx)
    try:
        probe.wait_connected()
        good_r, good_c = scan_arrays(nest_at(30.0, 0.2))
        nan_r = good_r.copy()
        nan_r[40] = np.nan
        bad = {
            'colours length': Reading(1, ranges=good_r, colours=good_c[:359]),
            'NaN range': Reading(2, ranges=nan_r, colours=good_c),
            'angle increment': Reading(3, ranges=good_r, colours=good_c,
                                       angle_increment=float(np.float32(math.pi / 360))),
            'short scan': Reading(4, ranges=good_r[:180], colours=good_c[:180]),
            'proximity length': Reading(5, ranges=good_r, colours=good_c,
                                        prox_angles=PROX_ANGLES[:15]),
            # no sensors at all: collision avoidance would be blind without a word
            'no proximity sensors': Reading(6, ranges=good_r, colours=good_c, activations=[],
                                            prox_angles=[]),
        }
        for what, reading in bad.items():
            wheels, led, status = probe.ask(reading)
            assert (wheels.left, wheels.right) == (0.0, 0.0), what
            assert not status.input_ok, what
            assert status.fault, what
            assert status.state == ControllerStatus.FORWARD_EXPLORER, what
            assert led.colour == LedColour.WHITE, what
            check_running(proc, log)
        # The next valid scan is answered normally, as by a core controller that never saw the
        # bad ones (a rejected message draws no random number).
        core = Controller(ControllerParams(), seed=3)
        good = Reading(7, nest_at(30.0, 0.2))
        answer = probe.ask(good)
        assert_same_as_core(answer, core.step(*good.readings()), 7)
        assert answer[0].left != 0.0 or answer[0].right != 0.0
    finally:
        stop_cleanly(proc, log, probe)
    text = log.read_text()
    assert 'wheels stopped' in text          # the faults are logged


def test_stale_input_stops_the_wheels(ros_ctx, tmp_path):
    timeout = 0.6
    proc, log = start_controller(tmp_path, 'seed:=1', f'sensor_timeout:={timeout}')
    probe = Probe(ros_ctx)
    try:
        probe.wait_connected()
        wheels, _, _ = probe.ask(Reading(4, nest_at(-90.0, 0.15)))
        assert wheels.left != 0.0
        t_answer = time.monotonic()

        def stop_after_answer():
            return next(((t, m) for t, m in probe.wheels
                         if t > t_answer and m.left == 0.0 and m.right == 0.0), None)
        assert wait_for(lambda: stop_after_answer() is not None, 10.0, probe.spin), \
            'no stop WheelSpeeds after the scans ended'
        t_stop, msg = stop_after_answer()
        assert t_stop - t_answer >= 0.8 * timeout      # not before sensor_timeout
        probe.spin(0.2)
        faults = [m for t, m in probe.statuses if t > t_answer and not m.input_ok]
        assert faults and 'no camera scan' in faults[0].fault, [m.fault for _, m in
                                                                probe.statuses]
        check_running(proc, log)
        # Scans resume: normal answers again.
        wheels, _, status = probe.ask(Reading(5, nest_at(-90.0, 0.15)))
        assert wheels.left != 0.0 and status.input_ok
    finally:
        stop_cleanly(proc, log, probe)
    assert 'stale input' in log.read_text()


def test_sensor_timeout_shortened_at_run_time_is_the_stale_input_timer(ros_ctx, tmp_path):
    # Started with 60 s, the node checked for stale input every 15 s: a timeout set to 0.5 s
    # at run time was noticed up to 15 s late. It must stop the wheels about 0.5 s after the
    # last scan now.
    proc, log = start_controller(tmp_path, 'seed:=1', 'sensor_timeout:=60.0')
    probe = Probe(ros_ctx)
    client = AsyncParameterClient(probe.node, f'{NS}/controller')
    try:
        probe.wait_connected()
        assert client.wait_for_services(timeout_sec=20.0)
        future = client.set_parameters([Parameter('sensor_timeout', value=0.5)])
        assert wait_for(future.done, 10.0, probe.spin)
        assert future.result().results[0].successful
        wheels, _, _ = probe.ask(Reading(4, nest_at(-90.0, 0.15)))
        assert wheels.left != 0.0
        t_answer = time.monotonic()

        def stop_after_answer():
            return next((t for t, m in probe.wheels
                         if t > t_answer and m.left == 0.0 and m.right == 0.0), None)
        assert wait_for(lambda: stop_after_answer() is not None, 5.0, probe.spin), \
            'no stop within 5 s of the last scan with sensor_timeout 0.5 s'
        assert 0.4 <= stop_after_answer() - t_answer <= 2.0
        check_running(proc, log)
    finally:
        stop_cleanly(proc, log, probe)
    assert 'sensor_timeout 0.5 s' in log.read_text()


def test_repeated_scan_is_answered_again_without_stepping(ros_ctx, tmp_path):
    # Seed 5 draws 0.805, 0.808, 0.515: with p = 0.6 the explorer aggregates on its 3rd draw.
    # Stepped once per step it shows WHITE at step 11; stepped twice for step 10, BLUE.
    params = ControllerParams(p_expl_to_chain=0.6, strategy='static')
    proc, log = start_controller(tmp_path, 'seed:=5', 'p_expl_to_chain:=0.6',
                                 'strategy:=static', 'sensor_timeout:=60.0')
    probe = Probe(ros_ctx)
    try:
        probe.wait_connected()
        r10, r11 = Reading(10, nest_at(45.0, 0.42)), Reading(11, nest_at(40.0, 0.42))
        once, twice = Controller(params, seed=5), Controller(params, seed=5)
        out10 = once.step(*r10.readings())
        twice.step(*r10.readings())
        twice.step(*r10.readings())
        assert twice.step(*r11.readings()).colour != once.step(*r11.readings()).colour, \
            'premise: double-stepping must be visible'
        check = Controller(params, seed=5)
        first = probe.ask(r10)
        assert_same_as_core(first, check.step(*r10.readings()), 10)
        again = probe.ask(r10)
        assert again == first
        assert_same_as_core(probe.ask(r11), check.step(*r11.readings()), 11)
        assert out10.colour == C.WHITE
    finally:
        stop_cleanly(proc, log, probe)


def test_parameters_refused_or_applied_at_run_time(ros_ctx, tmp_path):
    proc, log = start_controller(tmp_path, 'seed:=2', 'strategy:=moving',
                                 'p_expl_to_chain:=1.0', 'sensor_timeout:=60.0')
    probe = Probe(ros_ctx)
    client = AsyncParameterClient(probe.node, f'{NS}/controller')
    try:
        probe.wait_connected()
        assert client.wait_for_services(timeout_sec=20.0)

        def set_params(*params):
            future = client.set_parameters(list(params))
            assert wait_for(future.done, 10.0, probe.spin)
            return future.result().results

        def get(name):
            future = client.get_parameters([name])
            assert wait_for(future.done, 10.0, probe.spin)
            return future.result().values[0]

        (r,) = set_params(Parameter('p_expl_to_chain', value=1.5))
        assert not r.successful and 'p_expl_to_chain' in r.reason, r.reason
        assert get('p_expl_to_chain').double_value == 1.0
        (r,) = set_params(Parameter('strategy', value='flying'))
        assert not r.successful and 'strategy' in r.reason, r.reason
        assert get('strategy').string_value == 'moving'
        (r,) = set_params(Parameter('seed', value=9))
        assert not r.successful                      # read-only: one generator per trial
        # Each value within its range, but not with the others: the camera must see a chain.
        (r,) = set_params(Parameter('d_camera', value=1e-9))
        assert not r.successful and 'd_camera' in r.reason, r.reason
        assert get('d_camera').double_value == 0.5

        # p = 1: the nest at 0.42 m >= d_chain makes it a BLUE member at once; moving, it moves.
        core = Controller(ControllerParams(strategy='moving', p_expl_to_chain=1.0), seed=2)
        r1 = Reading(1, nest_at(20.0, 0.42))
        answer = probe.ask(r1)
        assert_same_as_core(answer, core.step(*r1.readings()), 1)
        assert answer[1].colour == LedColour.BLUE
        assert answer[0].left != 0.0 or answer[0].right != 0.0

        (r,) = set_params(Parameter('strategy', value='static'))
        assert r.successful, r.reason
        assert get('strategy').string_value == 'static'
        core.params = core.params.with_(strategy='static')
        r2 = Reading(2, nest_at(20.0, 0.42))
        answer = probe.ask(r2)
        out = core.step(*r2.readings())
        assert_same_as_core(answer, out, 2)
        assert answer[1].colour == LedColour.BLUE          # still a member ...
        assert (answer[0].left, answer[0].right) == (0.0, 0.0)   # ... that no longer moves

        (r,) = set_params(Parameter('p_chain_to_expl', value=0.5))
        assert r.successful, r.reason
        assert get('p_chain_to_expl').double_value == 0.5
        core.params = core.params.with_(p_chain_to_expl=0.5)
        colours = []
        for step in range(3, 8):
            reading = Reading(step, nest_at(20.0, 0.42))
            answer = probe.ask(reading)
            out = core.step(*reading.readings())
            assert_same_as_core(answer, out, step)
            colours.append(out.colour)
        # Seed 2 draws 0.814, 0.092 next: with p_chain_to_expl 0.5 (not 0.01) the lone member,
        # seeing only the nest (condition 2), leaves at step 4.
        assert colours[:2] == [C.BLUE, C.WHITE], colours
        check_running(proc, log)
    finally:
        stop_cleanly(proc, log, probe)


def test_out_of_range_start_parameter_fails_clearly(ros_domain, tmp_path):
    proc, log = start_controller(tmp_path, 'p_expl_to_chain:=2.0')
    try:
        code = proc.wait(30)
    finally:
        stop(proc)
    text = log.read_text()
    assert code != 0, text
    assert 'p_expl_to_chain' in text and '2.0' in text, text
    assert 'Traceback' not in text, text


def test_controllers_executable_runs_one_node_per_robot(ros_ctx, tmp_path):
    seeds = [11, 12, 13]
    log = tmp_path / 'controllers.log'
    proc = start([executable('sbot_controller', 'controllers'), '--robots', 3,
                  '--seeds', ','.join(map(str, seeds)),
                  '--ros-args', '-p', 'p_expl_to_chain:=1.0', '-p', 'sensor_timeout:=60.0'],
                 log_path=log)
    probes = [Probe(ros_ctx, f'/sbot_{i}') for i in range(3)]
    try:
        for probe in probes:
            probe.wait_connected()
        params = ControllerParams(p_expl_to_chain=1.0)
        for i, probe in enumerate(probes):
            core = Controller(params, seed=seeds[i])
            for step in (1, 2):
                reading = Reading(step, nest_at(60.0 * i + 10 * step, 0.3 + 0.06 * step),
                                  np.full(16, 0.05 * i))
                answer = probe.ask(reading)
                assert_same_as_core(answer, core.step(*reading.readings()), step)
            # The --ros-args of the command line reached every node: p = 1 aggregated.
            assert answer[1].colour == LedColour.BLUE
        assert proc.poll() is None, log.read_text()
    finally:
        code = stop(proc)              # first: nothing left running if closing fails
        for probe in probes:
            probe.close()
        assert code == 0, log.read_text()
    assert 'Traceback' not in log.read_text()
