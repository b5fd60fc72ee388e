"""One trial in one process, no ROS: the core world stepping the core controllers.

The loop is exactly the lock-stepped ROS graph's (sbot_sim's sim node and one controller node
per robot), step for step: at step k the swarm state is recorded, every robot senses, every
controller answers, LEDs and wheels are applied, the physics advances by t_control. So the same
TrialSpec gives the same poses at every step and the same score here and through ROS.
"""

from dataclasses import dataclass, field
import time
from typing import Callable

import numpy as np

from sbot_core.controller import Controller
from sbot_core.scoring import ScoreAccumulator, StepScore, TrialScore
from sbot_core.seeding import controller_seed
from sbot_core.trial_spec import TrialSpec
from sbot_core.world import World


@dataclass
class TrialRecord:
    """Per-step ground truth of a trial (what a bag's /sim/swarm_state holds)."""

    steps: list = field(default_factory=list)
    poses: list = field(default_factory=list)      # (N, 3) x, y [m], yaw [rad] per step
    colours: list = field(default_factory=list)    # (N,) uint8 per step
    states: list = field(default_factory=list)     # (N,) controller State per step answered

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return (np.asarray(self.steps, dtype=np.int64), np.asarray(self.poses),
                np.asarray(self.colours, dtype=np.uint8))


@dataclass
class HeadlessResult:
    spec: TrialSpec
    score: TrialScore
    record: TrialRecord | None
    wall_time: float            # [s]
    nest: tuple
    prey: tuple | None


StepCallback = Callable[[int, StepScore], None]


def run_headless(spec: TrialSpec, record: bool = False,
                 on_step: StepCallback | None = None) -> HeadlessResult:
    """Run `spec` to its end (or to success with spec.stop_on_success)."""
    started = time.perf_counter()
    params = spec.controller_params()
    controllers = [Controller(params, seed=controller_seed(spec.seed, i))
                   for i in range(spec.robots)]
    rec = TrialRecord() if record else None
    with World(spec.world_params(), robot_count=spec.robots, seed=spec.seed,
               prey_distance=spec.prey_distance) as world:
        accumulator = ScoreAccumulator(seed=spec.seed, strategy=spec.strategy)
        nest = tuple(world.nest)
        prey = None if world.prey is None else tuple(world.prey)
        for _ in range(spec.steps + 1):
            k = world.step_index
            poses = world.poses()
            colours_now = np.array(world.colours, dtype=np.uint8)
            step_score = accumulator.add(k, poses[:, :2], colours_now, nest, prey)
            if rec is not None:
                rec.steps.append(k)
                rec.poses.append(poses.copy())
                rec.colours.append(colours_now)
            if on_step is not None:
                on_step(k, step_score)
            if k >= spec.steps or (spec.stop_on_success and step_score.prey_reached):
                break
            readings = world.sense()
            outputs = [c.step(camera, proximity)
                       for c, (camera, proximity) in zip(controllers, readings)]
            for i, out in enumerate(outputs):
                world.set_led(i, out.colour)
                world.set_wheel_speeds(i, out.command)
            if rec is not None:
                rec.states.append(np.array([int(o.state) for o in outputs], dtype=np.uint8))
            world.step()
    score = accumulator.result(t_exp=spec.duration)
    return HeadlessResult(spec, score, rec, time.perf_counter() - started, nest, prey)
