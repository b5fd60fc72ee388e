"""Behaviour vectors (source eq. 3.1-3.12, sign of adjust distance: docs/design.md#deviations)."""

import math

import numpy as np
import pytest

from sbot_core.controller.behaviours import (
    ZERO, adjust_angle, adjust_distance, adjust_distance_lost, avoid_collisions, merge,
    move_perpendicular, weighted_sum)
from sbot_core.controller.motor import motor_control

D_CAMERA = 0.5
S2 = math.sqrt(0.5)


def approx(v, abs_=1e-12):
    return pytest.approx(tuple(v), abs=abs_)


@pytest.mark.parametrize('d, alpha, d_desired, expected', [
    (0.40, 0.0, 0.15, (0.5, 0.0)),                  # too far, object ahead: pulled forwards
    (0.05, 0.0, 0.15, (-0.2, 0.0)),                 # too near: pushed backwards
    (0.15, 1.0, 0.15, (0.0, 0.0)),                  # at the desired distance: nothing
    (0.40, math.pi / 2, 0.15, (0.0, 0.5)),          # object to the left, too far: go left
    (0.10, -math.pi / 2, 0.40, (0.0, 0.6)),         # object to the right, too near: go left
    (0.30, 3 * math.pi / 4, 0.40, (0.2 * S2, -0.2 * S2)),   # behind-left, too near
])
def test_adjust_distance_attracts_when_far_repels_when_near(d, alpha, d_desired, expected):
    assert adjust_distance(d, alpha, d_desired, D_CAMERA) == approx(expected)


def test_adjust_distance_lost_sums_every_robot():
    robots = [(0.30, 0.0), (0.05, math.pi / 2), (0.10, 2.0)]
    # (0.3-0.1)/0.5 = 0.4 ahead; (0.05-0.1)/0.5 = -0.1 towards the left, i.e. to the right; 0.
    assert adjust_distance_lost(robots, 0.10, D_CAMERA) == approx((0.4, -0.1))
    assert adjust_distance_lost([], 0.10, D_CAMERA) == ZERO
    assert adjust_distance_lost(iter(robots[:1]), 0.10, D_CAMERA) == approx((0.4, 0.0))


@pytest.mark.parametrize('alpha, expected', [
    (0.0, (0.0, 1.0)),               # object ahead: go left
    (math.pi / 2, (-1.0, 0.0)),      # object left: go backwards
    (math.pi, (0.0, -1.0)),          # object behind: go right
    (-math.pi / 2, (1.0, 0.0)),      # object right: go forwards
    (math.pi / 4, (-S2, S2)),
])
def test_move_perpendicular(alpha, expected):
    assert move_perpendicular(alpha) == approx(expected)


def _world_step(pose, left, right, dt=0.1, axle=0.10):
    x, y, yaw = pose
    v, w = 0.5 * (left + right), (right - left) / axle
    return (x + v * math.cos(yaw) * dt, y + v * math.sin(yaw) * dt, yaw + w * dt)


@pytest.mark.parametrize('start', [(-0.30, 0.0, 0.3), (0.0, 0.25, 2.5), (0.2, -0.2, -1.0)])
def test_explorer_circles_a_member_clockwise(start):
    """Adjust distance + move perpendicular (3.4 without collisions) around a member at the
    origin, through the motor function and differential-drive kinematics: the explorer must
    travel clockwise (polar angle decreasing) on a steady orbit. The orbit lies somewhat
    outside d_expl (about 0.2 m): on a circle F_res must point a little inwards to turn the
    robot, which adjust distance only gives when d > d_expl."""
    r_member, d_expl = 0.059, 0.15
    pose = start
    angles = []
    distances = []
    for _ in range(1500):
        x, y, yaw = pose
        d = math.hypot(x, y) - r_member
        alpha = math.atan2(-y, -x) - yaw          # bearing of the member in the robot frame
        f = weighted_sum((5.0, adjust_distance(d, alpha, d_expl, D_CAMERA)),
                         (1.0, move_perpendicular(alpha)))
        cmd = motor_control(f, 0.075)
        pose = _world_step(pose, cmd.left, cmd.right)
        angles.append(math.atan2(pose[1], pose[0]))
        distances.append(d)
    turned = np.unwrap(angles)
    assert turned[-1] - turned[500] < -2 * math.pi   # more than a full turn, clockwise
    assert np.all(np.diff(turned[500:]) < 0)
    assert d_expl < np.mean(distances[500:]) < d_expl + 0.06
    assert np.ptp(distances[500:]) < 0.01


def test_avoid_collisions_repels_from_activated_sensors():
    angles = np.arange(16) * (2 * math.pi / 16)
    act = np.zeros(16)
    assert avoid_collisions(angles, act) == ZERO
    act[0] = 0.5                                     # something ahead
    assert avoid_collisions(angles, act) == approx((-0.5, 0.0))
    act[4] = 1.0                                     # and something touching on the left
    assert avoid_collisions(angles, act) == approx((-0.5, -1.0))
    act[:] = 0.3                                     # uniformly surrounded: cancels out
    assert avoid_collisions(angles, act) == approx((0.0, 0.0), abs_=1e-12)
    act = np.zeros(16)
    act[2] = 0.8                                     # front-left at 45 degrees
    assert avoid_collisions(angles, act) == approx((-0.8 * S2, -0.8 * S2))
    assert avoid_collisions(angles.astype(np.float32), act.astype(np.float32)) == approx(
        (-0.8 * S2, -0.8 * S2), abs_=1e-6)


@pytest.mark.parametrize('a1, a2, expected', [
    (math.pi, 0.0, (0.0, 0.0)),                      # straight chain: no correction
    (math.pi, math.pi / 2, (-1.0, 1.0)),             # kinked: move between the two
    (0.0, 0.0, (2.0, 0.0)),
    (3 * math.pi / 4, -3 * math.pi / 4, (-2 * S2, 0.0)),
])
def test_adjust_angle(a1, a2, expected):
    assert adjust_angle(a1, a2) == approx(expected)


@pytest.mark.parametrize('d, alpha, expected', [
    (0.10, 0.0, (0.8, 0.0)),                         # attraction, stronger when close
    (0.40, 0.0, (0.2, 0.0)),
    (0.50, 1.0, (0.0, 0.0)),
    (0.25, -math.pi / 2, (0.0, -0.5)),
])
def test_merge_attracts(d, alpha, expected):
    assert merge(d, alpha, D_CAMERA) == approx(expected)


def test_weighted_sum():
    assert weighted_sum() == ZERO
    assert weighted_sum((5.0, (1.0, 2.0)), (0.5, (-2.0, 4.0))) == approx((4.0, 12.0))
