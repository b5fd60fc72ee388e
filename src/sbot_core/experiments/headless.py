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

from sbot_core.controller.controller import Controller
from sbot_core.world.params import WorldParams
from sbot_core.experiments.scoring import (
    ScoringParams, StepScore, TrialScore, prey_in_reach, score_step, score_trial)
from sbot_core.seeding import controller_seed
from sbot_core.experiments.trial_spec import TrialSpec
from sbot_core.world.world import World


@dataclass
class TrialRecord:
    """Per-step ground truth of a trial (what a bag's /sim/swarm_state holds)."""

    steps: list = field(default_factory=list)
    poses: list = field(default_factory=list)      # (N, 3) x, y [m], yaw [rad] per step
    colours: list = field(default_factory=list)    # (N,) uint8 per step
    states: list = field(default_factory=list)     # (N,) controller State per step answered
    conditions: list = field(default_factory=list)  # (N,) its Condition (states.Condition)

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
    #: The swarm state of every step run (what the score was computed from):
    positions: np.ndarray | None = None     # float64 (T, N, 2) [m]
    colours: np.ndarray | None = None       # uint8 (T, N) LED colours shown


StepCallback = Callable[[int, StepScore], None]


def run_headless(spec: TrialSpec, record: bool = False, on_step: StepCallback | None = None,
                 world_params: WorldParams | None = None) -> HeadlessResult:
    """Run `spec` to its end (or to success with spec.stop_on_success).

    Scoring: the swarm state of every step is kept (positions, colours) and the whole trial is
    scored once at the end by the batch kernel, which gives exactly the per-step scores of a
    live ScoreAccumulator. A step is scored on its own only when `on_step` wants its score, or
    with stop_on_success once a chain-coloured robot is near enough to the prey for it to be
    reached (scoring.prey_in_reach).

    world_params replaces spec.world_params(), e.g. for more robots than the spec's start area
    holds (benchmarks); ROS-graph trials cannot do that, so their equality tests leave it None.
    """
    started = time.perf_counter()
    params = spec.controller_params()
    controllers = [Controller(params, seed=controller_seed(spec.seed, i))
                   for i in range(spec.robots)]
    rec = TrialRecord() if record else None
    scoring = ScoringParams()
    if world_params is None:
        world_params = spec.world_params()
    with World(world_params, robot_count=spec.robots, seed=spec.seed,
               prey_distance=spec.prey_distance) as world:
        nest = tuple(world.nest)
        prey = None if world.prey is None else tuple(world.prey)
        steps = spec.steps          # a property that builds ControllerParams: read it once
        positions = np.empty((steps + 1, spec.robots, 2))
        colours = np.empty((steps + 1, spec.robots), dtype=np.uint8)
        for _ in range(steps + 1):
            k = world.step_index
            poses = world.poses()
            positions[k] = poses[:, :2]
            colours[k] = world.colours
            if rec is not None:
                rec.steps.append(k)
                rec.poses.append(poses)
                rec.colours.append(colours[k].copy())
            prey_reached = False
            if on_step is not None:
                step_score = score_step(positions[k], colours[k], nest, prey, scoring)
                prey_reached = step_score.prey_reached
                on_step(k, step_score)
            elif spec.stop_on_success and prey_in_reach(positions[k], colours[k], prey, scoring):
                prey_reached = score_step(positions[k], colours[k], nest, prey,
                                          scoring).prey_reached
            if k >= steps or (spec.stop_on_success and prey_reached):
                break
            readings = world.sense()
            outputs = [c.step(camera, proximity)
                       for c, (camera, proximity) in zip(controllers, readings)]
            world.set_leds([out.colour for out in outputs])
            world.set_all([out.command for out in outputs])
            if rec is not None:
                rec.states.append(np.array([int(o.state) for o in outputs], dtype=np.uint8))
                rec.conditions.append(np.array([int(o.condition) for o in outputs],
                                               dtype=np.uint8))
            world.step()
    t_steps = k + 1
    score = score_trial(np.arange(t_steps), positions[:t_steps], colours[:t_steps], nest, prey,
                        params=scoring, t_exp=spec.duration, seed=spec.seed,
                        strategy=spec.strategy)
    return HeadlessResult(spec, score, rec, time.perf_counter() - started, nest, prey,
                          positions[:t_steps], colours[:t_steps])


def timeline(result: HeadlessResult):
    """The recorded trial (run_headless(record=True)) as an inspection.Timeline."""
    from sbot_core.experiments.inspection import timeline_from_arrays
    rec = result.record
    if rec is None:
        raise ValueError('the trial was run without record=True')
    return timeline_from_arrays(rec.steps, rec.poses, rec.colours, states=rec.states,
                                conditions=rec.conditions, nest=result.nest,
                                t_control=result.spec.controller_params().t_control,
                                spec=result.spec.to_dict(), prey=result.prey)
