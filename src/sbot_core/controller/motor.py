"""Low-level motor control (source 3.4.3.4): a desired-motion vector to two wheel speeds."""

import math
import struct
from typing import Sequence

from sbot_core.controller.readings import WheelCommand

_TWO_PI = 2.0 * math.pi


_FLOAT32 = struct.Struct('f')


def _f32(value: float) -> float:
    """Round to float32, the type of WheelSpeeds: headless and ROS runs then see equal numbers.

    struct's 'f' is the C cast to float (round to nearest), as np.float32(value), in a third
    of the time; it raises OverflowError beyond the float32 range, which |F| <= 1 times v_max
    never reaches."""
    return _FLOAT32.unpack(_FLOAT32.pack(value))[0]


def motor_control(f_res: Sequence[float], v_max: float) -> WheelCommand:
    """The four-case function of 3.4.3.4, times v_max [m/s].

    alpha_res = atan2(F_y, F_x) in [0, 2 pi), magnitude min(|F_res|, 1). In the front half the
    robot drives forwards, in the rear half backwards, turning towards alpha_res (ahead or
    behind). A zero (or not finite) vector stops the wheels.
    """
    fx, fy = float(f_res[0]), float(f_res[1])
    if not (math.isfinite(fx) and math.isfinite(fy)) or (fx == 0.0 and fy == 0.0):
        return WheelCommand.stop()
    alpha = math.atan2(fy, fx)
    if alpha < 0.0:
        alpha += _TWO_PI
        if alpha >= _TWO_PI:        # a tiny negative angle rounds up to 2 pi: it is 0
            alpha = 0.0
    # min(|F|, 1): a component of 1 or more makes it 1 (and its square could overflow); below,
    # sqrt of the sum of squares, which C computes identically (math.hypot is CPython's own).
    m = 1.0
    if not (abs(fx) >= 1.0 or abs(fy) >= 1.0):
        m = min(math.sqrt(fx * fx + fy * fy), 1.0)
    if alpha < 0.5 * math.pi:               # 0 <= a < pi/2
        left, right = math.cos(2.0 * alpha), 1.0
    elif alpha < math.pi:                   # pi/2 <= a < pi
        left, right = math.cos(2.0 * alpha - math.pi), -1.0
    elif alpha < 1.5 * math.pi:             # pi <= a < 3 pi/2
        left, right = -1.0, -math.cos(2.0 * alpha)
    else:                                   # 3 pi/2 <= a < 2 pi
        left, right = 1.0, -math.cos(2.0 * alpha - math.pi)
    return WheelCommand(_f32(m * left * v_max), _f32(m * right * v_max))
