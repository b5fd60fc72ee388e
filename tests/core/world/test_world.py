"""The pybullet world: kinematics, contacts, sensing, determinism, isolation
(docs/design.md#world)."""

from dataclasses import replace
import math

import numpy as np
import pybullet as p
import pytest

from sbot_core import colours as col
from sbot_core.experiments.trial_spec import PREY_CHAIN_LENGTHS, PREY_DISTANCES
from sbot_core.world.params import CameraNoise, ProximityModel, WorldParams
from sbot_core.world.placement import initial_placement
from sbot_core.controller.readings import CAMERA_ANGLE_INCREMENT, WheelCommand
from sbot_core.world.world import World

PARAMS = WorldParams()
NOISELESS = replace(PARAMS, camera_noise=CameraNoise(0.0, 0.0),
                    proximity=ProximityModel(noise_sigma=0.0))
CONTACT_TOLERANCE = 0.003   # [m] penetration allowed while bodies are pushed together


@pytest.fixture
def world():
    with World(PARAMS, robot_count=2, seed=1, prey_distance=0.0) as w:
        yield w


def park_far_apart(w: World) -> None:
    """Robots far from each other and from the nest, so that nothing touches."""
    for i in range(w.robot_count):
        w.set_pose(i, 1.0 + i, 1.0, 0.0)


def drive(w: World, steps: int) -> None:
    for _ in range(steps):
        w.step()


# Kinematics -----------------------------------------------------------------------------------

@pytest.mark.parametrize('speed', [0.075, 0.03, -0.05])
def test_equal_wheel_speeds_drive_straight_at_that_speed(world, speed):
    park_far_apart(world)
    world.set_pose(0, 1.0, 1.0, 0.6)
    start = world.poses()[0]
    world.set_wheel_speeds(0, WheelCommand(speed, speed))
    drive(world, 100)                                   # 10 s
    end = world.poses()[0]
    travelled = math.hypot(end[0] - start[0], end[1] - start[1])
    assert travelled == pytest.approx(abs(speed) * 10.0, rel=0.01)
    heading = math.atan2(end[1] - start[1], end[0] - start[0])
    expected = 0.6 if speed > 0 else 0.6 - math.pi
    assert heading == pytest.approx(expected, abs=1e-6)
    assert end[2] == pytest.approx(0.6, abs=1e-9)
    assert world.time == pytest.approx(10.0) and world.step_index == 100


@pytest.mark.parametrize('speed', [0.075, 0.02])
def test_opposite_wheel_speeds_turn_on_the_spot(world, speed):
    park_far_apart(world)
    world.set_pose(0, 1.0, 1.0, 0.0)
    world.set_wheel_speeds(0, WheelCommand(-speed, speed))
    omega = 2 * speed / PARAMS.axle_length
    steps = int(round(1.0 / PARAMS.t_control))          # 1 s: less than a half turn
    drive(world, steps)
    end = world.poses()[0]
    assert end[2] == pytest.approx(omega * 1.0, rel=0.02)
    assert math.hypot(end[0] - 1.0, end[1] - 1.0) < 1e-6
    # Clockwise with the wheels swapped.
    world.set_pose(0, 1.0, 1.0, 0.0)
    world.set_wheel_speeds(0, WheelCommand(speed, -speed))
    drive(world, steps)
    assert world.poses()[0, 2] == pytest.approx(-omega * 1.0, rel=0.02)


def test_arc_follows_the_differential_drive_model(world):
    park_far_apart(world)
    world.set_pose(0, 1.0, 1.0, 0.0)
    left, right = 0.03, 0.06
    world.set_wheel_speeds(0, WheelCommand(left, right))
    drive(world, 50)
    v, omega = (left + right) / 2, (right - left) / PARAMS.axle_length
    radius = v / omega
    x, y, yaw = world.poses()[0]
    assert yaw == pytest.approx(omega * 5.0)
    assert x == pytest.approx(1.0 + radius * math.sin(omega * 5.0), abs=1e-6)
    assert y == pytest.approx(1.0 + radius * (1 - math.cos(omega * 5.0)), abs=1e-6)


def test_commands_above_v_max_are_clipped(world):
    park_far_apart(world)
    world.set_pose(0, 1.0, 1.0, 0.0)
    world.set_wheel_speeds(0, WheelCommand(1.0, 5.0))
    assert world.wheel_speeds()[0].tolist() == [PARAMS.v_max, PARAMS.v_max]
    drive(world, 10)
    assert world.poses()[0, 0] == pytest.approx(1.0 + PARAMS.v_max * 1.0)
    world.set_wheel_speeds(1, WheelCommand(-1.0, 0.01))
    assert world.wheel_speeds()[1].tolist() == [-PARAMS.v_max, 0.01]


def test_commands_for_all_robots_at_once_equal_one_by_one():
    commands = [WheelCommand(0.1, -0.2), WheelCommand(0.075, -0.075),
                WheelCommand(float(np.float32(0.03)), -0.0)]
    leds = [col.BLUE, col.WHITE, col.RED]
    with World(PARAMS, robot_count=3, seed=2) as a, World(PARAMS, robot_count=3, seed=2) as b:
        a.set_all(commands)
        a.set_leds(leds)
        for i, (command, led) in enumerate(zip(commands, leds)):
            b.set_wheel_speeds(i, command)
            b.set_led(i, led)
        assert np.array_equal(a.wheel_speeds(), b.wheel_speeds())
        assert np.array_equal(np.signbit(a.wheel_speeds()), np.signbit(b.wheel_speeds()))
        assert np.array_equal(a.colours, b.colours)
        a.step(), b.step()
        assert np.array_equal(a.poses(), b.poses())
        for (cam_a, prox_a), (cam_b, prox_b) in zip(a.sense(), b.sense()):
            assert np.array_equal(cam_a.colours, cam_b.colours)
        with pytest.raises(ValueError, match='robot 1: wheel speeds must be finite'):
            a.set_all([WheelCommand(0.0, 0.0), WheelCommand(math.nan, 0.0),
                       WheelCommand(0.0, 0.0)])
        with pytest.raises(ValueError, match='robot 2: a robot shows one of'):
            a.set_leds([col.BLUE, col.BLUE, col.NEST])
        with pytest.raises(ValueError, match='2 commands for 3 robots'):
            a.set_all(commands[:2])
        with pytest.raises(ValueError, match='2 colours for 3 robots'):
            a.set_leds(leds[:2])


def test_bad_commands_are_refused(world):
    with pytest.raises(ValueError):
        world.set_wheel_speeds(0, WheelCommand(math.nan, 0.0))
    with pytest.raises(ValueError):
        world.set_wheel_speeds(0, WheelCommand(0.0, math.inf))
    with pytest.raises(IndexError):
        world.set_wheel_speeds(2, WheelCommand(0.0, 0.0))
    with pytest.raises(ValueError):
        world.set_all([WheelCommand(0.0, 0.0)])
    with pytest.raises(ValueError):
        world.set_led(0, col.NEST)


# Contacts -------------------------------------------------------------------------------------

def test_two_robots_driven_into_each_other_do_not_pass_through(world):
    world.set_pose(0, 0.6, 0.6, 0.0)
    world.set_pose(1, 1.0, 0.6, math.pi)
    world.set_all([WheelCommand(PARAMS.v_max, PARAMS.v_max)] * 2)
    distances = []
    for _ in range(150):
        world.step()
        a, b = world.poses()[:, :2]
        distances.append(math.dist(a, b))
    distances = np.array(distances)
    assert distances.min() >= 2 * PARAMS.r_sbot - CONTACT_TOLERANCE
    # They met and pushed for a while (frictionless discs may slide off each other later).
    assert (distances < 2 * PARAMS.r_sbot + 0.001).sum() > 20


def test_a_robot_driven_into_the_nest_does_not_pass_through(world):
    world.set_pose(1, 1.5, 1.5, 0.0)
    for start, yaw in (((0.6, 0.0), math.pi), ((0.0, -0.5), math.pi / 2),
                       ((0.4, 0.02), math.pi)):      # head-on, and slightly off-centre
        world.set_pose(0, *start, yaw)
        world.set_wheel_speeds(0, WheelCommand(PARAMS.v_max, PARAMS.v_max))
        closest = math.inf
        for _ in range(150):
            world.step()
            closest = min(closest, math.hypot(*world.poses()[0, :2]))
        assert closest >= PARAMS.r_nest + PARAMS.r_sbot - CONTACT_TOLERANCE
        assert closest < PARAMS.r_nest + PARAMS.r_sbot + 0.002


def test_a_crowd_pushing_into_the_nest_stays_apart():
    with World(PARAMS, robot_count=10, seed=5) as w:
        for i, (x, y, _) in enumerate(w.poses()):
            w.set_pose(i, x, y, math.atan2(-y, -x))         # everybody faces the nest
        w.set_all([WheelCommand(PARAMS.v_max, PARAMS.v_max)] * 10)
        for step in range(200):
            w.step()
            poses = w.poses()
            d = np.hypot(poses[:, None, 0] - poses[None, :, 0],
                         poses[:, None, 1] - poses[None, :, 1])
            d = d[np.triu_indices(10, 1)]
            assert d.min() >= 2 * PARAMS.r_sbot - CONTACT_TOLERANCE
            to_nest = np.hypot(poses[:, 0], poses[:, 1])
            assert to_nest.min() >= PARAMS.r_nest + PARAMS.r_sbot - CONTACT_TOLERANCE
            if step >= 100:
                # Pressed by the crowd for seconds, upright cylinders hold the nest's surface
                # (cylinders free to tip would let it sink in by about 0.5 mm).
                assert to_nest.min() >= PARAMS.r_nest + PARAMS.r_sbot - 1e-4
        # The bodies stay on the plane and upright.
        for body in w._robot_ids:
            (_, _, z), (qx, qy, _, _) = p.getBasePositionAndOrientation(
                body, physicsClientId=w._client)
            assert z == pytest.approx(PARAMS.sbot_height / 2) and qx == 0.0 and qy == 0.0


# Sensing --------------------------------------------------------------------------------------

def test_sense_returns_well_formed_readings_of_the_current_step():
    with World(PARAMS, robot_count=4, seed=2, prey_distance=1.8) as w:
        drive(w, 3)
        readings = w.sense()
        assert len(readings) == 4
        for camera, proximity in readings:
            camera.validate(float(CAMERA_ANGLE_INCREMENT))
            proximity.validate()
            assert camera.ranges.dtype == np.float32 and camera.ranges.shape == (360,)
            assert camera.colours.dtype == np.uint8 and camera.colours.shape == (360,)
            assert proximity.activations.dtype == np.float32
            assert proximity.angles.dtype == np.float32 and proximity.angles.shape == (16,)
            assert camera.step == proximity.step == 3
            assert camera.stamp_ns == proximity.stamp_ns == 300_000_000
            assert camera.range_max == PARAMS.d_camera and camera.angle_min == 0.0
        assert w.sense() is readings      # same state: the same readings, no new noise
        w.step()
        assert w.sense()[0][0].step == 4


def test_sensor_noise_comes_from_the_seeded_stream_camera_first():
    from sbot_core.world import camera, proximity
    from sbot_core.seeding import sensor_noise_rng
    with World(PARAMS, robot_count=5, seed=17, prey_distance=1.8) as w:
        rng = sensor_noise_rng(17)
        for _ in range(3):
            ranges, seen = camera.cast_all(w.poses(), w.colours, r_sbot=PARAMS.r_sbot,
                                           static_xyr=w.static_xyr,
                                           static_colours=w.static_colours,
                                           d_camera=PARAMS.d_camera)
            clean = proximity.activations_from_ranges(ranges, r_sbot=PARAMS.r_sbot,
                                                      model=PARAMS.proximity)
            camera.add_noise(ranges, seen, PARAMS.camera_noise, rng, PARAMS.d_camera)
            activations = proximity.add_noise(clean, PARAMS.proximity, rng)
            for i, (cam, prox) in enumerate(w.sense()):
                assert cam.ranges.tobytes() == ranges[i].astype(np.float32).tobytes()
                assert cam.colours.tobytes() == seen[i].tobytes()
                assert prox.activations.tobytes() == activations[i].tobytes()
            w.set_all([WheelCommand(0.05, 0.07)] * 5)
            w.step()


def test_robots_see_each_others_leds_and_the_nest():
    with World(NOISELESS, robot_count=2, seed=0) as w:
        w.set_pose(0, 0.3, 0.0, 0.0)
        w.set_pose(1, 0.6, 0.0, math.pi)
        w.set_led(1, col.RED)
        (cam0, _), (cam1, _) = w.sense()
        assert cam0.colours[0] == col.RED
        assert cam0.ranges[0] == pytest.approx(0.3 - PARAMS.r_sbot, abs=1e-6)
        assert cam0.colours[180] == col.NEST
        assert cam0.ranges[180] == pytest.approx(0.3 - PARAMS.r_nest, abs=1e-6)
        assert cam1.colours[0] == col.WHITE      # robots start WHITE
        w.set_led(1, col.BLUE)
        assert w.sense()[0][0].colours[0] == col.BLUE
        assert w.colours.tolist() == [col.WHITE, col.BLUE]


def test_proximity_in_the_world():
    with World(NOISELESS, robot_count=2, seed=0) as w:
        w.set_pose(0, 1.0, 1.0, math.pi / 2)
        w.set_pose(1, 1.0, 1.0 + 2 * PARAMS.r_sbot + 0.01, 0.0)    # 1 cm ahead of robot 0
        (_, prox0), (_, prox1) = w.sense()
        assert prox0.activations.argmax() == 0
        assert prox0.activations[0] == pytest.approx((1 - 0.01 / 0.05) ** 2, abs=1e-4)
        assert prox1.activations.argmax() == 12                     # robot 0 is to its right
        w.set_pose(1, 1.0, 2.0, 0.0)
        assert (w.sense()[0][1].activations == 0).all()


@pytest.mark.parametrize('prey_distance, members',
                         list(zip(PREY_DISTANCES, PREY_CHAIN_LENGTHS)))
def test_spec_chain_in_the_world_sees_the_prey_with_exactly_n_members(prey_distance, members):
    """Members d_chain from the previous body's surface, towards the prey
    (docs/design.md#geometry)."""
    for n, sees in ((members, True), (members - 1, False)):
        with World(NOISELESS, robot_count=n, seed=3, prey_distance=prey_distance) as w:
            ux, uy = np.array(w.prey) / prey_distance
            centre = NOISELESS.r_nest + 0.40
            for i in range(n):
                w.set_pose(i, centre * ux, centre * uy, math.atan2(uy, ux))
                w.set_led(i, (col.BLUE, col.GREEN, col.RED)[i % 3])
                centre += 0.40 + NOISELESS.r_sbot
            readings = w.sense()
            assert (readings[-1][0].colours == col.PREY).any() == sees
            assert not any((cam.colours == col.PREY).any() for cam, _ in readings[:-1])


# Determinism and isolation --------------------------------------------------------------------

def run_trial(seed: int, steps: int = 40, robots: int = 6, prey: float = 1.8,
              world: World | None = None) -> list[bytes]:
    """Poses and every reading of a short trial with scripted, colliding motion, as bytes."""
    own = world is None
    w = World(PARAMS, robot_count=robots, seed=seed, prey_distance=prey) if own else world
    trace = [w.poses().tobytes()]
    try:
        for k in range(steps):
            cmds = [WheelCommand(0.075, 0.075 * math.cos(0.1 * k + i)) for i in range(robots)]
            w.set_all(cmds)
            for camera, proximity in w.sense():
                trace += [camera.ranges.tobytes(), camera.colours.tobytes(),
                          proximity.activations.tobytes()]
            w.step()
            trace.append(w.poses().tobytes())
    finally:
        if own:
            w.close()
    return trace


def test_same_seed_same_trial_bitwise():
    assert run_trial(11) == run_trial(11)


def test_different_seed_different_trial():
    a, b = run_trial(11, steps=2), run_trial(12, steps=2)
    assert a[0] != b[0]
    assert a[1:4] != b[1:4]


def test_the_world_starts_from_the_seeded_placement():
    with World(PARAMS, robot_count=10, seed=21, prey_distance=2.7) as w:
        placement = initial_placement(PARAMS, 10, 21, 2.7)
        np.testing.assert_allclose(w.poses(), placement.poses, atol=1e-12)
        assert w.prey == placement.prey and w.nest == (0.0, 0.0)
        assert (w.colours == col.WHITE).all()


def test_reset_repeats_a_fresh_world_bitwise():
    fresh = run_trial(4)
    with World(PARAMS, robot_count=3, seed=99, prey_distance=0.0) as w:
        run_trial(0, world=w, robots=3, prey=0.0)          # some history to forget
        w.reset(seed=4, robot_count=6, prey_distance=1.8)
        assert w.step_index == 0 and w.time == 0.0
        assert run_trial(4, world=w) == fresh


def test_a_failed_reset_leaves_the_world_as_it_was():
    with World(PARAMS, robot_count=3, seed=8) as w:
        before = w.poses()
        with pytest.raises(ValueError, match='could not place'):
            w.reset(robot_count=500)
        assert w.robot_count == 3 and w.poses().tobytes() == before.tobytes()
        w.step()
        assert len(w.sense()) == 3


def test_worlds_in_one_process_do_not_interfere():
    alone_a, alone_b = run_trial(5, steps=20), run_trial(6, steps=20, robots=4, prey=0.0)
    a = World(PARAMS, robot_count=6, seed=5, prey_distance=1.8)
    b = World(PARAMS, robot_count=4, seed=6, prey_distance=0.0)
    try:
        trace_a, trace_b = [a.poses().tobytes()], [b.poses().tobytes()]
        for k in range(20):       # interleaved, exactly as run_trial drives each
            for w, trace, n in ((a, trace_a, 6), (b, trace_b, 4)):
                w.set_all([WheelCommand(0.075, 0.075 * math.cos(0.1 * k + i)) for i in range(n)])
                for camera, proximity in w.sense():
                    trace += [camera.ranges.tobytes(), camera.colours.tobytes(),
                              proximity.activations.tobytes()]
            for w, trace in ((a, trace_a), (b, trace_b)):
                w.step()
                trace.append(w.poses().tobytes())
        assert trace_a == alone_a and trace_b == alone_b
    finally:
        a.close()
        b.close()


def test_close_and_context_manager():
    with World(PARAMS, robot_count=1, seed=0) as w:
        client = w._client
        assert p.isConnected(physicsClientId=client)
    assert not p.isConnected(physicsClientId=client)
    w.close()                                  # closing twice is harmless


def test_the_proximity_range_must_be_within_the_camera_range():
    with pytest.raises(ValueError):
        World(replace(PARAMS, d_camera=0.1), robot_count=1, seed=0)
