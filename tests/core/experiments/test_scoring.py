"""Scoring of constructed swarm states (docs/design.md#scoring)."""

import json
import math

import numpy as np
import pytest

from sbot_core import colours
from sbot_core.colours import BLUE, GREEN, NONE, RED, WHITE
from sbot_core.experiments.scoring import (
    NEST_NODE, ScoreAccumulator, ScoringParams, score_step, score_steps, score_trial)

P = ScoringParams()
R_NEST, R_SBOT, R_PREY, D_CAMERA = P.r_nest, P.r_sbot, P.r_prey, P.d_camera


def step(robots, prey=None, nest=(0.0, 0.0)):
    """robots: [(x, y, colour), ...]."""
    positions = np.array([(x, y) for x, y, _ in robots], dtype=float).reshape(-1, 2)
    codes = np.array([c for _, _, c in robots], dtype=np.uint8)
    return score_step(positions, codes, nest, prey)


def test_no_chain_when_nobody_shows_a_chain_colour():
    score = step([(0.3, 0.0, WHITE), (0.6, 0.0, WHITE), (0.0, 0.4, NONE)])
    assert (score.chains, score.max_distance, score.prey_reached) == (0, 0.0, False)
    assert score.edges == [] and not score.in_chain.any()


def test_no_robots_at_all():
    score = step([])
    assert (score.chains, score.max_distance, score.prey_reached) == (0, 0.0, False)
    assert score.in_chain.shape == (0,)


def test_one_straight_chain():
    score = step([(0.4, 0.0, BLUE), (0.8, 0.0, GREEN), (1.2, 0.0, RED), (0.2, 0.5, WHITE)])
    assert score.chains == 1
    assert score.max_distance == pytest.approx(1.2)
    assert list(score.in_chain) == [True, True, True, False]
    assert sorted(score.edges) == [(NEST_NODE, 0), (0, 1), (1, 2)]


def test_colour_cycle_continues_after_red():
    robots = [(0.4 * (i + 1), 0.0, c) for i, c in enumerate((BLUE, GREEN, RED, BLUE, GREEN))]
    score = step(robots)
    assert score.chains == 1          # the second BLUE is not joined to the nest
    assert score.max_distance == pytest.approx(2.0)
    assert score.in_chain.all()


def test_two_chains():
    score = step([(0.4, 0.0, BLUE), (0.8, 0.0, GREEN), (-0.4, 0.0, BLUE), (0.0, 0.3, BLUE)])
    assert score.chains == 3
    assert score.max_distance == pytest.approx(0.8)


def test_branch_two_greens_on_one_blue():
    score = step([(0.4, 0.0, BLUE), (0.8, 0.25, GREEN), (0.8, -0.25, GREEN)])
    assert score.chains == 1
    assert score.in_chain.all()
    assert score.max_distance == pytest.approx(math.hypot(0.8, 0.25))
    assert sorted(score.edges) == [(NEST_NODE, 0), (0, 1), (0, 2)]


def test_chain_touching_the_prey():
    chain = [(0.4, 0.0, BLUE), (0.8, 0.0, GREEN), (1.2, 0.0, RED)]
    # RED centre to prey surface: 1.78 - 1.2 - 0.12 = 0.46 <= 0.5
    assert step(chain, prey=(1.78, 0.0)).prey_reached
    # 1.83 - 1.2 - 0.12 = 0.51 > 0.5
    assert not step(chain, prey=(1.83, 0.0)).prey_reached
    assert not step(chain, prey=None).prey_reached


def test_prey_seen_only_by_robots_that_belong_to_a_chain():
    prey = (1.2, 0.0)
    assert not step([(1.0, 0.0, WHITE)], prey).prey_reached
    assert not step([(1.0, 0.0, BLUE)], prey).prey_reached        # BLUE not joined to the nest
    assert not step([(0.4, 0.0, BLUE), (1.0, 0.0, RED)], prey).prey_reached  # wrong colour


def test_a_gap_beyond_d_camera_breaks_the_chain():
    # GREEN centre to BLUE surface = dx - r_sbot
    inside = 0.4 + R_SBOT + D_CAMERA - 0.005
    outside = 0.4 + R_SBOT + D_CAMERA + 0.005
    joined = step([(0.4, 0.0, BLUE), (inside, 0.0, GREEN), (inside + 0.4, 0.0, RED)])
    assert joined.in_chain.all() and joined.max_distance == pytest.approx(inside + 0.4)
    broken = step([(0.4, 0.0, BLUE), (outside, 0.0, GREEN), (outside + 0.4, 0.0, RED)])
    assert list(broken.in_chain) == [True, False, False]
    assert broken.max_distance == pytest.approx(0.4)
    assert broken.chains == 1


def test_the_distance_is_measured_to_the_predecessors_surface():
    # 0.61 from the nest centre is 0.49 from its surface (r_nest = 0.12): joined
    assert step([(0.61, 0.0, BLUE)]).chains == 1
    assert step([(R_NEST + D_CAMERA + 0.01, 0.0, BLUE)]).chains == 0
    # 0.61 from a BLUE centre is 0.551 from its surface (r_sbot = 0.059): not joined
    score = step([(0.3, 0.0, BLUE), (0.91, 0.0, GREEN)])
    assert list(score.in_chain) == [True, False]


def test_wrong_colour_order_is_no_chain():
    assert step([(0.4, 0.0, GREEN), (0.8, 0.0, RED)]).in_chain.sum() == 0
    assert list(step([(0.4, 0.0, BLUE), (0.8, 0.0, RED)]).in_chain) == [True, False]
    assert list(step([(0.4, 0.0, BLUE), (0.8, 0.0, BLUE)]).in_chain) == [True, False]
    # a GREEN next to the nest joins only through a BLUE
    far = step([(0.3, 0.0, GREEN), (-0.4, 0.0, BLUE)])
    assert list(far.in_chain) == [False, True] and far.chains == 1
    near = step([(0.3, 0.0, GREEN), (0.0, 0.4, BLUE)])
    assert near.in_chain.all() and near.chains == 1
    assert (NEST_NODE, 0) not in near.edges and (1, 0) in near.edges


def test_white_robots_do_not_occlude():
    score = step([(0.4, 0.0, BLUE), (0.6, 0.0, WHITE), (0.8, 0.0, GREEN)])
    assert list(score.in_chain) == [True, False, True]


def test_nest_position_is_used():
    score = step([(5.4, 2.0, BLUE), (5.8, 2.0, GREEN)], nest=(5.0, 2.0))
    assert score.chains == 1 and score.max_distance == pytest.approx(0.8)


def naive_step(positions, codes, nest, prey, params=P):
    """Reference: the rules of docs/design.md#scoring as plain Python."""
    nodes = [(tuple(nest), colours.NEST, params.r_nest)] + [
        (tuple(p), int(c), params.r_sbot) for p, c in zip(positions, codes)]
    members = [i for i, n in enumerate(nodes) if n[1] in colours.MEMBER_COLOURS]
    edges = {(a, b) for a in members for b in members
             if colours.is_successor(nodes[a][1], nodes[b][1])
             and math.dist(nodes[a][0], nodes[b][0]) - nodes[a][2] <= params.d_camera}
    reached, frontier = {0}, [0]
    while frontier:
        a = frontier.pop()
        for x, b in edges:
            if x == a and b not in reached:
                reached.add(b)
                frontier.append(b)
    robots = [i for i in reached if i > 0]
    chains = sum(1 for x, b in edges if x == 0)
    max_distance = max((math.dist(nodes[i][0], nest) for i in robots), default=0.0)
    seen = prey is not None and any(
        math.dist(nodes[i][0], prey) - params.r_prey <= params.d_camera for i in robots)
    return chains, max_distance, seen, {(a - 1, b - 1) for a, b in edges}


def random_states(rng, steps, robots, spread=1.6):
    positions = rng.uniform(-spread, spread, (steps, robots, 2))
    codes = rng.choice(np.array([BLUE, GREEN, RED, WHITE, NONE], dtype=np.uint8),
                       size=(steps, robots), p=[0.3, 0.25, 0.25, 0.15, 0.05])
    return positions, codes


def test_vectorised_kernel_equals_the_plain_definition():
    rng = np.random.default_rng(7)
    positions, codes = random_states(rng, 300, 8)
    nest = np.array([0.1, -0.2])
    prey = np.array([1.0, 0.5])
    batch = score_steps(positions, codes, nest, prey)
    hits = 0
    for k in range(len(positions)):
        chains, max_distance, seen, edges = naive_step(positions[k], codes[k], nest, prey)
        single = score_step(positions[k], codes[k], nest, prey)
        assert (batch.chains[k], single.chains) == (chains, chains)
        assert batch.max_distance[k] == pytest.approx(max_distance, abs=1e-12)
        assert batch.prey_reached[k] == seen == single.prey_reached
        assert set(single.edges) == edges
        hits += chains > 0
    assert hits > 50     # the random states do contain chains


def trial_states(reach_step=None, steps=12):
    """A chain growing one member per step; the prey is reached when the RED arrives."""
    positions = np.full((steps, 3, 2), 5.0)
    codes = np.full((steps, 3), WHITE, dtype=np.uint8)
    chain = [(0.4, BLUE), (0.8, GREEN), (1.2, RED)]
    for k in range(steps):
        for i, (x, c) in enumerate(chain):
            if k >= (reach_step or 99) - 2 + i:
                positions[k, i] = (x, 0.0)
                codes[k, i] = c
    return positions, codes


def test_completion_time_is_the_first_step_with_the_prey_reached():
    positions, codes = trial_states(reach_step=7)
    steps = np.arange(len(positions))
    score = score_trial(steps, positions, codes, (0.0, 0.0), (1.75, 0.0), t_exp=100.0,
                        seed=4, strategy='moving')
    assert score.success
    assert score.completion_time == pytest.approx(0.7)
    assert list(np.flatnonzero(score.prey_reached_series)) == list(range(7, 12))
    assert score.chains == 1 and score.max_distance == pytest.approx(1.2)
    assert list(score.chains_series[:5]) == [0, 0, 0, 0, 0] and score.chains_series[5] == 1
    assert score.time[3] == pytest.approx(0.3)


def test_unsuccessful_and_no_prey_trials_take_t_exp():
    positions, codes = trial_states(reach_step=None)
    steps = np.arange(len(positions))
    missed = score_trial(steps, positions, codes, (0.0, 0.0), (1.75, 0.0), t_exp=1000.0)
    assert not missed.success and missed.completion_time == 1000.0 and missed.has_prey
    positions, codes = trial_states(reach_step=7)
    no_prey = score_trial(steps, positions, codes, (0.0, 0.0), None, t_exp=1000.0)
    assert not no_prey.success and no_prey.completion_time == 1000.0 and not no_prey.has_prey
    assert no_prey.max_distance == pytest.approx(1.2)
    # without t_exp: the time of the last step
    assert score_trial(steps, positions, codes).completion_time == pytest.approx(1.1)


def test_has_prey_false_steps_never_reach_the_prey():
    positions, codes = trial_states(reach_step=3)
    has_prey = np.zeros(len(positions), dtype=bool)
    has_prey[9:] = True
    series = score_steps(positions, codes, (0.0, 0.0), (1.75, 0.0), has_prey)
    assert list(np.flatnonzero(series.prey_reached)) == [9, 10, 11]


def test_accumulator_equals_batch():
    rng = np.random.default_rng(11)
    # more steps than one kernel block, so block boundaries are covered too
    positions, codes = random_states(rng, 4500, 6, spread=1.2)
    prey = np.array([1.3, 0.0])
    steps = np.arange(len(positions)) + 1
    accumulator = ScoreAccumulator(seed=9, strategy='aligning')
    for k in range(len(positions)):
        accumulator.add(int(steps[k]), positions[k], codes[k], (0.0, 0.0), prey)
    live = accumulator.result(t_exp=1000.0)
    batch = score_trial(steps, positions, codes, (0.0, 0.0), prey, t_exp=1000.0, seed=9,
                        strategy='aligning')
    assert live == batch
    assert live.success and accumulator.first_success_step == steps[
        np.flatnonzero(batch.prey_reached_series)[0]]
    assert len(accumulator) == len(positions)


def test_accumulator_without_prey_or_steps():
    accumulator = ScoreAccumulator()
    empty = accumulator.result(t_exp=10.0)
    assert (empty.success, empty.completion_time, empty.chains, empty.max_distance) == \
        (False, 10.0, 0, 0.0)
    accumulator.add(0, [(0.4, 0.0)], [BLUE])
    result = accumulator.result(t_exp=10.0)
    assert (result.chains, result.has_prey, result.success) == (1, False, False)


def test_json_dict_has_the_fixed_keys():
    positions, codes = trial_states(reach_step=7)
    score = score_trial(np.arange(12), positions, codes, (0.0, 0.0), (1.75, 0.0),
                        t_exp=1000.0, seed=np.int64(3), strategy='static')
    data = json.loads(json.dumps(score.to_json_dict()))
    assert {'success', 'completion_time', 'chains', 'max_distance', 'seed',
            'strategy'} <= set(data)
    assert data['success'] is True and data['seed'] == 3 and data['strategy'] == 'static'
    assert data['completion_time'] == pytest.approx(0.7) and data['chains'] == 1


def test_params():
    assert ScoringParams.from_mapping({'d_camera': 0.6, 'world': {'r_nest': 0.2}, 'seed': 1}) \
        == ScoringParams(d_camera=0.6, r_nest=0.2)
    with pytest.raises(ValueError, match='d_camera'):
        ScoringParams(d_camera=0.0)
    wide = ScoringParams(d_camera=1.0)
    assert score_step([(1.0, 0.0)], [BLUE], params=wide).chains == 1
    assert score_step([(1.0, 0.0)], [BLUE]).chains == 0


def test_bad_shapes_are_refused():
    with pytest.raises(ValueError, match='colours'):
        score_steps(np.zeros((2, 3, 2)), np.zeros((2, 2)))
    with pytest.raises(ValueError, match='nest'):
        score_steps(np.zeros((2, 3, 2)), np.zeros((2, 3)), nest=np.zeros((3, 2)))


def test_many_robots_are_scored_in_short_blocks_with_the_same_result():
    from sbot_core.experiments import scoring
    rng = np.random.default_rng(12)
    positions, codes = random_states(rng, 120, 100, spread=2.0)
    # 100 robots: (T, 101, 101) blocks of at most _BLOCK_PAIRS node pairs, so several blocks
    assert 120 * 101 * 101 > scoring._BLOCK_PAIRS
    series = score_steps(positions, codes, (0.0, 0.0), (1.5, 0.0))
    for k in range(len(positions)):
        one = score_step(positions[k], codes[k], (0.0, 0.0), (1.5, 0.0))
        assert (series.chains[k], series.max_distance[k], series.prey_reached[k]) == \
            (one.chains, one.max_distance, one.prey_reached)
        assert np.array_equal(series.in_chain[k], one.in_chain)


def test_prey_in_reach_is_necessary_for_the_prey_to_be_reached():
    from sbot_core.experiments.scoring import prey_in_reach
    rng = np.random.default_rng(13)
    positions, codes = random_states(rng, 3000, 6, spread=1.2)
    prey = np.array([1.3, 0.0])
    series = score_steps(positions, codes, (0.0, 0.0), prey)
    near = np.array([prey_in_reach(positions[k], codes[k], prey) for k in range(3000)])
    assert series.prey_reached.any() and (near & ~series.prey_reached).any()
    assert not (series.prey_reached & ~near).any()
    assert not prey_in_reach(positions[0], codes[0], None)
