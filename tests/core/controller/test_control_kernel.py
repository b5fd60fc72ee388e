"""The compiled control step (_control.c) against its definition, the Python controller.

`Controller.step` runs the compiled step and `Controller.step_reference` the Python one
(validate, perceive, control_step). Over random scenes, states and parameters, and over whole
trials, the two must give the same states, LED colours and wheel speeds bit for bit. The
compiled step's declines (the steps `step` hands to the Python) are counted, so that a test
cannot compare the Python with itself: valid readings are all taken by the compiled step.
"""

from collections import Counter
import math
import struct

import numpy as np
import pytest

from sbot_core import colours as C
from sbot_core.experiments import headless
from sbot_core.controller.behaviours import avoid_collisions
from sbot_core.controller import _control, controller as controller_module
from sbot_core.controller.controller import Controller, DRAW_BATCH
from sbot_core.controller.step import control_step
from sbot_core.controller.transitions import ControllerState
from sbot_core.controller.params import ControllerParams, STRATEGIES
from sbot_core.controller.perception import Perception
from sbot_core.controller.readings import CAMERA_ANGLE_INCREMENT, CameraReading, ProximityReading
from sbot_core.controller.states import Condition, State
from sbot_core.experiments.trial_spec import TrialSpec

PROX_ANGLES = (np.arange(16) * (2 * math.pi / 16)).astype(np.float32)
MEMBER_COLOURS = (C.NEST, C.BLUE, C.GREEN, C.RED)


def bits(value: float) -> bytes:
    """A float's bytes: equal bits, so 0.0 and -0.0 differ."""
    return struct.pack('<d', value)


class CountingKernel:
    """_control with its steps counted: `declined` of them returned None (the Python took
    them)."""

    def __init__(self) -> None:
        self.steps = self.declined = 0

    def step(self, *args):
        taken = _control.step(*args)
        self.steps += 1
        self.declined += taken is None
        return taken


@pytest.fixture
def kernel(monkeypatch) -> CountingKernel:
    counting = CountingKernel()
    monkeypatch.setattr(controller_module, '_control', counting)
    return counting


def random_scene(rng: np.random.Generator, dtype=np.float32) -> tuple[CameraReading,
                                                                      ProximityReading]:
    """Up to 7 painted objects of any colour at any distance (some wrapping through bearing
    0, some touching or covering others; some at one of a few distances, so that objects tie
    on distance), and a few active IR sensors."""
    ranges = np.full(360, np.inf, dtype=dtype)
    cols = np.zeros(360, dtype=np.uint8)
    for _ in range(rng.integers(0, 8)):
        start, width = int(rng.integers(0, 360)), int(rng.integers(1, 40))
        idx = np.arange(start, start + width) % 360
        cols[idx] = rng.integers(1, 7)
        if rng.random() < 0.5:
            ranges[idx] = rng.uniform(0.06, 0.5, size=width)
        else:
            ranges[idx] = rng.choice([0.1, 0.2, 0.42])
    activations = np.zeros(16, dtype=np.float32)
    for k in rng.choice(16, size=int(rng.integers(0, 5)), replace=False):
        activations[k] = rng.choice([rng.uniform(0.0, 1.0), 1.0])
    angle_min = float(rng.choice([0.0, np.float32(rng.uniform(-math.pi, math.pi))]))
    return (CameraReading(ranges, cols, angle_min=angle_min),
            ProximityReading(PROX_ANGLES, activations))


def random_state(rng: np.random.Generator) -> ControllerState:
    state = State(int(rng.integers(0, 6)))
    if state.is_member:
        colour = int(rng.choice(C.CHAIN_COLOURS))
        prev = int(rng.choice(MEMBER_COLOURS)) if rng.random() < 0.9 else None
        unseen = int(rng.choice([0, 0, 1, 2, 5, 99]))     # near and far from t_orphan
        return ControllerState(state, colour, prev_colour=prev, unlinked_steps=unseen)
    if state.is_lost:
        before = State(int(rng.integers(0, 2)))
        return ControllerState(state, explorer_state_before_lost=before)
    joining = int(rng.choice(MEMBER_COLOURS)) if rng.random() < 0.3 else None
    return ControllerState(state, joining=joining)


def random_params(rng: np.random.Generator) -> ControllerParams:
    return ControllerParams(
        strategy=str(rng.choice(STRATEGIES)),
        p_expl_to_chain=float(rng.choice([0.0, 0.3, 1.0])),
        p_chain_to_expl=float(rng.choice([0.0, 0.3, 1.0])),
        d_chain=float(rng.uniform(0.2, 0.45)), d_merge=float(rng.uniform(0.0, 0.1) + 1e-3),
        g_ad=float(rng.uniform(0.0, 6.0)), g_mp=float(rng.uniform(0.0, 2.0)),
        g_ac=float(rng.uniform(0.0, 2.0)), g_al=float(rng.uniform(0.0, 2.0)),
        g_merge=float(rng.uniform(0.0, 2.0)), g_mp_moving=float(rng.uniform(0.0, 1.0)),
        t_orphan=float(rng.choice([0.1, 0.3, 0.6, 20.0])))


def controller_pair(params: ControllerParams, state: ControllerState, seed: int):
    compiled, reference = Controller(params, seed), Controller(params, seed)
    compiled.state = reference.state = state
    return compiled, reference


def assert_same(a, b) -> None:
    assert a.state == b.state and a.colour == b.colour and a.fault == b.fault
    assert a.step == b.step and a.condition == b.condition and type(a.condition) is Condition
    assert (bits(a.command.left), bits(a.command.right)) == \
        (bits(b.command.left), bits(b.command.right))


@pytest.mark.slow
@pytest.mark.parametrize('dtype', [np.float32, np.float64])
def test_random_scenes_give_the_reference_step_bit_for_bit(dtype, kernel):
    rng = np.random.default_rng(20261212)
    transitions = Counter()
    conditions = Counter()
    for trial in range(3000):
        params = random_params(rng)
        camera, proximity = random_scene(rng, dtype)
        compiled, reference = controller_pair(params, random_state(rng), trial)
        before = compiled.state.state
        for _ in range(3):       # the same scene again from the new state
            out = compiled.step(camera, proximity)
            assert_same(out, reference.step_reference(camera, proximity))
            assert compiled.state == reference.state
            transitions[(before, out.state)] += 1
            conditions[out.condition] += 1
            before = out.state
    # The scenes reach every state from every main state (conditions 1-9 all fire).
    reached = {new for _, new in transitions}
    assert reached == set(State)
    assert {old for old, new in transitions if old != new} == set(State)
    assert set(conditions) == set(Condition)        # and every condition is reported
    assert kernel.steps == 3 * 3000 and kernel.declined == 0, 'the compiled step declined'


def test_full_ring_and_inside_a_body_are_compiled_as_the_reference_does(kernel):
    ranges = np.zeros(360, dtype=np.float32)            # inside the nest: 0 all around
    cols = np.full(360, C.NEST, dtype=np.uint8)
    camera = CameraReading(ranges, cols)
    proximity = ProximityReading(PROX_ANGLES, np.ones(16, dtype=np.float32))
    compiled, reference = controller_pair(ControllerParams(), ControllerState(), 3)
    for _ in range(DRAW_BATCH + 3):     # beyond one batch of draws
        expected = reference.step_reference(camera, proximity)
        assert_same(compiled.step(camera, proximity), expected)
    assert kernel.declined == 0


@pytest.mark.parametrize('dtype', [np.float32, np.float64])
def test_rings_of_one_colour_or_of_nothing_are_compiled_as_the_reference_does(dtype, kernel):
    """Nothing in sight (NONE all around) and one body all around, its nearest point anywhere
    (ties, either half of the ring, any angle_min), from every state."""
    rng = np.random.default_rng(15)
    for trial in range(600):
        colour = int(rng.choice([C.NONE, C.NONE, *range(1, 7)]))
        ranges = rng.choice([0.0, 0.1, 0.2, 0.3, np.inf], 360).astype(dtype) \
            if trial % 2 else rng.uniform(0.0, 0.5, 360).astype(dtype)
        if colour == C.NONE:
            ranges[:] = np.inf
        camera = CameraReading(ranges, np.full(360, colour, dtype=np.uint8),
                               angle_min=float(rng.choice([0.0, -3.1, 2.9])))
        proximity = ProximityReading(PROX_ANGLES, (rng.uniform(0.0, 1.0, 16)
                                                   * (rng.random(16) < 0.3)).astype(np.float32))
        compiled, reference = controller_pair(random_params(rng), random_state(rng), trial)
        for _ in range(2):
            assert_same(compiled.step(camera, proximity),
                        reference.step_reference(camera, proximity))
    assert kernel.steps == 1200 and kernel.declined == 0


@pytest.mark.parametrize('bad', [
    dict(ranges=np.array([np.nan] * 360, dtype=np.float32)),
    dict(ranges=np.full(360, -0.1, dtype=np.float32)),
    dict(colours=np.full(360, 7, dtype=np.uint8)),
    dict(angle_increment=0.5),
    dict(angle_min=math.inf),
    dict(range_max=0.0),
    dict(ranges=np.full(359, 0.3, dtype=np.float32), colours=np.ones(359, dtype=np.uint8)),
    dict(ranges=np.full(360, 0.3, dtype=np.float16)),
    dict(ranges=np.full((2, 180), 0.3, dtype=np.float32)),
    dict(ranges=[0.3] * 360),
])
def test_malformed_input_gets_the_reference_fault_and_no_draw(bad, kernel):
    fields = dict(ranges=np.full(360, 0.3, dtype=np.float32),
                  colours=np.full(360, C.BLUE, dtype=np.uint8))
    fields['colours'][100:200] = C.NONE
    fields.update(bad)
    camera = CameraReading(**fields)
    proximity = ProximityReading(PROX_ANGLES, np.zeros(16, dtype=np.float32))
    compiled, reference = controller_pair(ControllerParams(), ControllerState(), 5)
    expected = reference.step_reference(camera, proximity)
    assert_same(compiled.step(camera, proximity), expected)
    good = CameraReading(np.full(360, 0.3, dtype=np.float32),
                         np.where(np.arange(360) < 90, C.NEST, C.NONE).astype(np.uint8))
    # Whether or not the bad step was refused, both controllers are at the same draw.
    assert_same(compiled.step(good, proximity), reference.step_reference(good, proximity))
    # The bad step went to the Python (which names the fault), the good one was compiled.
    assert (kernel.steps, kernel.declined) == (2, 1)


@pytest.mark.parametrize('bad_activations', [
    np.full(16, np.nan, dtype=np.float32), np.full(16, 1.5, dtype=np.float32),
    np.zeros(15, dtype=np.float32), np.full(16, -np.inf, dtype=np.float32)])
def test_malformed_proximity_gets_the_reference_fault(bad_activations):
    camera = CameraReading(np.full(360, 0.3, dtype=np.float32),
                           np.where(np.arange(360) < 30, C.BLUE, C.NONE).astype(np.uint8))
    proximity = ProximityReading(PROX_ANGLES, bad_activations)
    compiled, reference = controller_pair(ControllerParams(), ControllerState(), 5)
    out = compiled.step(camera, proximity)
    expected = reference.step_reference(camera, proximity)
    assert out.fault is not None and out.fault == expected.fault


def test_one_uniform_draw_per_valid_step_from_the_robots_generator():
    """Batching the draws keeps the contract: step k uses the k-th rng.random() of
    default_rng(seed), whatever the steps in between that were refused."""
    rng = np.random.default_rng(8)
    params = ControllerParams(p_expl_to_chain=0.5, p_chain_to_expl=0.5)
    controller = Controller(params, seed=42)
    draws = np.random.default_rng(42)
    state = ControllerState()
    bad = CameraReading(np.full(360, np.nan, dtype=np.float32), np.zeros(360, dtype=np.uint8))
    for k in range(2 * DRAW_BATCH + 10):
        camera, proximity = random_scene(rng)
        if k % 7 == 3:
            assert controller.step(bad, proximity).fault is not None
        out = controller.step(camera, proximity)
        state, command, colour, _ = control_step(state, Perception.from_readings(
            camera, proximity), float(draws.random()), params)
        assert (out.state, out.colour) == (state.state, colour)
        assert (bits(out.command.left), bits(out.command.right)) == \
            (bits(command.left), bits(command.right))
        assert controller.state == state


def test_changed_parameters_apply_to_the_next_compiled_step():
    camera = CameraReading(np.full(360, 0.45, dtype=np.float32),
                           np.where(np.arange(360) < 20, C.NEST, C.NONE).astype(np.uint8))
    proximity = ProximityReading(PROX_ANGLES, np.zeros(16, dtype=np.float32))
    controller = Controller(ControllerParams(p_expl_to_chain=0.0), seed=1)
    assert controller.step(camera, proximity).state == State.FORWARD_EXPLORER
    controller.params = controller.params.with_(p_expl_to_chain=1.0, d_chain=0.4)
    out = controller.step(camera, proximity)            # condition 1, target beyond d_chain
    assert out.state == State.CHAIN_MEMBER_LAST and out.colour == C.BLUE


def test_avoid_collisions_sums_in_sensor_order_with_libm():
    """The definition the compiled step follows, independent of numpy's dot product."""
    rng = np.random.default_rng(4)
    for _ in range(200):
        activations = rng.uniform(0.0, 1.0, 16) * (rng.random(16) < 0.5)
        x = y = 0.0
        for b, a in zip(PROX_ANGLES.astype(np.float64).tolist(), activations.tolist()):
            x += a * math.cos(b)
            y += a * math.sin(b)
        got = avoid_collisions(PROX_ANGLES, activations)
        expected = (-x, -y) if activations.any() else (0.0, 0.0)
        assert [bits(v) for v in got] == [bits(v) for v in expected]


@pytest.mark.slow
@pytest.mark.parametrize('strategy', STRATEGIES)
def test_whole_trials_are_the_same_with_the_reference_controller(strategy, monkeypatch,
                                                                 kernel):
    spec = TrialSpec(robots=10, strategy=strategy, seed=6, prey_distance=1.8, duration=60.0,
                     p_expl_to_chain=0.05)
    compiled = headless.run_headless(spec, record=True)
    # Every robot's every step was compiled: the comparison is C against Python.
    assert kernel.steps == spec.robots * spec.steps and kernel.declined == 0
    monkeypatch.setattr(Controller, 'step', Controller.step_reference)
    reference = headless.run_headless(spec, record=True)
    for name in ('poses', 'colours', 'states'):
        assert np.array_equal(np.asarray(getattr(compiled.record, name)),
                              np.asarray(getattr(reference.record, name))), name
    assert len(set(np.asarray(compiled.record.states).ravel().tolist())) >= 3


@pytest.mark.parametrize('factor', [1.0 + 5e-5, 1.0 - 5e-5, 1.0 + 2e-4, 1.0 - 2e-4])
def test_angle_increments_near_the_tolerance_are_judged_as_the_reference_does(factor):
    camera = CameraReading(np.full(360, 0.3, dtype=np.float32),
                           np.where(np.arange(360) < 40, C.BLUE, C.NONE).astype(np.uint8),
                           angle_increment=float(CAMERA_ANGLE_INCREMENT) * factor)
    proximity = ProximityReading(PROX_ANGLES, np.zeros(16, dtype=np.float32))
    compiled, reference = controller_pair(ControllerParams(), ControllerState(), 2)
    out = compiled.step(camera, proximity)
    assert_same(out, reference.step_reference(camera, proximity))
    assert (out.fault is None) == (abs(factor - 1.0) < 1e-4)


@pytest.mark.parametrize('sensors', [8, 80])
def test_other_sensor_counts_give_the_reference_step(sensors, kernel):
    """Directions other than the s-bot's 16, and more than the compiled step caches (64)."""
    rng = np.random.default_rng(sensors)
    angles = (np.arange(sensors) * (2 * math.pi / sensors)).astype(np.float32)
    for trial in range(300):
        camera, _ = random_scene(rng)
        activations = (rng.uniform(0.0, 1.0, sensors) * (rng.random(sensors) < 0.3))
        proximity = ProximityReading(angles, activations.astype(np.float32))
        compiled, reference = controller_pair(random_params(rng), random_state(rng), trial)
        assert_same(compiled.step(camera, proximity),
                    reference.step_reference(camera, proximity))
    assert kernel.steps == 300 and kernel.declined == 0
