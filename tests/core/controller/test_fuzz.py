"""Property-based fuzzing of the controller over arbitrary readings (hypothesis).

Whatever a driver, a bag replay or a stray publisher sends, the core's perception and control
step never raise, always answer wheel speeds within v_max (as float32), refuse exactly what
the readings' `validate` refuses (stopping the wheels), and compute the Python reference's
answer bit for bit.
The camera model takes arbitrary poses too: it refuses what is not finite. The examples are
derived from the test's name (derandomize), so a run is repeatable.
"""

import math
import struct

from hypothesis import given, HealthCheck, settings, strategies as st
from hypothesis.extra import numpy as hnp
import numpy as np
import pytest

from sbot_core import colours as C
from sbot_core.controller.controller import Controller
from sbot_core.controller.params import ControllerParams, STRATEGIES
from sbot_core.controller.perception import Perception
from sbot_core.controller.readings import CAMERA_ANGLE_INCREMENT, CameraReading, \
    InvalidReading, ProximityReading
from sbot_core.controller.states import State
from sbot_core.controller.transitions import ControllerState
from sbot_core.world import camera

pytestmark = pytest.mark.slow

FUZZ = settings(max_examples=250, deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
ANY_FLOAT = st.floats(allow_nan=True, allow_infinity=True, width=32)
RANGE = st.one_of(st.floats(0.0, 0.5, width=32), st.just(math.inf), st.just(0.0), ANY_FLOAT)
INCREMENT = float(CAMERA_ANGLE_INCREMENT)


def _in(dtype, value: float):
    """value as dtype (a float32 beyond float16's range is infinite there: no warning)."""
    with np.errstate(over='ignore'):
        return dtype(value)


@st.composite
def scans(draw) -> CameraReading:
    """Mostly well-formed 360-bearing scans of painted runs (so that objects appear), with any
    field broken now and then: lengths, element types, NaN, negative ranges, unknown colours,
    angles."""
    n = draw(st.sampled_from([360] * 8 + [0, 1, 359, 361]))
    dtype = draw(st.sampled_from([np.float32] * 4 + [np.float64, np.float16]))
    ranges = np.full(n, np.inf, dtype=dtype)
    cols = np.zeros(n, dtype=np.uint8)
    for _ in range(draw(st.integers(0, 6)) if n else 0):
        start, width = draw(st.integers(0, n - 1)), draw(st.integers(1, n))
        idx = np.arange(start, start + width) % n
        cols[idx] = draw(st.integers(0, 6))
        ranges[idx] = _in(dtype, draw(RANGE))
    if n and draw(st.booleans()):
        k = draw(st.integers(0, n - 1))
        ranges[k] = _in(dtype, draw(ANY_FLOAT))
        cols[k] = draw(st.integers(0, 255))
    colour_count = n + draw(st.sampled_from([0] * 9 + [-1, 1])) if n else 0
    cols = np.resize(cols, max(colour_count, 0)).astype(np.uint8)
    angle_min = draw(st.one_of(st.floats(-4.0, 4.0), ANY_FLOAT))
    increment = draw(st.sampled_from([INCREMENT] * 6 + [INCREMENT * (1 + 5e-5), 0.5, math.nan,
                                                        -INCREMENT]))
    range_max = draw(st.sampled_from([0.5] * 6 + [0.0, -1.0, math.inf, math.nan]))
    return CameraReading(ranges, cols, angle_min=angle_min, angle_increment=increment,
                         range_max=range_max)


@st.composite
def proximities(draw) -> ProximityReading:
    m = draw(st.sampled_from([16] * 6 + [0, 1, 8, 80]))
    dtype = draw(st.sampled_from([np.float32] * 4 + [np.float64]))
    angles = (np.arange(m) * (2 * math.pi / max(m, 1))).astype(dtype)
    activations = draw(hnp.arrays(dtype, m, elements=st.one_of(
        st.floats(0.0, 1.0, width=32), st.just(0.0), ANY_FLOAT)))
    if m and draw(st.integers(0, 9)) == 0:
        angles[draw(st.integers(0, m - 1))] = draw(ANY_FLOAT)
    if m and draw(st.integers(0, 9)) == 0:
        activations = activations[:-1]
    return ProximityReading(angles, activations)


@st.composite
def controllers(draw) -> tuple[ControllerParams, ControllerState, int]:
    params = ControllerParams(strategy=draw(st.sampled_from(STRATEGIES)),
                              p_expl_to_chain=draw(st.sampled_from([0.0, 0.5, 1.0])),
                              p_chain_to_expl=draw(st.sampled_from([0.0, 0.5, 1.0])))
    state = State(draw(st.integers(0, 5)))
    if state.is_member:
        colour = draw(st.sampled_from(C.CHAIN_COLOURS))
        prev = draw(st.sampled_from([None, C.NEST, *C.CHAIN_COLOURS]))
        controller_state = ControllerState(state, colour, prev_colour=prev)
    elif state.is_lost:
        controller_state = ControllerState(state, explorer_state_before_lost=State(
            draw(st.integers(0, 1))))
    else:
        controller_state = ControllerState(state)
    return params, controller_state, draw(st.integers(0, 2 ** 32))


def refusal(camera_reading: CameraReading, proximity: ProximityReading) -> str | None:
    """What `validate` says of the readings, None when it takes them."""
    try:
        camera_reading.validate()
        proximity.validate()
    except InvalidReading as exc:
        return str(exc)
    return None


def bits(value: float) -> bytes:
    return struct.pack('<d', value)


@FUZZ
@given(scans(), proximities(), controllers())
def test_the_control_step_answers_any_readings_within_v_max(scan, proximity, setup):
    params, state, seed = setup
    compiled, reference = Controller(params, seed), Controller(params, seed)
    compiled.state = reference.state = state
    refused = refusal(scan, proximity)
    v_max = float(np.float32(params.v_max))      # the speeds are the messages' float32
    for _ in range(2):                  # the same readings again, from the state they led to
        out = compiled.step(scan, proximity)
        expected = reference.step_reference(scan, proximity)
        left, right = out.command
        assert math.isfinite(left) and math.isfinite(right)
        assert abs(left) <= v_max and abs(right) <= v_max
        assert (out.fault is None) == (refused is None), (out.fault, refused)
        if refused is not None:
            assert (left, right) == (0.0, 0.0) and out.state == state.state
            assert refused in out.fault
        assert (out.state, out.colour, out.fault, out.condition) == \
            (expected.state, expected.colour, expected.fault, expected.condition)
        assert (bits(left), bits(right)) == (bits(expected.command.left),
                                             bits(expected.command.right))
        assert compiled.state == reference.state


@FUZZ
@given(scans(), proximities())
def test_perception_of_valid_readings_is_finite_and_on_the_ring(scan, proximity):
    if refusal(scan, proximity) is not None:
        return
    perception = Perception.from_readings(scan, proximity)
    assert sum(o.width for o in perception.objects) <= len(scan.ranges)
    for o in perception.objects:
        assert o.colour != C.NONE and 1 <= o.width <= len(scan.ranges)
        assert o.distance >= 0.0 and -math.pi < o.bearing <= math.pi


POSE = st.one_of(st.floats(-2.0, 2.0), ANY_FLOAT.map(float))


@FUZZ
@given(hnp.arrays(np.float64, st.tuples(st.integers(1, 6), st.just(3)), elements=POSE),
       st.sampled_from([8, 36, 360]))
def test_the_camera_refuses_poses_that_are_not_finite(poses, bearings):
    """A NaN or infinite pose (yaw above all) would put rays outside the scan; refused."""
    colours = np.full(len(poses), C.WHITE, dtype=np.uint8)
    static = np.array([[0.0, 0.0, 0.2]])
    if not np.isfinite(poses).all():
        with pytest.raises(ValueError, match='finite'):
            camera.cast_all(poses, colours, r_sbot=0.058, static_xyr=static,
                            static_colours=np.array([C.NEST], dtype=np.uint8), d_camera=0.5,
                            n_bearings=bearings)
        return
    ranges, seen = camera.cast_all(poses, colours, r_sbot=0.058, static_xyr=static,
                                   static_colours=np.array([C.NEST], dtype=np.uint8),
                                   d_camera=0.5, n_bearings=bearings)
    assert ranges.shape == seen.shape == (len(poses), bearings)
    assert ((ranges >= 0.0) & (ranges <= 0.5) | np.isinf(ranges)).all()
    assert (seen[np.isinf(ranges)] == C.NONE).all()
