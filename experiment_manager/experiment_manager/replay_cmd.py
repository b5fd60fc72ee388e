"""`experiment replay BAG`: publish a bag's topics on ROS with /clock, as `ros2 bag play` would.

    experiment replay bags/t7                    # as recorded (sim time = the bag's timestamps)
    experiment replay bags/t7 --rate 10          # ten times faster
    experiment replay bags/t7 --topics /sim/swarm_state /sim/markers --domain-id 7
    experiment replay bags/t7 --wait-for-subscribers     # start when RViz2 has subscribed

Every message goes out as recorded: its serialized CDR bytes, on a publisher of the recorded
type (the message class is imported by its name, `pkg/msg/Type` -> `pkg.msg.Type`), in the
bag's time order, paced by the bag's timestamps divided by --rate. /clock is the bag's own
/clock when it has one (always replayed, whatever --topics says), else synthesized from the
timestamps: a Clock of each new timestamp just before the messages that carry it. Nodes with
`use_sim_time` (RViz2, Foxglove's bridge, a controller) then run on the trial's time.
Discovery stays on this host unless ROS_AUTOMATIC_DISCOVERY_RANGE says otherwise.
Messages sent before a subscriber has matched are lost to it (volatile QoS, as with
`ros2 bag play`): --delay waits a fixed time first, --wait-for-subscribers until every topic
has one. Ctrl-C (or SIGTERM) stops between two messages and shuts ROS down cleanly.
"""

import argparse
import importlib
import math
import os
import signal
import sys
import time

CLOCK = '/clock'
CLOCK_TYPE = 'rosgraph_msgs/msg/Clock'


class ReplayError(RuntimeError):
    pass


def message_class(type_name: str):
    """The rclpy message class of a ROS type name ('pkg/msg/Type' or 'pkg/Type')."""
    try:
        from rosidl_runtime_py.utilities import get_message
    except ImportError:
        get_message = None
    if get_message is not None:
        try:
            return get_message(type_name)
        except (AttributeError, ModuleNotFoundError, ValueError):
            pass
    parts = type_name.split('/')
    if len(parts) == 3:
        package, kind, name = parts
    elif len(parts) == 2:
        (package, name), kind = parts, 'msg'
    else:
        raise ReplayError(f'not a ROS message type name: {type_name!r}')
    try:
        return getattr(importlib.import_module(f'{package}.{kind}'), name)
    except (ImportError, AttributeError):
        raise ReplayError(f'message type {type_name} is not installed here (no {package}.{kind}.'
                          f'{name}); build and source the workspace that defines it') from None


def _qos(connection):
    """Reliable (matches reliable and best-effort subscribers), volatile unless the recording
    publisher offered transient-local durability (e.g. latched topics)."""
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    durability = DurabilityPolicy.VOLATILE
    profiles = getattr(getattr(connection, 'ext', None), 'offered_qos_profiles', None) or []
    for profile in profiles:
        if 'TRANSIENT_LOCAL' in str(getattr(profile, 'durability', '')).upper():
            durability = DurabilityPolicy.TRANSIENT_LOCAL
    return QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, durability=durability)


def main(args: argparse.Namespace) -> int:
    from sbot_core.bags.errors import BagError
    from sbot_core.bags.reader import open_bag

    rate = float(args.rate)
    if not rate > 0.0:
        print('experiment replay: --rate must be > 0 (inf: as fast as possible)',
              file=sys.stderr)
        return 2
    delay = float(getattr(args, 'delay', 1.0) or 0.0)
    try:
        with open_bag(args.bag) as reader:
            return _replay(reader, args, rate, delay)
    except BagError as exc:
        print(f'experiment replay: {exc}', file=sys.stderr)
        return 2
    except ReplayError as exc:
        print(f'experiment replay: {exc}', file=sys.stderr)
        return 2


def _replay(reader, args, rate: float, delay: float) -> int:
    present = {c.topic: c for c in reader.connections}
    wanted = list(args.topics) if args.topics else sorted(present)
    missing = [t for t in wanted if t not in present]
    if missing:
        raise ReplayError(f'{args.bag} has no topic {", ".join(missing)} '
                          f'(topics: {", ".join(sorted(present))})')
    no_clock = bool(getattr(args, 'no_clock', False))
    recorded_clock = CLOCK in present and not no_clock
    if recorded_clock and CLOCK not in wanted:
        wanted.append(CLOCK)
    if no_clock and CLOCK in wanted:
        wanted.remove(CLOCK)
    connections = [c for c in reader.connections if c.topic in wanted]
    if recorded_clock and present[CLOCK].msgtype != CLOCK_TYPE:
        raise ReplayError(f'{CLOCK} in {args.bag} has type {present[CLOCK].msgtype}, '
                          f'not {CLOCK_TYPE}')
    classes = {c.topic: message_class(c.msgtype) for c in connections}
    synthesize = not recorded_clock and not no_clock
    total = sum(c.msgcount for c in connections)

    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    import rclpy
    from builtin_interfaces.msg import Time
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock
    from tqdm import tqdm

    stop: list = []

    def request_stop(signum, frame) -> None:
        stop.append(signum)

    previous = {s: signal.signal(s, request_stop) for s in (signal.SIGINT, signal.SIGTERM)}
    context = rclpy.Context()
    init = {'context': context,
            'signal_handler_options': rclpy.signals.SignalHandlerOptions.NO}
    if args.domain_id is not None:
        init['domain_id'] = int(args.domain_id)
    rclpy.init(**init)
    node = None
    published = 0
    bar = None
    try:
        node = rclpy.create_node('bag_replay', context=context)
        publishers = {c.topic: node.create_publisher(classes[c.topic], c.topic, _qos(c))
                      for c in connections}
        clock_pub = None
        if synthesize:
            clock_pub = node.create_publisher(
                Clock, CLOCK, QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
        print(f'replay: {total} messages on {len(connections)} topics from {args.bag} at '
              f'{rate:g}x' + (' (/clock from the timestamps)' if synthesize else ''),
              file=sys.stderr, flush=True)
        if getattr(args, 'wait_for_subscribers', False):
            _wait_for_subscribers({**publishers, **({CLOCK: clock_pub} if clock_pub else {})},
                                  stop)
        _sleep_until(time.monotonic() + delay, stop)   # let subscribers match first
        bar = tqdm(total=total, unit='msg', file=sys.stderr, disable=None, mininterval=0.5,
                   dynamic_ncols=True)
        start_wall, start_bag, last_clock = None, None, None
        for connection, timestamp, raw in reader.messages(connections=connections):
            if stop:
                break
            if start_wall is None:
                start_wall, start_bag = time.monotonic(), timestamp
            if math.isfinite(rate):
                _sleep_until(start_wall + (timestamp - start_bag) / 1e9 / rate, stop)
                if stop:
                    break
            if clock_pub is not None and timestamp != last_clock:
                clock_pub.publish(Clock(clock=Time(sec=timestamp // 1_000_000_000,
                                                   nanosec=timestamp % 1_000_000_000)))
                last_clock = timestamp
            publishers[connection.topic].publish(bytes(raw))
            published += 1
            bar.update(1)
    finally:
        if bar is not None:
            bar.close()
        if node is not None:
            time.sleep(0.2)     # let the last messages leave before the publishers go
            node.destroy_node()
        if context.ok():
            rclpy.shutdown(context=context)
        for s, handler in previous.items():
            signal.signal(s, handler)
    if stop:
        print(f'replay: stopped after {published} of {total} messages', file=sys.stderr)
        return 130
    print(f'replay: published {published} messages', file=sys.stderr)
    return 0


def _wait_for_subscribers(publishers: dict, stop: list) -> None:
    """Block until every publisher has a matched subscription (or Ctrl-C)."""
    said = 0.0
    while not stop:
        waiting = sorted(t for t, p in publishers.items() if p.get_subscription_count() == 0)
        if not waiting:
            return
        if time.monotonic() - said > 10.0:
            print(f'replay: waiting for subscribers on {", ".join(waiting)}', file=sys.stderr,
                  flush=True)
            said = time.monotonic()
        time.sleep(0.05)


def _sleep_until(deadline: float, stop: list) -> None:
    while not stop:
        left = deadline - time.monotonic()
        if left <= 0:
            return
        time.sleep(min(left, 0.05))
