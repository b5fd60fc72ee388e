"""The 16 proximity sensors: response curve, direction, cones, noise, both evaluation paths."""

from dataclasses import replace
import math

import numpy as np
import pytest

from sbot_core.world.camera import cast_all
from sbot_core.world.params import ProximityModel
from sbot_core.world.proximity import (
    activation, activations_from_ranges, add_noise, sense_all, sense_from_ranges, sensor_angles)

R = 0.059
EXACT = ProximityModel(noise_sigma=0.0)
NEST = np.array([[0.0, 0.0, 0.12]])


def fast(poses, statics=None, model=EXACT, rng=None):
    """The World's path: exact camera rays, then the cones' smallest gap."""
    poses = np.asarray(poses, dtype=float).reshape(-1, 3)
    kinds = None if statics is None else np.full(len(statics), 5, dtype=np.uint8)
    ranges, _ = cast_all(poses, np.full(len(poses), 4, dtype=np.uint8), r_sbot=R,
                         static_xyr=statics, static_colours=kinds, d_camera=0.5)
    return sense_from_ranges(ranges, r_sbot=R, model=model, rng=rng)


def exact(poses, statics=None, model=EXACT, rng=None):
    return sense_all(np.asarray(poses, dtype=float).reshape(-1, 3), r_sbot=R, static_xyr=statics,
                     model=model, rng=rng)


PATHS = [fast, exact]


def test_sensor_angles():
    angles = sensor_angles()
    assert angles.dtype == np.float32 and angles.shape == (16,)
    np.testing.assert_allclose(angles, np.arange(16) * 2 * math.pi / 16, rtol=1e-6)
    assert angles[0] == 0.0


def test_response_curve():
    gaps = np.linspace(-0.01, 0.08, 91)
    a = activation(gaps, 0.05)
    assert (np.diff(a) <= 0).all()                       # monotone
    assert (a[gaps <= 0] == 1.0).all()                   # 1 when touching
    assert (a[gaps >= 0.05] == 0.0).all()                # 0 beyond range
    assert activation(0.025, 0.05) == pytest.approx(0.25)


@pytest.mark.parametrize('path', PATHS)
def test_activation_versus_distance(path):
    gaps = np.linspace(0.0, 0.07, 36)
    values = []
    for gap in gaps:
        a = path([(0, 0, 0), (2 * R + gap, 0, math.pi)])
        values.append(a[0, 0])
        # Symmetric set-up: the other robot's rear sensor sees the same.
        assert a[1, 0] == pytest.approx(a[0, 0], abs=1e-6)
    values = np.array(values)
    assert values.dtype == np.float32
    assert (np.diff(values) <= 0).all()
    assert values[0] == 1.0
    assert (values[gaps > 0.05 + 1e-9] == 0.0).all()
    assert values[np.isclose(gaps, 0.05)] == pytest.approx(0.0, abs=1e-12)
    assert (values[gaps < 0.049] > 0.0).all()
    np.testing.assert_allclose(values, activation(gaps, 0.05), atol=1e-6)


@pytest.mark.parametrize('path', PATHS)
@pytest.mark.parametrize('sensor', [0, 3, 8, 13])
def test_the_sensor_facing_the_body_responds(path, sensor):
    yaw = 0.7
    a = yaw + sensor * 2 * math.pi / 16
    other = ((2 * R + 0.01) * math.cos(a), (2 * R + 0.01) * math.sin(a), 0.0)
    values = path([(0, 0, yaw), other])[0]
    assert values.argmax() == sensor
    # The fast path samples the cone at the camera's bearings, 1 degree apart.
    tolerance = 1e-6 if path is exact else 1e-3
    assert values[sensor] == pytest.approx(activation(0.01, 0.05), abs=tolerance)
    # Sensors facing away see nothing.
    opposite = [(sensor + k) % 16 for k in range(4, 13)]
    assert (values[opposite] == 0.0).all()


@pytest.mark.parametrize('path', PATHS)
def test_nest_contact(path):
    values = path([(0.12 + R, 0.0, math.pi)], NEST)[0]
    assert values[0] == pytest.approx(1.0)
    values = path([(0.12 + R + 0.06, 0.0, math.pi)], NEST)[0]
    assert (values == 0.0).all()


@pytest.mark.parametrize('path', PATHS)
def test_own_body_is_never_sensed(path):
    assert (path([(0.3, 0.4, 1.0)]) == 0.0).all()


def test_a_body_between_two_cones_is_seen_by_the_edge_rays():
    # A robot at 11.25 deg (the border of cones 0 and 1) is seen equally by both.
    a = math.pi / 16
    values = exact([(0, 0, 0), ((2 * R + 0.01) * math.cos(a), (2 * R + 0.01) * math.sin(a), 0)])
    assert values[0, 0] == pytest.approx(values[0, 1], abs=1e-6)
    assert values[0, 0] == pytest.approx(activation(0.01, 0.05), abs=1e-6)
    # A narrow cone misses a body outside it.
    narrow = replace(EXACT, half_aperture=math.radians(2))
    off = math.radians(30)
    values = exact([(0, 0, 0), (0.2 * math.cos(off), 0.2 * math.sin(off), 0)], model=narrow)
    assert (values == 0).all()


def test_fast_path_matches_the_exact_cones():
    rng = np.random.default_rng(4)
    worst = 0.0
    for _ in range(20):
        poses = [(0.0, 0.0, rng.uniform(-math.pi, math.pi))]
        while len(poses) < 5:
            d = rng.uniform(2 * R, 2 * R + 0.06)
            a = rng.uniform(-math.pi, math.pi)
            x, y = d * math.cos(a), d * math.sin(a)
            if all(math.hypot(x - px, y - py) >= 2 * R for px, py, _ in poses):
                poses.append((x, y, 0.0))
        diff = np.abs(fast(poses)[0] - exact(poses)[0])
        worst = max(worst, diff.max())
    assert worst < 0.05     # the 1 degree sampling of the cones costs at most this


def test_zero_noise_is_exact_and_draws_nothing():
    rng = np.random.default_rng(1)
    state = rng.bit_generator.state
    values = fast([(0, 0, 0), (2 * R + 0.02, 0, 0)], rng=rng)
    assert rng.bit_generator.state == state
    assert values[0, 0] == pytest.approx(activation(0.02, 0.05), abs=1e-6)


def test_noise_statistics():
    clean = np.full((200, 16), 0.5)
    model = ProximityModel(noise_sigma=0.05)
    noisy = add_noise(clean, model, np.random.default_rng(2))
    assert noisy.dtype == np.float32
    assert (noisy - 0.5).std() == pytest.approx(0.05, rel=0.1)
    assert abs((noisy - 0.5).mean()) < 0.005
    # Clipped to [0, 1] at both ends.
    ends = add_noise(np.vstack([np.zeros(16), np.ones(16)]), model, np.random.default_rng(3))
    assert ends.min() >= 0.0 and ends.max() <= 1.0
    assert (ends[0] > 0).any() and (ends[1] < 1).any()
    with pytest.raises(ValueError):
        add_noise(clean, model, None)


def test_noisy_sense_paths_are_deterministic():
    poses = [(0, 0, 0), (2 * R + 0.02, 0, 0)]
    model = ProximityModel()
    a = fast(poses, model=model, rng=np.random.default_rng(8))
    b = fast(poses, model=model, rng=np.random.default_rng(8))
    assert a.tobytes() == b.tobytes()
    c = exact(poses, model=model, rng=np.random.default_rng(8))
    assert c.shape == a.shape and c.dtype == np.float32


def test_activations_from_ranges_reads_the_cones():
    ranges = np.full((1, 360), np.inf)
    ranges[0, 45] = R + 0.01          # bearing 45 deg lies in sensor 2's cone (33.75..56.25)
    values = activations_from_ranges(ranges, r_sbot=R, model=EXACT)[0]
    assert np.flatnonzero(values).tolist() == [2]
    assert values[2] == pytest.approx(activation(0.01, 0.05))


@pytest.mark.parametrize('count, half_aperture, n_bearings', [
    (16, math.pi / 16, 360), (8, math.pi / 8, 360), (16, math.pi / 16, 720),   # arcs: reduceat
    (16, math.pi / 8, 360), (12, math.pi / 12, 360), (16, 0.001, 360)])        # others: gather
def test_both_ways_of_finding_each_cones_nearest_ray_agree_bitwise(count, half_aperture,
                                                                   n_bearings):
    from sbot_core.world.proximity import _cone_bearings
    model = ProximityModel(count=count, half_aperture=half_aperture, noise_sigma=0.0)
    table = _cone_bearings(count, half_aperture, n_bearings)
    rng = np.random.default_rng(4)
    for trial in range(200):
        ranges = rng.uniform(0.0, 0.6, (int(rng.integers(1, 12)), n_bearings))
        ranges[rng.random(ranges.shape) < 0.7] = np.inf
        ranges[rng.random(ranges.shape) < 0.01] = 0.0
        gathered = activation(np.take(ranges, table, axis=1).min(axis=2) - R, model.range)
        got = activations_from_ranges(ranges, r_sbot=R, model=model)
        assert got.shape == gathered.shape and np.array_equal(got, gathered), trial
