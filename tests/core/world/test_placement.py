"""Start configurations and the seed streams they come from (docs/design.md#determinism)."""

from dataclasses import replace
import math

import numpy as np
import pytest

from sbot_core.world.params import WorldParams
from sbot_core.world.placement import PlacementError, initial_placement, place_prey, place_robots
from sbot_core.seeding import CONTROLLER_SEED_BITS, controller_seed, placement_rng, prey_rng, \
    seed_sequence, sensor_noise_rng

PARAMS = WorldParams()
R_MIN = PARAMS.r_nest + PARAMS.r_sbot      # centre distance of a robot touching the nest


def centre_distances(poses):
    d = np.hypot(poses[:, None, 0] - poses[None, :, 0], poses[:, None, 1] - poses[None, :, 1])
    return d[np.triu_indices(len(poses), 1)]


@pytest.mark.parametrize('seed', range(20))
def test_robots_lie_within_r_init_outside_the_nest_without_overlap(seed):
    poses = initial_placement(PARAMS, 10, seed, 2.25).poses
    assert poses.shape == (10, 3) and poses.dtype == np.float64
    radius = np.hypot(poses[:, 0], poses[:, 1])
    assert (radius <= PARAMS.r_init).all()
    assert (radius >= R_MIN).all()
    assert (centre_distances(poses) >= 2 * PARAMS.r_sbot).all()
    assert (poses[:, 2] >= -math.pi).all() and (poses[:, 2] < math.pi).all()


def test_positions_are_area_uniform():
    # One robot per trial, many trials: r^2 is uniform, so a robot lies inside the middle
    # radius (r_min + r_init) / 2 with probability 0.38, not 0.5 as for a uniform radius.
    radii = np.array([np.hypot(*initial_placement(PARAMS, 1, s, 0.0).poses[0, :2])
                      for s in range(3000)])
    middle = 0.5 * (R_MIN + PARAMS.r_init)
    expected = (middle ** 2 - R_MIN ** 2) / (PARAMS.r_init ** 2 - R_MIN ** 2)
    assert (radii < middle).mean() == pytest.approx(expected, abs=0.03)
    # Headings cover the circle evenly.
    yaws = np.array([initial_placement(PARAMS, 1, s, 0.0).poses[0, 2] for s in range(2000)])
    counts = np.histogram(yaws, bins=8, range=(-math.pi, math.pi))[0]
    assert counts.min() > 0.8 * counts.mean()


def test_prey_at_the_given_distance_in_a_random_direction():
    directions = set()
    for seed in range(10):
        prey = initial_placement(PARAMS, 10, seed, 3.15).prey
        assert math.hypot(*prey) == pytest.approx(3.15)
        directions.add(round(math.atan2(prey[1], prey[0]), 6))
    assert len(directions) == 10
    assert initial_placement(PARAMS, 10, 0, 0.0).prey is None
    assert initial_placement(PARAMS, 10, 0, -1.0).prey is None


def test_prey_direction_does_not_depend_on_the_robot_count():
    assert initial_placement(PARAMS, 5, 42, 2.7).prey == \
        initial_placement(PARAMS, 10, 42, 2.7).prey


def test_robots_avoid_a_nearby_prey():
    params = replace(PARAMS, r_init=1.0)
    for seed in range(10):
        placement = initial_placement(params, 20, seed, 0.6)
        px, py = placement.prey
        d = np.hypot(placement.poses[:, 0] - px, placement.poses[:, 1] - py)
        assert (d >= params.r_sbot + params.r_prey).all()


def test_impossible_requests_fail_clearly():
    with pytest.raises(PlacementError, match='could not place 100 robots'):
        initial_placement(PARAMS, 100, 0, 0.0)
    with pytest.raises(PlacementError, match='overlap the nest'):
        initial_placement(PARAMS, 5, 0, 0.2)
    with pytest.raises(PlacementError, match='no room'):
        initial_placement(replace(PARAMS, r_init=0.15), 5, 0, 0.0)
    with pytest.raises(ValueError):
        place_prey(np.random.default_rng(0), math.nan, 0.12, 0.12)
    with pytest.raises(ValueError):
        place_robots(np.random.default_rng(0), -1, 0.059, 0.12, 0.5)


def test_zero_robots():
    assert initial_placement(PARAMS, 0, 3, 0.0).poses.shape == (0, 3)


def test_same_seed_same_placement_different_seed_different():
    a = initial_placement(PARAMS, 10, 7, 1.8)
    b = initial_placement(PARAMS, 10, 7, 1.8)
    c = initial_placement(PARAMS, 10, 8, 1.8)
    assert a.poses.tobytes() == b.poses.tobytes() and a.prey == b.prey
    assert not np.allclose(a.poses, c.poses) and a.prey != c.prey


# Seeding ---------------------------------------------------------------------------------------

def test_streams_are_reproducible_and_distinct():
    assert placement_rng(5).random(4).tolist() == placement_rng(5).random(4).tolist()
    draws = [f(5).random(4).tolist() for f in (placement_rng, prey_rng, sensor_noise_rng)]
    assert len({tuple(d) for d in draws}) == 3
    assert placement_rng(5).random() != placement_rng(6).random()


def test_streams_are_the_numpy_spawned_children():
    children = np.random.SeedSequence(123).spawn(3)
    for k, child in enumerate(children):
        assert seed_sequence(123, k).generate_state(4).tolist() == \
            child.generate_state(4).tolist()


def test_controller_seeds():
    seeds = [controller_seed(9, i) for i in range(50)]
    assert seeds == [controller_seed(9, i) for i in range(50)]
    assert len(set(seeds)) == 50
    assert all(isinstance(s, int) and 0 <= s < 2 ** CONTROLLER_SEED_BITS for s in seeds)
    assert controller_seed(10, 0) != controller_seed(9, 0)
    # Fits a ROS int64 parameter.
    assert max(seeds) <= 2 ** 63 - 1


@pytest.mark.parametrize('bad', [-1, 1.5, '3', True, None])
def test_bad_seeds_are_refused(bad):
    with pytest.raises(ValueError):
        placement_rng(bad)
    with pytest.raises(ValueError):
        controller_seed(0, bad)
