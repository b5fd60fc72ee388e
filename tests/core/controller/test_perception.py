"""Perceived objects from camera scans: runs, wrap-around, occlusion, width
(docs/design.md#geometry)."""

import math

import numpy as np
import pytest

from sbot_core import colours as C
from sbot_core.controller.perception import (
    closest, normalise_angle, perceive, perceive_reference, Perception, PerceivedObject)
from sbot_core.controller.readings import CAMERA_ANGLE_INCREMENT, CameraReading, ProximityReading

from helpers.readings import painted_scan

DEG = math.pi / 180.0


scan = painted_scan


def test_empty_scan_has_no_objects():
    assert perceive(scan()) == []


def test_single_run_distance_bearing_width():
    objs = perceive(scan((40, 11, C.BLUE, 0.3)))
    assert len(objs) == 1
    o = objs[0]
    assert o.colour == C.BLUE and o.width == 11
    assert o.distance == pytest.approx(0.3)
    assert o.bearing == pytest.approx(45 * DEG)   # centre of 40..50


def test_even_width_centre_is_between_bearings():
    (o,) = perceive(scan((10, 4, C.RED, 0.2)))   # 10, 11, 12, 13
    assert o.bearing == pytest.approx(11.5 * DEG)


def test_distance_is_smallest_range_of_run():
    cam = scan((100, 9, C.GREEN, 0.4))
    cam.ranges[104] = 0.33   # the nearest point of a round body is at its centre bearing
    cam.ranges[100] = 0.45
    (o,) = perceive(cam)
    assert o.distance == pytest.approx(0.33)
    assert o.bearing == pytest.approx(104 * DEG)


def test_single_bearing_runs():
    objs = perceive(scan((0, 1, C.WHITE, 0.2), (1, 1, C.RED, 0.25), (180, 1, C.PREY, 0.4)))
    assert [(o.colour, o.width) for o in objs] == [(C.WHITE, 1), (C.RED, 1), (C.PREY, 1)]
    assert objs[0].bearing == pytest.approx(0.0)
    assert objs[1].bearing == pytest.approx(1 * DEG)
    assert objs[2].bearing == pytest.approx(math.pi)   # 180 degrees is +pi, not -pi


def test_run_wrapping_around_bearing_zero_is_one_object():
    objs = perceive(scan((355, 11, C.NEST, 0.2)))      # 355..359, 0..5
    assert len(objs) == 1
    assert objs[0].width == 11
    assert objs[0].bearing == pytest.approx(0.0, abs=1e-9)


def test_wrapping_run_min_range_on_both_sides_of_zero():
    cam = scan((350, 20, C.BLUE, 0.4), (100, 5, C.WHITE, 0.3))
    cam.ranges[3] = 0.21
    objs = {o.colour: o for o in perceive(cam)}
    assert objs[C.BLUE].distance == pytest.approx(0.21)
    assert objs[C.BLUE].width == 20
    assert objs[C.BLUE].bearing == pytest.approx(-0.5 * DEG)   # centre index 359.5
    cam = scan((350, 20, C.BLUE, 0.4))
    cam.ranges[352] = 0.22
    assert perceive(cam)[0].distance == pytest.approx(0.22)


def test_runs_touching_at_359_and_0_with_different_colours_are_two_objects():
    objs = perceive(scan((357, 3, C.RED, 0.3), (0, 3, C.GREEN, 0.3)))
    assert sorted((o.colour, o.width) for o in objs) == [(C.GREEN, 3), (C.RED, 3)]
    bearings = {o.colour: o.bearing for o in objs}
    assert bearings[C.RED] == pytest.approx(-2 * DEG)
    assert bearings[C.GREEN] == pytest.approx(1 * DEG)


def test_occluding_run_splits_a_body_into_two_objects():
    # A WHITE robot in front of a BLUE one: BLUE visible on both sides of the WHITE run.
    objs = perceive(scan((80, 21, C.BLUE, 0.45), (87, 7, C.WHITE, 0.2)))
    assert [(o.colour, o.width) for o in objs] == [(C.BLUE, 7), (C.WHITE, 7), (C.BLUE, 7)]
    assert objs[1].bearing == pytest.approx(90 * DEG)
    # Fully shadowed: no BLUE at all.
    objs = perceive(scan((85, 5, C.BLUE, 0.45), (80, 15, C.WHITE, 0.2)))
    assert [o.colour for o in objs] == [C.WHITE]


def test_adjacent_same_colour_bodies_are_one_object():
    # Two touching GREEN runs at different ranges cannot be told apart: one object, nearest d.
    objs = perceive(scan((10, 5, C.GREEN, 0.3), (15, 5, C.GREEN, 0.4)))
    assert len(objs) == 1 and objs[0].width == 10
    assert objs[0].distance == pytest.approx(0.3)


def test_full_ring_of_one_colour():
    cam = scan((0, 360, C.NEST, 0.1))
    cam.ranges[270] = 0.05
    (o,) = perceive(cam)
    assert o.colour == C.NEST and o.width == 360
    assert o.distance == pytest.approx(0.05)
    assert o.bearing == pytest.approx(-90 * DEG)


def test_angle_min_offsets_bearings():
    (o,) = perceive(scan((0, 1, C.RED, 0.3), angle_min=-math.pi))
    assert o.bearing == pytest.approx(math.pi)   # -pi normalised to +pi
    (o,) = perceive(scan((90, 1, C.RED, 0.3), angle_min=-math.pi))
    assert o.bearing == pytest.approx(-90 * DEG)


def test_bearings_always_in_half_open_interval():
    rng = np.random.default_rng(3)
    for _ in range(200):
        cols = rng.integers(0, 7, 360).astype(np.uint8)
        cam = CameraReading(rng.uniform(0.05, 0.5, 360).astype(np.float32), cols,
                            angle_min=float(rng.uniform(-4, 4)))
        objs = perceive(cam)
        assert all(-math.pi < o.bearing <= math.pi for o in objs)
        assert sum(o.width for o in objs) == int((cols != C.NONE).sum())


def test_matches_a_plain_python_reference():
    rng = np.random.default_rng(5)
    for _ in range(100):
        cols = np.repeat(rng.integers(0, 7, 40), rng.integers(1, 20, 40))[:360]
        cols = np.resize(cols, 360).astype(np.uint8)
        cols = np.roll(cols, rng.integers(360))
        ranges = rng.uniform(0.05, 0.5, 360).astype(np.float32)
        cam = CameraReading(ranges, cols)
        got, want = sorted(perceive(cam)), sorted(_reference(cam))
        assert [o[:2] + o[3:] for o in got] == [o[:2] + o[3:] for o in want]
        assert [o.bearing for o in got] == pytest.approx([o.bearing for o in want], abs=1e-6)


def _reference(cam: CameraReading) -> list[PerceivedObject]:
    n = len(cam.colours)
    cols = [int(c) for c in cam.colours]
    if len(set(cols)) == 1:
        return perceive(cam)   # the all-one-colour case is tested separately
    first = next(k for k in range(n) if cols[k] != cols[k - 1])
    out = []
    k = first
    while True:
        j = k
        while cols[(j + 1) % n] == cols[k] and (j + 1) % n != first:
            j += 1
        idx = [i % n for i in range(k, j + 1)]
        if cols[k] != C.NONE:
            centre = k + (len(idx) - 1) / 2
            out.append(PerceivedObject(cols[k], float(min(cam.ranges[i] for i in idx)),
                                       normalise_angle(centre * cam.angle_increment), len(idx)))
        k = (j + 1) % n
        if k == first:
            return out


def test_normalise_angle():
    assert normalise_angle(math.pi) == math.pi
    assert normalise_angle(-math.pi) == math.pi
    assert normalise_angle(3 * math.pi / 2) == pytest.approx(-math.pi / 2)
    assert normalise_angle(-1e-20) == -1e-20   # exact, no rounding to 0
    assert normalise_angle(2 * math.pi) == pytest.approx(0.0)


def test_perception_helpers():
    cam = scan((0, 5, C.NEST, 0.3), (40, 5, C.BLUE, 0.35), (90, 5, C.BLUE, 0.2),
               (150, 5, C.WHITE, 0.1), (200, 5, C.PREY, 0.4), (250, 5, C.RED, 0.45))
    prox = ProximityReading(np.zeros(16, np.float32), np.zeros(16, np.float32))
    p = Perception.from_readings(cam, prox)
    assert [o.colour for o in p.members()] == [C.NEST, C.BLUE, C.BLUE, C.RED]
    assert [o.colour for o in p.robots()] == [C.BLUE, C.BLUE, C.WHITE, C.RED]
    assert p.closest(C.BLUE).distance == pytest.approx(0.2)
    assert p.closest(C.GREEN) is None
    assert p.sees(C.PREY) and not p.sees(C.GREEN)
    assert p.colours_seen() == {C.NEST, C.BLUE, C.WHITE, C.PREY, C.RED}
    assert closest([]) is None
    assert p.prox_activations.dtype == np.float64


def test_uses_the_reading_increment():
    cam = scan((10, 1, C.RED, 0.3))
    assert cam.angle_increment == pytest.approx(float(CAMERA_ANGLE_INCREMENT))
    assert perceive(cam)[0].bearing == pytest.approx(10 * float(CAMERA_ANGLE_INCREMENT))


def test_the_perception_queries_equal_their_definitions_over_the_objects():
    rng = np.random.default_rng(8)
    for _ in range(300):
        objects = tuple(PerceivedObject(int(rng.integers(0, 7)), float(rng.choice([0.2, 0.3,
                                                                                   0.3, 0.45])),
                                        float(rng.uniform(-3, 3)), int(rng.integers(1, 9)))
                        for _ in range(rng.integers(0, 8)))
        p = Perception(objects)
        assert p.members() == p.of_colour(*C.MEMBER_COLOURS)
        assert p.colours_seen() == {o.colour for o in objects}
        for colour in range(8):
            # the first of the nearest in scan order, as min() over the colour's objects
            assert p.closest(colour) is closest(p.of_colour(colour))
            assert p.sees(colour) == any(o.colour == colour for o in objects)


@pytest.mark.parametrize('dtype', [np.float32, np.float64])
def test_the_compiled_runs_give_exactly_the_numpy_reference(dtype):
    rng = np.random.default_rng(11)
    for trial in range(2000):
        widths = rng.integers(1, rng.choice([3, 20, 200]), 60)
        cols = np.resize(np.repeat(rng.integers(0, 7, 60), widths), 360).astype(np.uint8)
        cols = np.roll(cols, rng.integers(360))
        if trial % 50 == 0:
            cols[:] = rng.integers(0, 7)        # one colour all around (or nothing)
        ranges = rng.uniform(0.0, 0.5, 360).astype(dtype)
        ranges[cols == C.NONE] = np.inf
        cam = CameraReading(ranges, cols, angle_min=float(rng.choice([0.0, -3.2, 2.5])))
        assert perceive(cam) == perceive_reference(cam), trial


def test_other_array_types_take_the_reference_path():
    cols = np.array([0, 1, 1, 0, 5, 5, 5, 0] * 45)
    ranges = np.linspace(0.1, 0.4, 360)
    as_message = CameraReading(ranges.astype(np.float32), cols.astype(np.uint8))
    for other in (CameraReading(list(ranges.astype(np.float32)), list(cols)),
                  CameraReading(ranges.astype(np.float32), cols.astype(np.int64)),
                  CameraReading(ranges.astype(np.float32)[::-1][::-1], cols.astype(np.uint8))):
        assert perceive(other) == perceive(as_message)
