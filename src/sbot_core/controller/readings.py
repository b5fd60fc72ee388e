"""The sensor readings and the motor command exchanged between world, controller and ROS.

These mirror swarm_interfaces CameraScan, Proximity and WheelSpeeds field for field, as numpy
arrays of the messages' own element types (float32, uint8). The simulator produces them, the
controller consumes them, and the ROS shells copy them into and out of messages unchanged, so a
headless run and a ROS run see bit-identical numbers.
"""

from dataclasses import dataclass
import math
from typing import NamedTuple

import numpy as np

from sbot_core.controller import _perception

_KERNEL_RANGES = (np.dtype(np.float32), np.dtype(np.float64))


def kernel_scan_arrays(ranges, colours) -> bool:
    """Whether a scan's arrays are what the compiled kernels take (1-D, C-contiguous, uint8
    colours, float32 or float64 ranges: a message's own types); others go through numpy."""
    return (type(ranges) is np.ndarray and type(colours) is np.ndarray
            and colours.dtype == np.uint8 and ranges.dtype in _KERNEL_RANGES
            and ranges.ndim == 1 and colours.ndim == 1
            and ranges.flags.c_contiguous and colours.flags.c_contiguous)


#: The s-bot camera's bearing resolution: 360 bearings, one per degree (source 3.3.2).
CAMERA_BEARINGS = 360
CAMERA_ANGLE_INCREMENT = np.float32(2.0 * math.pi / CAMERA_BEARINGS)  # [rad]


class InvalidReading(ValueError):
    """A reading that cannot be used: the controller stops the wheels and reports it."""


@dataclass(frozen=True)
class CameraReading:
    ranges: np.ndarray          # float32[n] [m], +inf where nothing is within range_max
    colours: np.ndarray         # uint8[n], LedColour constants, NONE where nothing is seen
    angle_min: float = 0.0      # [rad] bearing of index 0, counter-clockwise from the heading
    angle_increment: float = float(CAMERA_ANGLE_INCREMENT)  # [rad]
    range_max: float = 0.5      # [m] d_camera
    step: int = 0               # control step index; 0 from a free-running driver
    stamp_ns: int = 0           # acquisition time [ns] (sim time or wall time)

    @classmethod
    def rows(cls, ranges: np.ndarray, colours: np.ndarray, angle_min: float = 0.0,
             angle_increment: float = float(CAMERA_ANGLE_INCREMENT), range_max: float = 0.5,
             step: int = 0, stamp_ns: int = 0) -> list['CameraReading']:
        """One reading per row of ranges (N, n) and colours (N, n) (views of the rows), the
        other fields common to all: the readings cls(ranges[i], colours[i], angle_min, ...).

        A frozen dataclass's __init__ assigns every field through object.__setattr__; the
        simulator builds two readings per robot per step, so it fills each instance's __dict__
        directly (the fields in declaration order). Only the construction is cheaper: the
        controller validates these readings like any other.
        """
        new = object.__new__
        readings = []
        for row_ranges, row_colours in zip(ranges, colours):
            reading = new(cls)
            reading.__dict__.update(ranges=row_ranges, colours=row_colours, angle_min=angle_min,
                                    angle_increment=angle_increment, range_max=range_max,
                                    step=step, stamp_ns=stamp_ns)
            readings.append(reading)
        return readings

    def validate(self, expected_increment: float = float(CAMERA_ANGLE_INCREMENT)) -> None:
        """Raise InvalidReading when the scan is malformed (docs/design.md#controller)."""
        n = len(self.ranges)
        if n == 0:
            raise InvalidReading('camera scan has no bearings')
        if len(self.colours) != n:
            raise InvalidReading(
                f'camera scan has {n} ranges but {len(self.colours)} colours')
        if not math.isfinite(self.angle_increment) or not math.isclose(
                self.angle_increment, expected_increment, rel_tol=1e-4, abs_tol=1e-7):
            raise InvalidReading(
                f'camera angle_increment {self.angle_increment} rad, expected '
                f'{expected_increment} rad')
        if abs(n * self.angle_increment - 2.0 * math.pi) > 1e-3:
            raise InvalidReading(
                f'camera scan of {n} bearings x {self.angle_increment} rad does not cover 2 pi')
        if not math.isfinite(self.angle_min) or not math.isfinite(self.range_max) \
                or self.range_max <= 0.0:
            raise InvalidReading('camera angle_min or range_max is not a finite number')
        # One reduction per array: a NaN propagates through min (np.minimum), so "smallest
        # range >= 0" fails exactly when some range is NaN or negative. The message's own
        # types go through one compiled pass (_perception.scan_bounds, the same two reductions).
        ranges, cols = self.ranges, self.colours
        if kernel_scan_arrays(ranges, cols):
            lowest, highest = _perception.scan_bounds(ranges, cols)
        else:
            lowest = np.minimum.reduce(np.asarray(ranges), axis=None)
            highest = np.maximum.reduce(np.asarray(cols), axis=None)
        if not lowest >= 0.0:
            if math.isnan(lowest):
                raise InvalidReading('camera ranges contain NaN')
            raise InvalidReading('camera ranges contain negative distances')
        if highest > 6:
            raise InvalidReading('camera colours contain an unknown LedColour code')


@dataclass(frozen=True)
class ProximityReading:
    angles: np.ndarray          # float32[m] [rad] sensor directions relative to the heading
    activations: np.ndarray     # float32[m] normed activation A_j in [0, 1]
    step: int = 0
    stamp_ns: int = 0

    @classmethod
    def rows(cls, angles: np.ndarray, activations: np.ndarray, step: int = 0,
             stamp_ns: int = 0) -> list['ProximityReading']:
        """One reading per row of activations (N, m), all with the same angles (m,): the
        readings cls(angles, activations[i], step, stamp_ns), built as CameraReading.rows does."""
        new = object.__new__
        readings = []
        for row in activations:
            reading = new(cls)
            reading.__dict__.update(angles=angles, activations=row, step=step, stamp_ns=stamp_ns)
            readings.append(reading)
        return readings

    def validate(self) -> None:
        if len(self.angles) != len(self.activations):
            raise InvalidReading(
                f'proximity has {len(self.angles)} angles but {len(self.activations)} '
                'activations')
        if len(self.angles) == 0:
            raise InvalidReading('proximity has no sensors: collision avoidance would be blind')
        a, b = np.asarray(self.activations), np.asarray(self.angles)
        if a.dtype == np.float32 and b.dtype == np.float32:
            # The message's types, a few values: Python floats are quicker than numpy here. A
            # sum of float32 values cannot overflow a float, so it is finite exactly when every
            # value is (an infinity or a NaN makes it inf or NaN); min and max then bound them.
            activations = a.ravel().tolist()
            if math.isfinite(sum(activations)) and math.isfinite(sum(b.ravel().tolist())) \
                    and min(activations) >= 0.0 and max(activations) <= 1.0:
                return
        # Every activation is in [0, 1] exactly when the extremes are (a NaN propagates through
        # min and max and fails both comparisons, so does an infinity).
        elif np.minimum.reduce(a, axis=None) >= 0.0 and np.maximum.reduce(a, axis=None) <= 1.0 \
                and np.isfinite(b).all():
            return
        self._reject()

    def _reject(self) -> None:
        """Raise the InvalidReading that names what is wrong with values validate() refused."""
        a = np.asarray(self.activations)
        if not np.isfinite(a).all() or not np.isfinite(np.asarray(self.angles)).all():
            raise InvalidReading('proximity contains NaN or infinite values')
        if (a < 0.0).any() or (a > 1.0).any():
            raise InvalidReading('proximity activations outside [0, 1]')
        raise AssertionError('validate() refused valid proximity values')


class WheelCommand(NamedTuple):
    """Two wheel speeds (a NamedTuple: cheap to build, every robot answers one per step)."""

    left: float                 # [m/s] left wheel ground speed, |left| <= v_max
    right: float                # [m/s]

    @staticmethod
    def stop() -> 'WheelCommand':
        return WheelCommand(0.0, 0.0)
