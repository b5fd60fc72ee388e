"""Property-based fuzzing of the control step over arbitrary scans and proximity readings.

Whatever a driver, a bag replay or a stray publisher sends, `Controller.step` (compiled, with the
Python step as its fallback) must never raise, must answer bounded, finite wheel speeds, and
must refuse (wheels stopped, the fault named) exactly what the readings' `validate` refuses.
The Python definition, `step_reference`, must give the same answer.
"""

import math

from hypothesis import given, HealthCheck, settings, strategies as st
from hypothesis.extra import numpy as hnp
import numpy as np
import pytest

from sbot_core.controller.controller import Controller
from sbot_core.controller.params import ControllerParams, STRATEGIES
from sbot_core.controller.readings import (
    CAMERA_ANGLE_INCREMENT, CameraReading, InvalidReading, ProximityReading)

FUZZ = settings(max_examples=150, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow])
#: Every float32 there is, NaN and infinities included, and plenty of the ordinary ones.
ANY_F32 = st.floats(width=32, allow_nan=True, allow_infinity=True)
RANGE = st.one_of(st.floats(0.0, 0.5, width=32), st.just(math.inf), ANY_F32)
ACTIVATION = st.one_of(st.floats(0.0, 1.0, width=32), ANY_F32)
COLOUR = st.one_of(st.integers(0, 6), st.integers(0, 255))
#: [m/s] the bound of the wheel speeds, as the float32 of the answers (WheelSpeeds) rounds it
V_MAX = float(np.float32(ControllerParams().v_max))


@st.composite
def cameras(draw) -> CameraReading:
    n = draw(st.one_of(st.just(360), st.integers(0, 400)))
    ranges = draw(hnp.arrays(np.float32, n, elements=RANGE))
    colours = draw(hnp.arrays(np.uint8, n, elements=COLOUR))
    angle_min = draw(st.one_of(st.just(0.0), st.floats(allow_nan=True, allow_infinity=True)))
    increment = draw(st.one_of(st.just(float(CAMERA_ANGLE_INCREMENT)),
                               st.floats(allow_nan=True, allow_infinity=True)))
    range_max = draw(st.one_of(st.just(0.5), st.floats(allow_nan=True, allow_infinity=True)))
    step = draw(st.integers(0, 2 ** 63 - 1))
    return CameraReading(ranges, colours, angle_min, increment, range_max, step)


@st.composite
def proximities(draw) -> ProximityReading:
    m = draw(st.one_of(st.just(16), st.integers(0, 24)))
    extra = draw(st.sampled_from([0, 0, 0, 1, -1]))       # now and then a length mismatch
    angles = draw(hnp.arrays(np.float32, max(0, m + extra), elements=st.one_of(
        st.floats(-3.0, 3.0, width=32), ANY_F32)))
    activations = draw(hnp.arrays(np.float32, m, elements=ACTIVATION))
    return ProximityReading(angles, activations)


def refused(camera: CameraReading, proximity: ProximityReading) -> bool:
    try:
        camera.validate()
        proximity.validate()
    except InvalidReading:
        return True
    return False


@pytest.mark.parametrize('strategy', STRATEGIES)
@FUZZ
@given(seed=st.integers(0, 2 ** 32 - 1),
       readings=st.lists(st.tuples(cameras(), proximities()), min_size=1, max_size=4))
def test_the_step_never_raises_answers_bounded_speeds_and_refuses_what_validate_refuses(
        strategy, seed, readings):
    params = ControllerParams(strategy=strategy, p_expl_to_chain=0.5, p_chain_to_expl=0.5)
    compiled, reference = Controller(params, seed=seed), Controller(params, seed=seed)
    for camera, proximity in readings:
        out = compiled.step(camera, proximity)
        left, right = out.command
        assert math.isfinite(left) and math.isfinite(right), out
        assert abs(left) <= V_MAX and abs(right) <= V_MAX, out
        if refused(camera, proximity):
            assert out.fault, out
            assert (left, right) == (0.0, 0.0), out
        else:
            assert out.fault is None, out
        again = reference.step_reference(camera, proximity)
        assert (again.command, again.colour, again.state, bool(again.fault)) == \
            (out.command, out.colour, out.state, bool(out.fault))
