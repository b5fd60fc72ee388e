"""Readings: validation (its quick checks refuse exactly what the plain checks refuse, with the
same message) and the simulator's batch construction (the same readings as field by field)."""

import math

import numpy as np
import pytest

from sbot_core.controller.readings import (
    CAMERA_ANGLE_INCREMENT, CameraReading, InvalidReading, ProximityReading)


def plain_camera_check(cam: CameraReading) -> str | None:
    """The camera checks written out element by element: the message, None when valid."""
    try:
        cam.validate()   # the header checks; the array checks are redone below
    except InvalidReading as exc:
        message = str(exc)
        if 'ranges contain' not in message and 'colours contain' not in message:
            return message
    ranges = [float(r) for r in cam.ranges]
    if any(math.isnan(r) for r in ranges):
        return 'camera ranges contain NaN'
    if any(r < 0.0 for r in ranges):
        return 'camera ranges contain negative distances'
    if any(int(c) > 6 for c in cam.colours):
        return 'camera colours contain an unknown LedColour code'
    return None


def plain_proximity_check(prox: ProximityReading) -> str | None:
    if len(prox.angles) != len(prox.activations):
        return 'length'
    if len(prox.angles) == 0:
        return 'proximity has no sensors: collision avoidance would be blind'
    values = [float(a) for a in prox.activations]
    if not all(math.isfinite(v) for v in values + [float(b) for b in prox.angles]):
        return 'proximity contains NaN or infinite values'
    if any(v < 0.0 or v > 1.0 for v in values):
        return 'proximity activations outside [0, 1]'
    return None


def message(reading) -> str | None:
    try:
        reading.validate()
    except InvalidReading as exc:
        return 'length' if 'angles but' in str(exc) else str(exc)
    return None


BAD_RANGES = [math.nan, -0.1, -math.inf, math.inf, -0.0, 0.0]
BAD_VALUES = [math.nan, math.inf, -math.inf, -0.01, 1.01, 1.0, 0.0, -0.0, 3.4e38]


def test_camera_checks_refuse_exactly_what_the_plain_checks_refuse():
    rng = np.random.default_rng(1)
    for trial in range(3000):
        ranges = rng.uniform(0.0, 0.5, 360).astype(np.float32 if trial % 3 else np.float64)
        colours = rng.integers(0, 7, 360).astype(np.uint8)
        for _ in range(rng.integers(0, 3)):
            ranges[rng.integers(360)] = rng.choice(BAD_RANGES)
        if trial % 4 == 0:
            colours[rng.integers(360)] = rng.integers(0, 9)
        if trial % 5 == 0:
            colours = colours.astype(np.int16)     # not the message's type: numpy's checks
        cam = CameraReading(ranges, colours)
        assert message(cam) == plain_camera_check(cam), trial


@pytest.mark.parametrize('dtype', [np.float32, np.float64])
def test_proximity_checks_refuse_exactly_what_the_plain_checks_refuse(dtype):
    rng = np.random.default_rng(2)
    for trial in range(3000):
        count = 16 if trial % 10 else int(rng.integers(0, 20))
        angles = (np.arange(count) * (2 * math.pi / 16)).astype(dtype)
        activations = rng.uniform(0.0, 1.0, count).astype(dtype)
        if count:
            for _ in range(rng.integers(0, 3)):
                activations[rng.integers(count)] = rng.choice(BAD_VALUES)
            if trial % 5 == 0:
                angles[rng.integers(count)] = rng.choice([math.nan, math.inf, -math.inf,
                                                          float(np.finfo(dtype).max)])
        if trial % 17 == 0:
            activations = activations[:-1]
        prox = ProximityReading(angles, activations)
        assert message(prox) == plain_proximity_check(prox), trial


def test_huge_finite_float32_angles_are_valid():
    big = np.full(16, np.finfo(np.float32).max, dtype=np.float32)
    ProximityReading(big, np.zeros(16, np.float32)).validate()


def test_batch_rows_are_the_readings_built_field_by_field():
    rng = np.random.default_rng(3)
    ranges = rng.uniform(0.0, 0.5, (4, 360)).astype(np.float32)
    colours = rng.integers(0, 7, (4, 360)).astype(np.uint8)
    activations = rng.uniform(0.0, 1.0, (4, 16)).astype(np.float32)
    angles = np.arange(16, dtype=np.float32)
    cams = CameraReading.rows(ranges, colours, angle_min=0.25, range_max=0.5, step=7,
                              stamp_ns=700_000_000)
    proxs = ProximityReading.rows(angles, activations, step=7, stamp_ns=700_000_000)
    assert len(cams) == len(proxs) == 4
    for i, (cam, prox) in enumerate(zip(cams, proxs)):
        want = CameraReading(ranges[i], colours[i], 0.25, float(CAMERA_ANGLE_INCREMENT), 0.5, 7,
                             700_000_000)
        assert type(cam) is CameraReading and list(vars(cam)) == list(vars(want))
        for name, value in vars(want).items():
            got = getattr(cam, name)
            if isinstance(value, np.ndarray):
                assert got.dtype == value.dtype and np.array_equal(got, value)
                assert np.shares_memory(got, ranges if name == 'ranges' else colours)
            else:
                assert got == value and type(got) is type(value)
        want = ProximityReading(angles, activations[i], 7, 700_000_000)
        assert type(prox) is ProximityReading and list(vars(prox)) == list(vars(want))
        assert prox.angles is angles and np.array_equal(prox.activations, activations[i])
        assert (prox.step, prox.stamp_ns) == (7, 700_000_000)
        cam.validate()
        prox.validate()
    with pytest.raises(AttributeError):
        cams[0].step = 3            # still frozen
