"""Core world readings to messages, without per-element Python work.

The message fields are array.array objects; filling them from the numpy buffers directly keeps
the float32 values bit-identical to what the core computed (and what a headless run uses).
"""

import array
from typing import Sequence

from builtin_interfaces.msg import Time
import numpy as np
from sbot_core.controller.readings import CameraReading, ProximityReading
from swarm_interfaces.msg import CameraScan, Proximity, RobotState, SwarmState


def time_msg(stamp_ns: int) -> Time:
    return Time(sec=int(stamp_ns // 1_000_000_000), nanosec=int(stamp_ns % 1_000_000_000))


def _f32(values: np.ndarray) -> array.array:
    out = array.array('f')
    out.frombytes(np.ascontiguousarray(values, dtype=np.float32).tobytes())
    return out


def _u8(values: np.ndarray) -> array.array:
    out = array.array('B')
    out.frombytes(np.ascontiguousarray(values, dtype=np.uint8).tobytes())
    return out


def camera_msg(reading: CameraReading, frame_id: str) -> CameraScan:
    msg = CameraScan(step=reading.step, angle_min=float(reading.angle_min),
                     angle_increment=float(reading.angle_increment),
                     range_max=float(reading.range_max))
    msg.header.stamp = time_msg(reading.stamp_ns)
    msg.header.frame_id = frame_id
    msg.ranges = _f32(reading.ranges)
    msg.colours = _u8(reading.colours)
    return msg


def proximity_msg(reading: ProximityReading, frame_id: str) -> Proximity:
    msg = Proximity(step=reading.step)
    msg.header.stamp = time_msg(reading.stamp_ns)
    msg.header.frame_id = frame_id
    msg.angles = _f32(reading.angles)
    msg.activations = _f32(reading.activations)
    return msg


def swarm_state_msg(step: int, stamp_ns: int, names: list, poses: np.ndarray,
                    colours: np.ndarray, faults: Sequence[bool], nest, prey) -> SwarmState:
    msg = SwarmState(step=step)
    msg.header.stamp = time_msg(stamp_ns)
    msg.header.frame_id = 'world'
    msg.robots = [RobotState(name=name, x=float(p[0]), y=float(p[1]), yaw=float(p[2]),
                             colour=int(c), fault=bool(f))
                  for name, p, c, f in zip(names, poses, colours, faults)]
    msg.nest.x, msg.nest.y = float(nest[0]), float(nest[1])
    msg.has_prey = prey is not None
    if prey is not None:
        msg.prey.x, msg.prey.y = float(prey[0]), float(prey[1])
    return msg
