"""Start configuration of a trial: robots around the nest, the prey (docs/design.md#world).

The nest is at the origin. Each robot's centre is drawn area-uniformly from the annulus between
the nest's surface (the robot's body must lie outside the nest) and `r_init`; a draw that
overlaps a robot placed before, or the prey, is rejected and redrawn (random sequential
placement). Headings are uniform in [-pi, pi). The prey's direction comes from its own stream,
so changing the robot count never moves the prey.
"""

from dataclasses import dataclass
import math

import numpy as np

from sbot_core.world.params import WorldParams
from sbot_core.seeding import placement_rng, prey_rng

#: Draws in a row allowed for one robot before the placement is declared impossible.
MAX_TRIES_PER_ROBOT = 10_000


class PlacementError(ValueError):
    """The robots cannot be placed without overlap in the given area."""


@dataclass(frozen=True)
class Placement:
    poses: np.ndarray                      # float64 (N, 3): x [m], y [m], yaw [rad]
    prey: tuple[float, float] | None       # prey centre [m], None without prey


def place_prey(rng: np.random.Generator, prey_distance: float, r_nest: float,
               r_prey: float) -> tuple[float, float] | None:
    """Prey centre at `prey_distance` [m] from the nest in a random direction; <= 0: no prey."""
    if not math.isfinite(prey_distance):
        raise ValueError(f'prey_distance must be finite, not {prey_distance}')
    if prey_distance <= 0.0:
        return None
    if prey_distance < r_nest + r_prey:
        raise PlacementError(
            f'prey at {prey_distance} m would overlap the nest (radii {r_nest} + {r_prey} m)')
    angle = rng.uniform(-math.pi, math.pi)
    return (prey_distance * math.cos(angle), prey_distance * math.sin(angle))


def place_robots(rng: np.random.Generator, robot_count: int, r_sbot: float, r_nest: float,
                 r_init: float, prey: tuple[float, float] | None = None, r_prey: float = 0.0,
                 max_tries_per_robot: int = MAX_TRIES_PER_ROBOT) -> np.ndarray:
    """Poses (N, 3) of robots whose centres lie within `r_init` of the nest, without overlap."""
    if robot_count < 0:
        raise ValueError(f'robot_count must be >= 0, not {robot_count}')
    r_min = r_nest + r_sbot   # centre distance at which a robot touches the nest
    if r_init <= r_min:
        raise PlacementError(
            f'r_init = {r_init} m leaves no room outside the nest (needs > {r_min} m)')
    poses = np.zeros((robot_count, 3))
    min_sq = (2.0 * r_sbot) ** 2
    prey_min_sq = (r_sbot + r_prey) ** 2
    r_min_sq, r_max_sq = r_min * r_min, r_init * r_init
    for i in range(robot_count):
        for _ in range(max_tries_per_robot):
            # Area-uniform in the annulus: the squared radius is uniform.
            radius = math.sqrt(rng.uniform(r_min_sq, r_max_sq))
            angle = rng.uniform(-math.pi, math.pi)
            x, y = radius * math.cos(angle), radius * math.sin(angle)
            if i and (((poses[:i, 0] - x) ** 2 + (poses[:i, 1] - y) ** 2) < min_sq).any():
                continue
            if prey is not None and (prey[0] - x) ** 2 + (prey[1] - y) ** 2 < prey_min_sq:
                continue
            poses[i, 0], poses[i, 1] = x, y
            break
        else:
            raise PlacementError(
                f'could not place {robot_count} robots of radius {r_sbot} m without overlap '
                f'within r_init = {r_init} m of the nest: robot {i} found no free spot in '
                f'{max_tries_per_robot} draws; raise r_init or use fewer robots')
    poses[:, 2] = rng.uniform(-math.pi, math.pi, size=robot_count)
    return poses


def initial_placement(params: WorldParams, robot_count: int, seed: int,
                      prey_distance: float) -> Placement:
    """The trial's start configuration, a pure function of (params, robot_count, seed, prey)."""
    prey = place_prey(prey_rng(seed), prey_distance, params.r_nest, params.r_prey)
    poses = place_robots(placement_rng(seed), robot_count, params.r_sbot, params.r_nest,
                         params.r_init, prey, params.r_prey)
    return Placement(poses=poses, prey=prey)
