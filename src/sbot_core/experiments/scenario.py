"""Short scenes set up by hand: robots placed where a statement of the source puts them, each
in a given controller state, run headless for a while and returned as an inspection.Timeline.

    scene = Scene(chain(3), ControllerParams(strategy='moving'))
    timeline = scene.run(300.0)

The world is the trials' (world.World: pybullet contacts, analytic camera and proximity with
their noise); only the start differs: poses and states are given instead of drawn.
"""

from dataclasses import dataclass, field
import math
from typing import Sequence

import numpy as np

from sbot_core import colours
from sbot_core.controller.controller import Controller
from sbot_core.controller.transitions import ControllerState
from sbot_core.experiments.inspection import Timeline, timeline_from_arrays
from sbot_core.controller.params import ControllerParams
from sbot_core.world.params import WorldParams
from sbot_core.controller.states import State
from sbot_core.world.world import World


@dataclass(frozen=True)
class Placed:
    """One robot of a scene: its pose and its controller state at the start."""

    x: float                          # [m]
    y: float                          # [m]
    yaw: float = 0.0                  # [rad]
    state: ControllerState = field(default_factory=ControllerState)


def member_state(colour: int, predecessor: int, last: bool) -> ControllerState:
    """A chain-member showing `colour` after a member (or the nest) showing `predecessor`."""
    sub = State.CHAIN_MEMBER_LAST if last else State.CHAIN_MEMBER_NOT_LAST
    return ControllerState(sub, colour, prev_colour=predecessor)


def chain(n: int, angle: float = 0.0, offset: float = 0.0,
          world: WorldParams = WorldParams(), d_chain: float = ControllerParams().d_chain,
          yaw: float | None = None) -> list[Placed]:
    """A straight chain of n members from the nest along `angle` [rad], each at exactly
    d_chain from its predecessor's surface (docs/design.md#geometry), shifted sideways by
    `offset` [m] (to the left of the direction); headings across the chain unless given."""
    ux, uy = math.cos(angle), math.sin(angle)
    vx, vy = -uy, ux                                     # to the left of the chain
    along = math.sqrt(max((world.r_nest + d_chain) ** 2 - offset ** 2, 0.0))
    placed, predecessor = [], colours.NEST
    for i in range(n):
        if i:
            along += d_chain + world.r_sbot     # centre to centre
        own = colours.successor(predecessor)
        placed.append(Placed(along * ux + offset * vx, along * uy + offset * vy,
                             angle + math.pi / 2 if yaw is None else yaw,
                             member_state(own, predecessor, last=i == n - 1)))
        predecessor = own
    return placed


@dataclass
class Scene:
    """Robots placed by hand in a world without prey (or with it, where prey_distance > 0)."""

    robots: Sequence[Placed]
    params: ControllerParams = field(default_factory=ControllerParams)
    world: WorldParams = field(default_factory=WorldParams)
    seed: int = 0                     # sensor noise and every robot's generator
    prey_distance: float = 0.0        # [m], in a direction drawn from the seed

    def run(self, seconds: float) -> Timeline:
        """Step the scene for `seconds` of simulated time; the record of every step."""
        n = len(self.robots)
        steps = int(round(seconds / self.params.t_control))
        controllers = []
        with World(self.world, robot_count=n, seed=self.seed,
                   prey_distance=self.prey_distance) as world:
            for i, robot in enumerate(self.robots):
                world.set_pose(i, robot.x, robot.y, robot.yaw)
                controller = Controller(self.params, seed=1000 * self.seed + i)
                controller.state = robot.state
                controllers.append(controller)
            world.set_leds([c.state.colour for c in controllers])
            poses, cols, states, conditions = [], [], [], []
            for _ in range(steps + 1):
                poses.append(world.poses())
                cols.append(world.colours)
                if len(poses) > steps:
                    break
                outputs = [c.step(camera, proximity)
                           for c, (camera, proximity) in zip(controllers, world.sense())]
                states.append([int(o.state) for o in outputs])
                conditions.append([int(o.condition) for o in outputs])
                world.set_leds([o.colour for o in outputs])
                world.set_all([o.command for o in outputs])
                world.step()
            nest = world.nest
        return timeline_from_arrays(range(steps + 1), np.asarray(poses), np.asarray(cols),
                                    states=states, conditions=conditions, nest=nest,
                                    t_control=self.params.t_control,
                                    spec={'strategy': self.params.strategy})
