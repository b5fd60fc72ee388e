"""The headless runner: scoring at the end is the live per-step score, early stop included."""

from dataclasses import replace

import numpy as np
import pytest

from sbot_core.experiments.headless import run_headless
from sbot_core.experiments.scoring import ScoreAccumulator
from sbot_core.experiments.trial_spec import TrialSpec

#: Finds the prey at 35.4 s (step 354).
FAST_SUCCESS = TrialSpec(strategy='moving', robots=10, prey_distance=1.8, duration=60.0, seed=2,
                         p_expl_to_chain=0.05)


def live_score(result, spec: TrialSpec):
    """What a live ScoreAccumulator gives for the recorded steps."""
    accumulator = ScoreAccumulator(seed=spec.seed, strategy=spec.strategy)
    steps, poses, colours = result.record.arrays()
    for k, pose, colour in zip(steps, poses, colours):
        accumulator.add(int(k), pose[:, :2], colour, result.nest, result.prey)
    return accumulator.result(t_exp=spec.duration)


@pytest.mark.parametrize('spec', [
    TrialSpec(strategy='moving', robots=10, prey_distance=2.7, duration=30.0, seed=1),
    TrialSpec(strategy='static', robots=6, prey_distance=0.0, duration=20.0, seed=3)])
def test_the_trial_score_is_the_live_score_of_every_step(spec):
    steps = []
    result = run_headless(spec, record=True, on_step=lambda k, s: steps.append((k, s)))
    assert result.score == live_score(result, spec)
    assert [k for k, _ in steps] == list(range(spec.steps + 1))
    assert [s.chains for _, s in steps] == result.score.chains_series.tolist()
    assert [s.max_distance for _, s in steps] == result.score.max_distance_series.tolist()
    # without a callback the same trial, scored only at the end
    assert run_headless(spec).score == result.score


@pytest.mark.slow
def test_stop_on_success_stops_at_the_first_step_with_the_prey_reached():
    full = run_headless(FAST_SUCCESS, record=True)
    first = int(np.flatnonzero(full.score.prey_reached_series)[0])
    assert full.score.success and full.score.completion_time == pytest.approx(first * 0.1)
    stopping = FAST_SUCCESS.with_(stop_on_success=True)
    early = run_headless(stopping, record=True)
    assert early.score == live_score(early, stopping)
    assert len(early.score.time) == first + 1 and early.record.steps[-1] == first
    np.testing.assert_array_equal(early.record.arrays()[1], full.record.arrays()[1][:first + 1])
    assert early.score.completion_time == full.score.completion_time
    # the same step when every step is scored for a callback
    assert run_headless(stopping, on_step=lambda k, s: None).score == early.score


def test_world_params_can_hold_more_robots_than_the_spec_area():
    spec = TrialSpec(robots=40, prey_distance=2.7, duration=2.0, seed=4)
    params = replace(spec.world_params(), r_init=1.0)
    result = run_headless(spec, record=True, world_params=params)
    assert result.score.robots == 40 and len(result.score.time) == spec.steps + 1
    assert np.hypot(*result.record.poses[0][:, :2].T).max() > 0.5
