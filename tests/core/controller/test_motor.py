"""The low-level motor function of source 3.4.3.4, case by case."""

import math

import numpy as np
import pytest

from sbot_core.controller.motor import motor_control
from sbot_core.controller.readings import WheelCommand

V = 0.075   # [m/s]


def polar(alpha: float, magnitude: float = 1.0) -> tuple[float, float]:
    return (magnitude * math.cos(alpha), magnitude * math.sin(alpha))


def speeds(alpha: float, magnitude: float = 1.0) -> tuple[float, float]:
    cmd = motor_control(polar(alpha, magnitude), V)
    return cmd.left / V, cmd.right / V


@pytest.mark.parametrize('alpha, expected', [
    # case 1, 0 <= a < pi/2: (cos 2a, 1)
    (0.0, (1.0, 1.0)),                          # straight ahead at v_max
    (math.pi / 8, (math.cos(math.pi / 4), 1.0)),
    (math.pi / 4, (0.0, 1.0)),                  # pivot on the left wheel, turning left
    (3 * math.pi / 8, (math.cos(3 * math.pi / 4), 1.0)),
    # case 2, pi/2 <= a < pi: (cos(2a - pi), -1)
    (math.pi / 2, (1.0, -1.0)),                 # boundary belongs to case 2
    (5 * math.pi / 8, (math.cos(math.pi / 4), -1.0)),
    (3 * math.pi / 4, (0.0, -1.0)),             # backing, turning the rear to the left
    # case 3, pi <= a < 3pi/2: (-1, -cos 2a)
    (math.pi, (-1.0, -1.0)),                    # straight backwards
    (9 * math.pi / 8, (-1.0, -math.cos(9 * math.pi / 4))),
    (5 * math.pi / 4, (-1.0, 0.0)),
    # case 4, 3pi/2 <= a < 2pi: (1, -cos(2a - pi))
    (3 * math.pi / 2, (1.0, -1.0)),             # turn right on the spot
    (7 * math.pi / 4, (1.0, 0.0)),              # pivot on the right wheel, turning right
    (15 * math.pi / 8, (1.0, -math.cos(15 * math.pi / 4 - math.pi))),
])
def test_four_cases(alpha, expected):
    assert speeds(alpha) == pytest.approx(expected, abs=1e-6)


def test_negative_angles_wrap_to_zero_two_pi():
    assert speeds(-math.pi / 4) == pytest.approx((1.0, 0.0), abs=1e-6)   # = 7 pi / 4
    assert speeds(-math.pi / 2) == pytest.approx((1.0, -1.0), abs=1e-6)  # = 3 pi / 2
    # atan2 of (x > 0, y = -tiny) is a tiny negative angle; + 2 pi rounds to 2 pi: straight.
    cmd = motor_control((1.0, -1e-300), V)
    assert (cmd.left, cmd.right) == pytest.approx((V, V))
    cmd = motor_control((1.0, -0.0), V)
    assert (cmd.left, cmd.right) == pytest.approx((V, V))


def test_just_below_the_boundaries():
    eps = 1e-9
    assert speeds(math.pi / 2 - eps) == pytest.approx((-1.0, 1.0), abs=1e-6)
    assert speeds(math.pi - eps) == pytest.approx((-1.0, -1.0), abs=1e-6)
    assert speeds(3 * math.pi / 2 - eps) == pytest.approx((-1.0, 1.0), abs=1e-6)
    assert speeds(2 * math.pi - eps) == pytest.approx((1.0, 1.0), abs=1e-6)


def test_magnitude_is_capped_at_one():
    assert speeds(0.0, 0.4) == pytest.approx((0.4, 0.4), abs=1e-6)
    assert speeds(0.0, 7.0) == pytest.approx((1.0, 1.0))
    assert speeds(math.pi / 4, 0.5) == pytest.approx((0.0, 0.5), abs=1e-6)
    cmd = motor_control((30.0, -40.0), V)
    assert max(abs(cmd.left), abs(cmd.right)) <= float(np.float32(V))   # v_max as float32


def test_zero_and_non_finite_vectors_stop():
    assert motor_control((0.0, 0.0), V) == WheelCommand.stop()
    assert motor_control(np.zeros(2), V) == WheelCommand.stop()
    assert motor_control((math.nan, 1.0), V) == WheelCommand.stop()


def test_result_is_float32_representable():
    cmd = motor_control((0.3, 0.2), V)
    for value in (cmd.left, cmd.right):
        assert isinstance(value, float)
        assert float(np.float32(value)) == value


def test_accepts_numpy_vectors():
    assert motor_control(np.array([0.0, 1.0]), V) == motor_control((0.0, 1.0), V)
