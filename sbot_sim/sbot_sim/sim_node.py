"""The `sim` node: the pybullet s-bot world of sbot_core on ROS.

    ros2 run sbot_sim sim --ros-args -p robot_count:=10 -p seed:=7 -p prey_distance:=1.8

Every control step it publishes /sim/swarm_state, then each robot's proximity and camera_scan;
lock-stepped (the default) it waits for every robot's WheelSpeeds and LedColour of that step
(the rules: sbot_sim.lockstep), then steps the physics by t_control and publishes /clock.
Free-running it steps on the wall clock with the latest commands, as a real driver would.
"""

from dataclasses import dataclass, fields
import math
import time

from geometry_msgs.msg import PoseArray
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rcl_interfaces.msg import SetParametersResult
import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.subscription import Subscription
from rosgraph_msgs.msg import Clock
from sbot_core import colours as C
from sbot_core.command_watch import CommandWatch, Endpoint
from sbot_core.controller.readings import WheelCommand
from sbot_core.experiments.trial_spec import check_world, TrialSpec
from sbot_core.fields import check, field_type, info, ros_descriptor, settings
from sbot_core.world.params import CameraNoise, ProximityModel, WorldParams
from sbot_core.world.world import World
from sbot_sim.conversions import camera_msg, proximity_msg, swarm_state_msg, time_msg
from sbot_sim.lockstep import Lockstep
from sbot_sim.markers import MARKERS_TOPIC, POSES_TOPIC, world_markers, world_poses
from std_msgs.msg import String
from std_srvs.srv import Trigger
from swarm_interfaces.msg import CameraScan, LedColour, Proximity, SwarmState, WheelSpeeds
from swarm_interfaces.srv import ResetWorld
from visualization_msgs.msg import MarkerArray

RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
#: A deep history, so a recorder or manager that falls behind for a while loses no step.
STATE_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
#: [s] How often the publishers of the command topics are looked at (wall time).
WATCH_PERIOD_S = 0.5
_SEED_FIELD = next(f for f in fields(TrialSpec) if f.name == 'seed')


#: Parameters a running sim applies (_on_set_parameters); every other one is read-only, as it
#: shapes the world or the start-up (robot_count, seed, prey_distance: use /sim/reset_world).
LIVE_PARAMETERS = frozenset({'real_time_factor', 'command_timeout', 'retry_interval',
                             'markers_every'})


def _double(lo: float, hi: float, text: str, name: str) -> ParameterDescriptor:
    return ParameterDescriptor(description=text, read_only=name not in LIVE_PARAMETERS,
                               floating_point_range=[
                                   FloatingPointRange(from_value=lo, to_value=hi, step=0.0)])


def _int(lo: int, hi: int, text: str, name: str) -> ParameterDescriptor:
    return ParameterDescriptor(description=text, read_only=name not in LIVE_PARAMETERS,
                               integer_range=[IntegerRange(from_value=lo, to_value=hi, step=1)])


@dataclass
class RobotLinks:
    """A robot's four topics, as the sim sees them."""

    name: str               # sbot_<i>, the robot's namespace
    frame: str              # of its sensor messages
    scan: Publisher
    proximity: Publisher
    wheels: Subscription
    led: Subscription

    def matched(self) -> bool:
        """Every link matched as this node sees it (not merely present in the graph)."""
        return (self.scan.get_subscription_count() > 0
                and self.proximity.get_subscription_count() > 0
                and self.wheels.get_publisher_count() > 0
                and self.led.get_publisher_count() > 0)


class SimNode(Node):

    def __init__(self) -> None:
        super().__init__('sim')
        d = self.declare_parameter
        # The trial's settings, with the help, unit and bounds of their TrialSpec fields.
        defaults = TrialSpec()
        for f, meta in settings(TrialSpec):
            if meta.sim_parameter:
                name = meta.sim_parameter
                d(name, getattr(defaults, f.name), ros_descriptor(
                    name, field_type(f), meta, read_only=name not in LIVE_PARAMETERS))
        d('command_timeout', 10.0, _double(
            0.01, 3600.0, 'lock-step: wall time to wait for a robot\'s command before its wheels '
            'stop [s]', 'command_timeout'))
        d('retry_interval', 0.5, _double(
            0.01, 3600.0, 'lock-step: re-send a silent robot\'s sensors after this wall time [s]',
            'retry_interval'))
        d('startup_timeout', 60.0, _double(
            0.0, 3600.0, 'lock-step: wall time to wait for every controller to connect, and '
            'for the first step\'s commands [s]', 'startup_timeout'))
        d('start_paused', False, ParameterDescriptor(
            read_only=True, description='do not step until /sim/start is called (lets a trial '
            'manager make sure its recorder hears step 0)'))
        d('state_subscribers', 0, _int(
            0, 1000, 'before step 0, wait (up to startup_timeout) until this many subscriptions '
            'are matched to /sim/swarm_state (a trial\'s recorder and manager)',
            'state_subscribers'))
        d('max_steps', 0, _int(0, 2**62, 'stop stepping after this many steps; 0: never',
                               'max_steps'))
        d('markers_every', 5, _int(0, 1000000, 'publish /sim/markers and /sim/poses every N '
                                   'steps; 0: never', 'markers_every'))
        d('physics_substeps', WorldParams().physics_substeps, _int(
            1, 100, 'pybullet steps per control step', 'physics_substeps'))
        self.add_on_set_parameters_callback(self._on_set_parameters)
        g = self.get_parameter
        self._lockstep = bool(g('lockstep').value)
        self._command_timeout = float(g('command_timeout').value)
        self._retry_interval = float(g('retry_interval').value)
        self._max_steps = int(g('max_steps').value)
        self._markers_every = int(g('markers_every').value)
        self._rtf = float(g('real_time_factor').value)
        self._params = WorldParams(
            r_init=float(g('r_init').value),
            physics_substeps=int(g('physics_substeps').value),
            camera_noise=CameraNoise(range_sigma_rel=float(g('camera_range_noise').value),
                                     colour_flip_prob=float(g('camera_colour_noise').value)),
            proximity=ProximityModel(noise_sigma=float(g('proximity_noise').value)))

        self._clock_pub = self.create_publisher(Clock, '/clock', 10)
        self._state_pub = self.create_publisher(SwarmState, '/sim/swarm_state', STATE_QOS)
        self._marker_pub = self.create_publisher(MarkerArray, MARKERS_TOPIC, 10)
        self._poses_pub = self.create_publisher(PoseArray, POSES_TOPIC, 10)
        self._fault_pub = self.create_publisher(String, '/sim/faults', RELIABLE)
        # Publishers of the robots' commands other than their controllers (command_watch.py).
        self._intruder_pub = self.create_publisher(String, '/sim/intruders', RELIABLE)
        self._watch = CommandWatch(0)     # one per world: _build_world
        self.create_timer(WATCH_PERIOD_S, self._watch_commands)
        self.create_service(ResetWorld, '/sim/reset_world', self._on_reset)
        self._started = not bool(g('start_paused').value)
        self.create_service(Trigger, '/sim/start', self._on_start)
        self._world: World | None = None
        self._links: list[RobotLinks] = []
        self._protocol = Lockstep(self._command_timeout, self._retry_interval)
        self._reset_request = None
        self._build_world(int(g('seed').value), int(g('robot_count').value),
                          float(g('prey_distance').value))
        self.get_logger().info('ready')

    # -- world and per-robot topics ---------------------------------------------------------

    @property
    def world(self) -> World:
        """The world; built in __init__, so there is one in every callback."""
        assert self._world is not None
        return self._world

    def _build_world(self, seed: int, robot_count: int, prey_distance: float) -> None:
        if self._world is None:
            self._world = World(self._params, robot_count=robot_count, seed=seed,
                                prey_distance=prey_distance)
        else:
            self._world.reset(seed=seed, robot_count=robot_count, prey_distance=prey_distance)
        while len(self._links) < robot_count:
            self._links.append(self._make_links(len(self._links)))
        self._count = robot_count
        self._watch = CommandWatch(robot_count)
        self._wheels = [WheelCommand.stop() for _ in range(robot_count)]
        self._cmd_time = [time.monotonic()] * robot_count
        self._faults = [False] * robot_count
        self._protocol.reset(robot_count)
        self.get_logger().info(
            f'world: {robot_count} s-bots, seed {seed}, '
            f'prey {"at %.2f m" % prey_distance if prey_distance > 0 else "none"}, '
            f'{"lock-stepped" if self._lockstep else "free-running"}')

    def _make_links(self, i: int) -> RobotLinks:
        ns = f'/sbot_{i}'
        return RobotLinks(
            f'sbot_{i}', f'sbot_{i}/base_link',
            self.create_publisher(CameraScan, f'{ns}/camera_scan', RELIABLE),
            self.create_publisher(Proximity, f'{ns}/proximity', RELIABLE),
            self.create_subscription(WheelSpeeds, f'{ns}/wheel_speeds',
                                     lambda m, i=i: self._on_wheels(i, m), RELIABLE),
            self.create_subscription(LedColour, f'{ns}/led',
                                     lambda m, i=i: self._on_led(i, m), RELIABLE))

    def _on_wheels(self, i: int, msg: WheelSpeeds) -> None:
        if i >= self._count:
            return
        left, right = float(msg.left), float(msg.right)
        if not (math.isfinite(left) and math.isfinite(right)):
            self.get_logger().warning(f'sbot_{i}: refused non-finite wheel speeds '
                                      f'({left}, {right})', throttle_duration_sec=2.0)
            return
        # The world clips to v_max; only say so for more than float32 rounding of v_max (a
        # controller at full speed sends float32(0.075) = 0.0750000030 m/s).
        limit = self._params.v_max * (1.0 + 1e-6)
        if abs(left) > limit or abs(right) > limit:
            self.get_logger().warning(f'sbot_{i}: wheel speeds ({left:.4f}, {right:.4f}) m/s '
                                      f'clipped to v_max {self._params.v_max}',
                                      throttle_duration_sec=5.0)
        self._wheels[i] = WheelCommand(left, right)
        self._cmd_time[i] = time.monotonic()
        self._protocol.on_wheels(i, int(msg.step))

    def _on_led(self, i: int, msg: LedColour) -> None:
        if i >= self._count:
            return
        if msg.colour not in C.ROBOT_COLOURS:
            # NONE (LEDs off) too: a robot always shows its state; the camera model has no
            # body without a colour. Refused, the robot keeps the colour it showed; the step's
            # answer still counts, so a lock-stepped trial goes on.
            self.get_logger().warning(
                f'sbot_{i}: refused LED colour {msg.colour} (a robot shows one of '
                f'{", ".join(C.NAMES[c] for c in C.ROBOT_COLOURS)})', throttle_duration_sec=2.0)
        else:
            self.world.set_led(i, int(msg.colour))
        self._protocol.on_led(i, int(msg.step))

    def _on_set_parameters(self, params) -> SetParametersResult:
        """Apply the live parameters at once (the ROS layer refuses the read-only ones)."""
        for param in params:
            if param.name == 'real_time_factor':
                self._rtf = float(param.value)
            elif param.name == 'command_timeout':
                self._command_timeout = float(param.value)
            elif param.name == 'retry_interval':
                self._retry_interval = float(param.value)
            elif param.name == 'markers_every':
                self._markers_every = int(param.value)
            elif param.name != 'use_sim_time':
                return SetParametersResult(successful=False,
                                           reason=f'{param.name} cannot change while running')
        return SetParametersResult(successful=True)

    def _watch_commands(self) -> None:
        """Flag every publisher of a robot's commands that is not its controller."""
        step = self._world.step_index if self._world is not None else 0
        for topic in self._watch.topics:
            publishers = [Endpoint(p.node_name, p.node_namespace, bytes(p.endpoint_gid).hex())
                          for p in self.get_publishers_info_by_topic(topic)]
            for intruder in self._watch.update(topic, publishers, step):
                self.get_logger().error(f'intruder on {topic} at step {step}: '
                                        f'{intruder.reason} (gid {intruder.endpoint.gid})')
                self._intruder_pub.publish(String(data=intruder.to_json()))

    def _on_reset(self, request, response):
        try:
            # The bounds of a trial specification (TrialSpec): one set for the service, the
            # node's parameters and the trials.
            check_world(int(request.robot_count), float(request.prey_distance),
                        self._params.r_init, robots_name='robot_count')
            check('seed', int, int(request.seed), info(_SEED_FIELD))
            self._build_world(int(request.seed), int(request.robot_count),
                              float(request.prey_distance))
        except (ValueError, OverflowError) as exc:
            response.success = False
            response.message = str(exc)
            return response
        self._reset_request = True
        response.success = True
        response.step = 0
        response.message = f'reset: {request.robot_count} s-bots, seed {request.seed}'
        return response

    def _on_start(self, request, response):
        response.success = True
        response.message = 'already running' if self._started else 'started'
        self._started = True
        return response

    # -- publishing -------------------------------------------------------------------------

    def _stamp_ns(self) -> int:
        return int(round(self.world.step_index * self._params.t_control * 1e9))

    def _publish_clock(self) -> None:
        self._clock_pub.publish(Clock(clock=time_msg(self._stamp_ns())))

    def _publish_state(self) -> None:
        w = self.world
        poses = w.poses()
        self._state_pub.publish(swarm_state_msg(
            w.step_index, self._stamp_ns(), [links.name for links in self._links[:self._count]],
            poses, w.colours, self._faults, w.nest, w.prey))
        if self._markers_every and w.step_index % self._markers_every == 0:
            p = self._params
            stamp = time_msg(self._stamp_ns())
            self._marker_pub.publish(world_markers(
                stamp, poses, w.colours, w.nest, w.prey, p.r_sbot, p.sbot_height, p.r_nest,
                p.r_prey))
            self._poses_pub.publish(world_poses(stamp, poses))

    def _publish_sensors(self, readings, robots=None) -> None:
        for i in (range(self._count) if robots is None else robots):
            camera, proximity = readings[i]
            links = self._links[i]
            links.proximity.publish(proximity_msg(proximity, links.frame))
            links.scan.publish(camera_msg(camera, links.frame))

    # -- the loops --------------------------------------------------------------------------

    def wait_for_controllers(self, executor, timeout: float) -> None:
        """Wait until every robot's four links are matched as this node sees them (camera_scan
        and proximity subscribed, wheel_speeds and led published): a command published before
        the sim's subscription has matched its publisher is lost, and with many processes
        endpoint discovery can take seconds after a node appears in the graph."""
        deadline = time.monotonic() + timeout
        while True:
            missing = [links.name for links in self._links[:self._count]
                       if not links.matched()]
            if not missing:
                return
            if time.monotonic() >= deadline:
                break
            executor.spin_once(timeout_sec=0.05)
        self.get_logger().warning(f'starting without controllers for: {", ".join(missing)}')

    def run(self, executor) -> None:
        if not self._started:
            self.get_logger().info('paused: waiting for /sim/start')
            while rclpy.ok() and not self._started:
                executor.spin_once(timeout_sec=0.05)
        timeout = float(self.get_parameter('startup_timeout').value)
        wanted = int(self.get_parameter('state_subscribers').value)
        deadline = time.monotonic() + timeout
        # Matched as this publisher sees them, not merely present in the graph: step 0 must
        # reach the recorder.
        while rclpy.ok() and self._state_pub.get_subscription_count() < wanted \
                and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        if self._lockstep:
            self.wait_for_controllers(executor, timeout)
        # The first answers may wait for links still being matched on the controllers' side.
        self._protocol.start(float(self.get_parameter('startup_timeout').value))
        self._publish_clock()
        self.get_logger().info('stepping')
        next_tick = time.monotonic()
        while rclpy.ok():
            if self._max_steps and self.world.step_index >= self._max_steps:
                self._publish_state()
                self.get_logger().info(f'max_steps {self._max_steps} reached; idle')
                while rclpy.ok():
                    executor.spin_once(timeout_sec=0.1)
                return
            self._reset_request = None
            self._publish_state()
            readings = self.world.sense()
            self._publish_sensors(readings)
            if self._lockstep:
                if not self._gather_commands(executor, readings):
                    continue  # reset during the wait: start over at step 0
            else:
                next_tick += self._params.t_control / self._rtf
                while rclpy.ok() and time.monotonic() < next_tick:
                    executor.spin_once(timeout_sec=max(0.0, next_tick - time.monotonic()))
                if self._reset_request:
                    continue
                now = time.monotonic()
                for i in range(self._count):
                    stale = now - self._cmd_time[i] > self._command_timeout
                    self._faults[i] = stale
                    if stale:
                        self._wheels[i] = WheelCommand.stop()
            for i in range(self._count):
                self.world.set_wheel_speeds(i, self._wheels[i])
            self.world.step()
            self._publish_clock()

    def _gather_commands(self, executor, readings) -> bool:
        """Spin until every robot answered this step as the lock-step rules have it
        (sbot_sim.lockstep), re-sending to silent ones; False on a reset during the wait."""
        gathering = self._protocol.gather(self.world.step_index)
        while rclpy.ok():
            wait = gathering.poll()
            if wait.done:
                break
            if wait.resend:
                self._publish_sensors(readings, wait.resend)
            executor.spin_once(timeout_sec=0.05)
            if self._reset_request:
                return False
        executor.spin_once(timeout_sec=0.0)
        if self._reset_request:
            return False   # a reset in that last spin: the new world starts at step 0 too
        outcome = gathering.finish()
        for i in range(self._count):
            if i in outcome.newly_silent:
                self.get_logger().error(
                    f'sbot_{i}: no command for step {outcome.step} within {outcome.timeout:g} s;'
                    ' wheels stopped until it answers again')
                self._fault_pub.publish(String(
                    data=f'sbot_{i} step {outcome.step}: command timeout'))
            elif i in outcome.answering_again:
                self.get_logger().info(f'sbot_{i}: answering again at step {outcome.step}')
            fault = outcome.faults[i]
            self._faults[i] = fault
            if fault:
                self._wheels[i] = WheelCommand.stop()
        return True


def main(args=None) -> None:
    rclpy.init(args=args)
    node = None
    executor = SingleThreadedExecutor()
    try:
        node = SimNode()
        executor.add_node(node)
        node.run(executor)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
