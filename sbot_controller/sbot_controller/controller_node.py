"""The s-bot chain-formation controller node: one per robot, in the robot's namespace.

    ros2 run sbot_controller controller --ros-args -r __ns:=/sbot_3 -p strategy:=moving

It steps the core controller (sbot_core.controller) once per CameraScan, with the Proximity of
the same step (lock-stepped simulator) or the latest one (free-running driver; the rules:
sbot_controller.pairing), and answers with WheelSpeeds carrying the scan's step and stamp, the
LED colour and its status. Input it cannot use (malformed, stale) stops the wheels and is
reported; the node itself never fails on input.
"""

from rcl_interfaces.msg import SetParametersResult
import rclpy
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import QoSProfile, qos_profile_sensor_data, ReliabilityPolicy
from sbot_controller.conversions import camera_from_msg, proximity_from_msg
from sbot_controller.pairing import Pair, ScanProximityPairing
from sbot_controller.parameters import declare_controller_parameters, read_controller_params
from sbot_core.controller.controller import Controller
from sbot_core.controller.readings import InvalidReading
from swarm_interfaces.msg import CameraScan, ControllerStatus, LedColour, Proximity, WheelSpeeds

#: Commands go to the driver reliably: a lost WheelSpeeds would stall a lock-stepped simulator.
COMMAND_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


class ControllerNode(Node):

    def __init__(self, **kwargs) -> None:
        super().__init__('controller', **kwargs)
        declare_controller_parameters(self)
        self._controller = Controller(read_controller_params(self),
                                      seed=self.get_parameter('seed').value)
        self._sensor_timeout = float(self.get_parameter('sensor_timeout').value)
        self.add_on_set_parameters_callback(self._on_set_parameters)

        self._wheels_pub = self.create_publisher(WheelSpeeds, 'wheel_speeds', COMMAND_QOS)
        self._led_pub = self.create_publisher(LedColour, 'led', COMMAND_QOS)
        self._status_pub = self.create_publisher(ControllerStatus, 'status', COMMAND_QOS)
        self.create_subscription(CameraScan, 'camera_scan', self._on_scan,
                                 qos_profile_sensor_data)
        self.create_subscription(Proximity, 'proximity', self._on_proximity,
                                 qos_profile_sensor_data)

        self._pairing = ScanProximityPairing()
        #: (step, wheels, led, status) of the last answer
        self._answered: tuple[int, WheelSpeeds, LedColour, ControllerStatus] | None = None
        self._last_scan_time = self.get_clock().now()
        self._stale_reported = False
        self._stale_timer = None
        self._start_stale_timer()
        self.get_logger().info(
            f'ready: strategy={self._controller.params.strategy} '
            f'p_expl_to_chain={self._controller.params.p_expl_to_chain} '
            f'p_chain_to_expl={self._controller.params.p_chain_to_expl}')

    # -- parameters -------------------------------------------------------------------------

    def _on_set_parameters(self, params) -> SetParametersResult:
        """Apply a run-time change to the live controller, or refuse it with the reason."""
        changes = {p.name: p.value for p in params}
        timeout = changes.pop('sensor_timeout', None)
        changes.pop('use_sim_time', None)
        try:
            new_params = read_controller_params(self, changes) if changes else None
        except (ValueError, TypeError) as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        if new_params is not None:
            self._controller.params = new_params
        if timeout is not None:
            self._sensor_timeout = float(timeout)
            self._start_stale_timer()
        return SetParametersResult(successful=True)

    def _start_stale_timer(self) -> None:
        """Check for stale input four times per sensor_timeout: a timeout shortened at run time
        must be noticed within its new length, not the old one's."""
        if self._stale_timer is not None:
            self.destroy_timer(self._stale_timer)
        self._stale_timer = self.create_timer(max(self._sensor_timeout / 4.0, 0.01),
                                              self._check_stale)

    # -- inputs -----------------------------------------------------------------------------

    def _on_proximity(self, msg: Proximity) -> None:
        for pair in self._pairing.on_proximity(msg):
            self._step(pair)

    def _on_scan(self, msg: CameraScan) -> None:
        self._last_scan_time = self.get_clock().now()
        self._stale_reported = False
        decision = self._pairing.on_scan(msg)
        if decision.repeat and self._answered is not None:
            self._publish(*self._answered[1:])
        for pair in decision.steps:
            self._step(pair)

    def _check_stale(self) -> None:
        for pair in self._pairing.expire():
            self._step(pair)
        if self._answered is None:
            return   # no scan yet: the wheels have not moved, and a stop of step 0 sent now
            #          could overwrite a lock-stepped simulator's first real answer
        age = (self.get_clock().now() - self._last_scan_time).nanoseconds * 1e-9
        if age > self._sensor_timeout and not self._stale_reported:
            self._stale_reported = True
            reason = f'no camera scan for {age:.2f} s (sensor_timeout {self._sensor_timeout} s)'
            self.get_logger().warning(f'stale input: {reason}; wheels stopped')
            step = self._answered[0] if self._answered else 0
            wheels = WheelSpeeds(step=step, left=0.0, right=0.0)
            wheels.header.stamp = self.get_clock().now().to_msg()
            self._wheels_pub.publish(wheels)
            self._status_pub.publish(self._status(step, wheels.header, reason))

    # -- the control step -------------------------------------------------------------------

    def _step(self, pair: Pair) -> None:
        scan, proximity_msg = pair
        fault = None
        try:
            camera = camera_from_msg(scan)
            if proximity_msg is None:
                raise InvalidReading('no proximity reading received yet')
            if proximity_msg.step != scan.step:
                self.get_logger().warning(
                    f'scan of step {scan.step} stepped with proximity of step '
                    f'{proximity_msg.step}', throttle_duration_sec=5.0)
            proximity = proximity_from_msg(proximity_msg)
        except InvalidReading as exc:
            fault = str(exc)
        if fault is None:
            out = self._controller.step(camera, proximity)
            fault = out.fault
        else:
            out = self._controller.fault(fault, scan.step)
        if fault:
            self.get_logger().warning(f'step {scan.step}: {fault}; wheels stopped',
                                      throttle_duration_sec=2.0)
        wheels = WheelSpeeds(step=scan.step, left=float(out.command.left),
                             right=float(out.command.right))
        wheels.header = scan.header
        led = LedColour(step=scan.step, colour=int(out.colour))
        led.header = scan.header
        status = self._status(scan.step, scan.header, fault or '', int(out.condition))
        self._answered = (scan.step, wheels, led, status)
        self._publish(wheels, led, status)

    def _status(self, step: int, header, fault: str, condition: int = 0) -> ControllerStatus:
        status = ControllerStatus(step=step, state=int(self._controller.state.state),
                                  colour=int(self._controller.state.colour),
                                  condition=condition, input_ok=not fault, fault=fault)
        status.header = header
        return status

    def _publish(self, wheels: WheelSpeeds, led: LedColour, status: ControllerStatus) -> None:
        # The LED first: a lock-stepped simulator steps once it holds both, and the wheels last.
        self._led_pub.publish(led)
        self._status_pub.publish(status)
        self._wheels_pub.publish(wheels)


def main(args=None) -> int:
    rclpy.init(args=args)
    node = None
    try:
        try:
            node = ControllerNode()
        except (ParameterException, ValueError) as exc:
            # A refused start-up parameter (out of its descriptor's range, unknown strategy):
            # say why in one line and exit non-zero, no traceback.
            rclpy.logging.get_logger('controller').fatal(f'refused parameters: {exc}')
            return 1
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    main()
