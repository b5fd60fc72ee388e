"""The recorder: raw (serialized) subscriptions written into a rosbag2 bag (MCAP) by rosbags.

    ros2 run experiment_manager recorder --ros-args -p bag:=bags/trial_7 -p robot_count:=10

Messages are never deserialized on this path: the CDR bytes rclpy receives go to the bag as
they are, with the custom message definitions registered so the bag is self-describing
(docs/design.md#bags). The bag is closed (footer, summary, metadata.yaml) on Ctrl-C, SIGTERM and
any error, so an interrupted trial still leaves a finished, readable bag.
"""

from pathlib import Path
import signal
import time

from geometry_msgs.msg import PoseArray
from rcl_interfaces.msg import ParameterDescriptor
import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosbags.interfaces import (
    Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime)
from rosgraph_msgs.msg import Clock
from sbot_core.bags.recorder import BagRecorder
from sbot_core.command_watch import CommandWatch, Endpoint
from sbot_core.bags.swarm_state_cdr import clock_ns, swarm_state_step
from sbot_sim.markers import MARKERS_TOPIC, POSES_TOPIC
from std_msgs.msg import String, UInt64
import swarm_interfaces.msg as sm
from visualization_msgs.msg import MarkerArray
import yaml

RELIABLE = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
#: Best effort matches every publisher (sensor_data ones included) without forcing reliability.
BEST_EFFORT = QoSProfile(depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT)


#: Bag topic of the intruders the recorder itself saw (written, not subscribed).
INTRUDERS_TOPIC = '/recorder/intruders'
#: [s] How often the publishers of the command topics are looked at (wall time).
WATCH_PERIOD_S = 0.5
#: [s] Period of the /recorder/unmatched report.
UNMATCHED_PERIOD_S = 0.25
#: Recorded topics whose publisher may come only later (a fault): not counted as unmatched.
OPTIONAL_TOPICS = frozenset({'/sim/faults', '/sim/intruders', MARKERS_TOPIC, POSES_TOPIC})


def trial_topics(robot_count: int, record_sensors: bool) -> dict:
    """Topic -> (message class, ROS type name) recorded by default (docs/design.md#bags)."""
    topics = {
        '/clock': (Clock, 'rosgraph_msgs/msg/Clock'),
        '/sim/swarm_state': (sm.SwarmState, 'swarm_interfaces/msg/SwarmState'),
        '/sim/faults': (String, 'std_msgs/msg/String'),
        '/sim/intruders': (String, 'std_msgs/msg/String'),
        MARKERS_TOPIC: (MarkerArray, 'visualization_msgs/msg/MarkerArray'),
        POSES_TOPIC: (PoseArray, 'geometry_msgs/msg/PoseArray'),
    }
    for i in range(robot_count):
        ns = f'/sbot_{i}'
        topics[f'{ns}/led'] = (sm.LedColour, 'swarm_interfaces/msg/LedColour')
        topics[f'{ns}/wheel_speeds'] = (sm.WheelSpeeds, 'swarm_interfaces/msg/WheelSpeeds')
        topics[f'{ns}/status'] = (sm.ControllerStatus, 'swarm_interfaces/msg/ControllerStatus')
        if record_sensors:
            topics[f'{ns}/camera_scan'] = (sm.CameraScan, 'swarm_interfaces/msg/CameraScan')
            topics[f'{ns}/proximity'] = (sm.Proximity, 'swarm_interfaces/msg/Proximity')
    return topics


class RecorderNode(Node):

    def __init__(self) -> None:
        super().__init__('recorder')
        self.declare_parameter('bag', 'bags/recording', ParameterDescriptor(
            description='bag folder to create (must not exist)', read_only=True))
        self.declare_parameter('robot_count', 10, ParameterDescriptor(
            description='robots whose topics are recorded', read_only=True))
        self.declare_parameter('record_sensors', False, ParameterDescriptor(
            description='also record camera_scan and proximity', read_only=True))
        self.declare_parameter('spec_file', '', ParameterDescriptor(
            description='YAML file of the trial specification, stored with the bag',
            read_only=True))
        bag = self.get_parameter('bag').value
        count = int(self.get_parameter('robot_count').value)
        spec_file = self.get_parameter('spec_file').value
        try:
            spec = yaml.safe_load(Path(spec_file).read_text()) if spec_file else {}
        except (OSError, yaml.YAMLError) as exc:
            raise SystemExit(f'recorder: cannot read spec_file {spec_file}: {exc}') from None
        topics = trial_topics(count, bool(self.get_parameter('record_sensors').value))
        self._bag = BagRecorder()
        self._bag.open(bag, {**{t: name for t, (_, name) in topics.items()},
                             INTRUDERS_TOPIC: 'std_msgs/msg/String'}, metadata=spec or {},
                       qos_of=self._offered_qos)
        # The recorder watches the command topics too (command_watch.py) and writes what it
        # finds into the bag itself: a record of intruders that needs no other node.
        self._watch = CommandWatch(count)
        self._string = self._bag.typestore.types['std_msgs/msg/String']
        self.create_timer(WATCH_PERIOD_S, self._watch_commands)
        self.messages = 0
        self._sim_ns: int | None = None
        # The last SwarmState step written, so a trial manager knows when the bag holds the
        # trial's end before it stops the recorder.
        self._progress_pub = self.create_publisher(UInt64, '/recorder/swarm_state_step', RELIABLE)
        self._recorded_subs = []
        for topic, (cls, _) in topics.items():
            qos = BEST_EFFORT if topic.endswith(('camera_scan', 'proximity', '/clock')) \
                else RELIABLE
            sub = self.create_subscription(cls, topic, lambda data, t=topic: self._write(t, data),
                                           qos, raw=True)
            if topic not in OPTIONAL_TOPICS:
                self._recorded_subs.append(sub)
        # How many recorded topics have no publisher matched to this recorder yet, as its own
        # subscriptions see them: a trial manager starts the sim at 0, so that step 0 of every
        # topic reaches the bag (a publisher merely present in the graph may not be matched).
        self._unmatched_pub = self.create_publisher(UInt64, '/recorder/unmatched', RELIABLE)
        self.create_timer(UNMATCHED_PERIOD_S, self._report_unmatched)
        self.get_logger().info(f'ready: recording {len(topics)} topics to {bag}')

    def unmatched(self) -> int:
        return sum(1 for sub in self._recorded_subs if sub.get_publisher_count() == 0)

    def _report_unmatched(self) -> None:
        self._unmatched_pub.publish(UInt64(data=self.unmatched()))

    def _write(self, topic: str, data: bytes) -> None:
        # Log time: the simulated time of the latest /clock, as `ros2 bag record
        # --use-sim-time` stamps, so a replay runs at the trial's own pace; read from the
        # recorded /clock bytes themselves rather than through a TimeSource (one callback less
        # per step). Wall time until a /clock arrives (a real robot's bag).
        if topic == '/clock':
            stamp = clock_ns(data)
            if stamp is not None:
                self._sim_ns = stamp
        self._bag.write_raw(topic, self._sim_ns if self._sim_ns is not None
                            else time.time_ns(), data)
        self.messages += 1
        if topic == '/sim/swarm_state':
            step = swarm_state_step(data)
            if step is not None:
                self._progress_pub.publish(UInt64(data=step))

    def _offered_qos(self, topic: str) -> list[Qos]:
        """What the topic's publishers offer, as rosbag2 records it (for `ros2 bag play`)."""
        return [qos_of_profile(p.qos_profile) for p in self.get_publishers_info_by_topic(topic)]

    def _watch_commands(self) -> None:
        for topic in self._watch.topics:
            publishers = [Endpoint(p.node_name, p.node_namespace, bytes(p.endpoint_gid).hex())
                          for p in self.get_publishers_info_by_topic(topic)]
            for intruder in self._watch.update(topic, publishers, self.messages):
                self.get_logger().error(f'intruder on {topic}: {intruder.reason}')
                self._bag.write(INTRUDERS_TOPIC, self._sim_ns if self._sim_ns is not None
                                else time.time_ns(), self._string(data=intruder.to_json()))

    def close(self) -> None:
        self._bag.close()


def qos_of_profile(profile) -> Qos:
    """An rclpy QoSProfile as a rosbags Qos (the enum values are rmw's, the same in both)."""
    def duration(d) -> QosTime:
        nanoseconds = d.nanoseconds
        return QosTime(sec=nanoseconds // 1_000_000_000, nsec=nanoseconds % 1_000_000_000)

    return Qos(history=QosHistory(int(profile.history)), depth=int(profile.depth),
               reliability=QosReliability(int(profile.reliability)),
               durability=QosDurability(int(profile.durability)),
               deadline=duration(profile.deadline), lifespan=duration(profile.lifespan),
               liveliness=QosLiveliness(int(profile.liveliness)),
               liveliness_lease_duration=duration(profile.liveliness_lease_duration),
               avoid_ros_namespace_conventions=bool(profile.avoid_ros_namespace_conventions))


def main(args=None) -> None:
    rclpy.init(args=args, signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    node = None
    stopping = []

    def request_stop(signum, frame) -> None:
        stopping.append(signum)

    # Stop on Ctrl-C and SIGTERM by leaving the loop, so the bag is closed, never torn.
    signal.signal(signal.SIGINT, request_stop)
    signal.signal(signal.SIGTERM, request_stop)
    executor = SingleThreadedExecutor()
    try:
        node = RecorderNode()
        executor.add_node(node)
        while rclpy.ok() and not stopping:
            executor.spin_once(timeout_sec=0.1)
        # Drain what already arrived before closing.
        for _ in range(1000):
            before = node.messages
            executor.spin_once(timeout_sec=0.0)
            if node.messages == before:
                break
    except ExternalShutdownException:
        pass
    finally:
        if node is not None:
            node.close()
            node.get_logger().info(f'bag closed: {node.messages} messages')
            node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
