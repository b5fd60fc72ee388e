"""A small bag to replay: STEPS swarm states and LED colours at 0.1 s a step (rosbags only,
no ROS needed to write it)."""

from pathlib import Path

from sbot_core.bags import typestore as bag_types
from sbot_core.bags.recorder import BagRecorder

TS = bag_types.swarm_typestore()
T = TS.types
STEPS = 30
STEP_NS = 100_000_000


def stamp_of(k: int) -> int:
    """Log time of step k [ns]: 0.1 s per step, a little late on every fifth (as recorded)."""
    return k * STEP_NS + (3_000_000 if k % 5 == 0 else 0)


def _time(ns: int):
    return T['builtin_interfaces/msg/Time'](sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def write_bag(path: Path, clock_every: int | None = None) -> Path:
    """STEPS SwarmStates and LedColours; with clock_every, a recorded /clock every N steps."""
    topics = {'/sim/swarm_state': bag_types.SWARM_STATE,
              '/sbot_0/led': 'swarm_interfaces/msg/LedColour'}
    if clock_every:
        topics['/clock'] = 'rosgraph_msgs/msg/Clock'
    header = T['std_msgs/msg/Header']
    point = T['geometry_msgs/msg/Point']
    with BagRecorder().open(path, topics, {'robots': 2, 'seed': 1}) as bag:
        for k in range(STEPS):
            t = stamp_of(k)
            if clock_every and k % clock_every == 0:
                bag.write('/clock', t, T['rosgraph_msgs/msg/Clock'](clock=_time(t)))
            robots = [T['swarm_interfaces/msg/RobotState'](name=f'sbot_{i}', x=0.3 + 0.01 * k,
                                                           y=0.1 * i, yaw=0.0, colour=4,
                                                           fault=False) for i in range(2)]
            bag.write('/sim/swarm_state', t, T[bag_types.SWARM_STATE](
                header=header(stamp=_time(t), frame_id='world'), step=k, robots=robots,
                nest=point(x=0.0, y=0.0, z=0.0), has_prey=False, prey=point(x=0.0, y=0.0, z=0.0)))
            bag.write('/sbot_0/led', t, T['swarm_interfaces/msg/LedColour'](
                header=header(stamp=_time(t), frame_id=''), step=k, colour=1 + k % 3))
    return path
