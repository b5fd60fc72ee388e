"""How far a lone moving chain sweeps around the nest before it folds.

The moving strategy's tail circles its predecessor (move perpendicular, eq. 3.10, at g_mp = 0.7
of v_max) whenever it sees no explorer, and the rest of the chain follows only through adjust
angle (eq. 3.6), whose pull grows with the bend at a member. A straight chain of n members is
placed by hand (scenario.chain), with no explorer and no probabilistic event, and run: the
measure is how long every member stays joined to the nest (the scorer's chain graph) and how
far the chain turned meanwhile. docs/results.md ("a moving chain folds") reads these figures.
"""

from dataclasses import dataclass, replace
import math

import numpy as np

from sbot_core.controller.params import ControllerParams
from sbot_core.experiments.inspection import chain_structure
from sbot_core.experiments.scenario import chain, Scene
from sbot_core.world.params import CameraNoise, ProximityModel, WorldParams


@dataclass(frozen=True)
class LoneChainSweep:
    """One lone moving chain's run."""

    members: int
    g_mp_moving: float
    seconds: float            # [s] simulated time run
    intact: float             # [s] until the first step with a member cut off from the nest
    base_turn: float          # [deg] clockwise turn of the first member about the nest (intact)
    tail_turn: float          # [deg] the same for the tail
    max_bend: float           # [deg] largest bend at a member while intact (0: straight)

    @property
    def stayed_intact(self) -> bool:
        return self.intact >= self.seconds


def _bends(points: np.ndarray) -> np.ndarray:
    """[rad] (T, n - 1) the turn of the chain's polyline at each member but the tail; points
    (T, n + 1, 2) start with the nest."""
    a = points[:, 1:-1] - points[:, :-2]
    b = points[:, 2:] - points[:, 1:-1]
    cross = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    dot = (a * b).sum(axis=-1)
    return np.arctan2(cross, dot)


def lone_chain_sweep(members: int, seconds: float = 300.0, g_mp_moving: float | None = None,
                     seed: int = 1, noise: bool = True,
                     axle_length: float | None = None) -> LoneChainSweep:
    """Run a straight moving chain of `members` along +x for `seconds` [s]. `g_mp_moving` other
    than the source's 0.7 is for diagnosis only (what the tail's speed does), never a trial's;
    so are `noise=False` (exact camera and proximity readings) and another `axle_length` [m]
    (how fast a robot turns)."""
    params = ControllerParams(strategy='moving', p_expl_to_chain=0.0, p_chain_to_expl=0.0)
    if g_mp_moving is not None:
        params = replace(params, g_mp_moving=g_mp_moving)
    world = WorldParams()
    if axle_length is not None:
        world = replace(world, axle_length=axle_length)
    if not noise:
        world = replace(world, camera_noise=CameraNoise(0.0, 0.0),
                        proximity=replace(ProximityModel(), noise_sigma=0.0))
    timeline = Scene(chain(members, world=world), params, world=world, seed=seed).run(seconds)
    joined = chain_structure(timeline).in_chain.sum(axis=1) == members
    intact_steps = len(joined) if joined.all() else int(np.argmin(joined))
    positions = timeline.positions[:max(intact_steps, 1)]
    nest = np.asarray(timeline.nest, dtype=np.float64)

    def turn(robot: int) -> float:
        rel = positions[:, robot] - nest
        angle = np.unwrap(np.arctan2(rel[:, 1], rel[:, 0]))
        return -math.degrees(float(angle[-1] - angle[0]))   # clockwise positive

    points = np.concatenate([np.broadcast_to(nest, (len(positions), 1, 2)), positions], axis=1)
    bends = _bends(points) if members > 1 else np.zeros((len(positions), 1))
    return LoneChainSweep(members, params.g_mp_moving, seconds,
                          min(intact_steps * params.t_control, seconds), turn(0),
                          turn(members - 1), math.degrees(float(np.abs(bends).max())))
