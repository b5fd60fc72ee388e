"""Cost per control step of the simulated world: physics, camera and proximity, separately.

Why: the headless runner and the lock-stepped sim node spend their time here; a regression in
any of the three parts shows up in this table. Robots drive with random wheel speeds (changed
every 20 steps) so that contacts happen; for more than 10 robots r_init grows so that the start
density equals that of 10 robots within 0.5 m. The default clock is this thread's CPU time, which
other processes on a busy machine do not inflate; --clock wall measures elapsed time.

Usage: python bench/bench_sim_step.py [--robots 10 50 100] [--steps 200] [--repeat 5]
                                      [--clock cpu|wall]
"""

import argparse
from dataclasses import replace
import math
from pathlib import Path
import sys
import time

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'src'))

from sbot_core.world import camera, proximity  # noqa: E402
from sbot_core.world.params import WorldParams  # noqa: E402
from sbot_core.controller.readings import WheelCommand  # noqa: E402
from sbot_core.world.world import World  # noqa: E402


def scaled_params(robot_count: int) -> WorldParams:
    """Default parameters, r_init grown to keep the start density of 10 robots in 0.5 m."""
    params = WorldParams()
    r_min = params.r_nest + params.r_sbot
    area_per_robot = (params.r_init ** 2 - r_min ** 2) / 10
    r_init = math.sqrt(max(robot_count, 10) * area_per_robot + r_min ** 2)
    return replace(params, r_init=r_init)


CLOCKS = {'cpu': time.thread_time_ns, 'wall': time.perf_counter_ns}


def bench(robot_count: int, steps: int, seed: int,
          clock=time.thread_time_ns) -> dict[str, float]:
    """Mean cost [us] per control step of each part over `steps` steps."""
    params = scaled_params(robot_count)
    rng = np.random.default_rng(seed)
    noise_rng = np.random.default_rng(seed + 1)
    totals = dict.fromkeys(('physics', 'camera', 'proximity', 'sense()'), 0)
    with World(params, robot_count, seed, prey_distance=2.25) as world:
        static_xyr, static_colours = world.static_xyr, world.static_colours
        for step in range(steps):
            if step % 20 == 0:
                wheels = rng.uniform(-params.v_max, params.v_max, size=(robot_count, 2))
                world.set_all([WheelCommand(left, right) for left, right in wheels])
            poses, colours = world.poses(), world.colours

            t0 = clock()
            ranges, seen = camera.cast_all(poses, colours, r_sbot=params.r_sbot,
                                           static_xyr=static_xyr, static_colours=static_colours,
                                           d_camera=params.d_camera,
                                           n_bearings=params.camera_bearings)
            t1 = clock()
            exact = proximity.activations_from_ranges(ranges, r_sbot=params.r_sbot,
                                                      model=params.proximity)
            t2 = clock()
            camera.add_noise(ranges, seen, params.camera_noise, noise_rng, params.d_camera)
            ranges.astype(np.float32)
            t3 = clock()
            proximity.add_noise(exact, params.proximity, noise_rng)
            t4 = clock()
            world.sense()
            t5 = clock()
            world.step()
            t6 = clock()
            totals['camera'] += (t1 - t0) + (t3 - t2)
            totals['proximity'] += (t2 - t1) + (t4 - t3)
            totals['sense()'] += t5 - t4
            totals['physics'] += t6 - t5
    return {name: total / steps / 1e3 for name, total in totals.items()}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--robots', type=int, nargs='+', default=[10, 50, 100])
    parser.add_argument('--steps', type=int, default=200, help='control steps per run')
    parser.add_argument('--repeat', type=int, default=5,
                        help='runs per robot count; the best (least disturbed) run is shown')
    parser.add_argument('--seed', type=int, default=1)
    parser.add_argument('--clock', choices=sorted(CLOCKS), default='cpu',
                        help='cpu: this thread\'s CPU time (default); wall: elapsed time')
    args = parser.parse_args(argv)

    print(f'mean cost per control step [us] ({args.clock} time, best of {args.repeat} runs of '
          f'{args.steps} steps)')
    print('physics: World.step(); camera: exact scan + noise; proximity: from the exact rays + '
          'noise;\nsense(): World.sense() as the sim calls it (camera + proximity + readings)')
    header = f'{"robots":>6} {"physics":>9} {"camera":>9} {"proximity":>9} {"sense()":>9} ' \
             f'{"step+sense":>10}'
    print(header)
    print('-' * len(header))
    for robot_count in args.robots:
        runs = [bench(robot_count, args.steps, args.seed + k, CLOCKS[args.clock])
                for k in range(args.repeat)]
        best = min(runs, key=lambda r: r['physics'] + r['sense()'])
        print(f'{robot_count:>6} {best["physics"]:>9.1f} {best["camera"]:>9.1f} '
              f'{best["proximity"]:>9.1f} {best["sense()"]:>9.1f} '
              f'{best["physics"] + best["sense()"]:>10.1f}')


if __name__ == '__main__':
    main()
