"""Messages to core readings and back, without copying element by element.

rclpy hands float32[] and uint8[] fields over as array.array objects; numpy views them through
the buffer protocol, so a 360-bearing scan costs two small copies, not 720 Python floats.
"""

import numpy as np
from sbot_core.controller.readings import CameraReading, InvalidReading, ProximityReading
from swarm_interfaces.msg import CameraScan, Proximity


def _stamp_ns(header) -> int:
    return header.stamp.sec * 1_000_000_000 + header.stamp.nanosec


def _array(values, dtype) -> np.ndarray:
    try:
        return np.frombuffer(memoryview(values), dtype=dtype).copy()
    except (TypeError, ValueError):
        return np.asarray(values, dtype=dtype)


def camera_from_msg(msg: CameraScan) -> CameraReading:
    """A CameraReading of the message; its validate() decides whether it is usable."""
    try:
        return CameraReading(
            ranges=_array(msg.ranges, np.float32), colours=_array(msg.colours, np.uint8),
            angle_min=float(msg.angle_min), angle_increment=float(msg.angle_increment),
            range_max=float(msg.range_max), step=int(msg.step), stamp_ns=_stamp_ns(msg.header))
    except (TypeError, ValueError, OverflowError) as exc:
        raise InvalidReading(f'camera scan cannot be read: {exc}') from exc


def proximity_from_msg(msg: Proximity) -> ProximityReading:
    try:
        return ProximityReading(
            angles=_array(msg.angles, np.float32),
            activations=_array(msg.activations, np.float32),
            step=int(msg.step), stamp_ns=_stamp_ns(msg.header))
    except (TypeError, ValueError, OverflowError) as exc:
        raise InvalidReading(f'proximity cannot be read: {exc}') from exc
