"""Bag scoring speed (docs/performance.md#bag-scoring, target 3): a 10-robot, 1000 s bag
scored in at most 1 s.

    python bench/bench_bag_scoring.py

The bag is made here, as the recorder writes it: every default topic of a 10-robot trial
(/sim/swarm_state, /clock, each robot's led, wheel_speeds and status) for 10,001 steps, the
swarm states from a real headless trial. Scoring it must give that trial's score.
"""

import argparse
from pathlib import Path
import sys
import tempfile
import time

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / 'src'))

from sbot_core.bags.recorder import BagRecorder  # noqa: E402
from sbot_core.experiments.bag_scoring import score_bag  # noqa: E402
from sbot_core.bags.typestore import swarm_typestore  # noqa: E402
from sbot_core.experiments.headless import run_headless  # noqa: E402
from sbot_core.experiments.trial_spec import TrialSpec  # noqa: E402

TARGET_S = 1.0


def write_trial_bag(path: Path, spec: TrialSpec):
    """A bag with the recorder's default topics; returns (headless result, message count)."""
    result = run_headless(spec, record=True)
    steps, poses, colours = result.record.arrays()
    ts = swarm_typestore()
    m = ts.types
    Header = m['std_msgs/msg/Header']
    Time = m['builtin_interfaces/msg/Time']
    Point = m['geometry_msgs/msg/Point']
    names = [f'sbot_{i}' for i in range(spec.robots)]
    topics = {'/sim/swarm_state': 'swarm_interfaces/msg/SwarmState',
              '/clock': 'rosgraph_msgs/msg/Clock'}
    for name in names:
        for suffix, typename in (('led', 'LedColour'), ('wheel_speeds', 'WheelSpeeds'),
                                 ('status', 'ControllerStatus')):
            topics[f'/{name}/{suffix}'] = f'swarm_interfaces/msg/{typename}'
    count = 0
    with BagRecorder(typestore=ts).open(path, topics, metadata=spec.to_dict()) as bag:
        for k, step in enumerate(steps):
            stamp_ns = int(step) * 100_000_000
            stamp = Time(sec=stamp_ns // 10**9, nanosec=stamp_ns % 10**9)
            header = Header(stamp=stamp, frame_id='world')
            robots = [m['swarm_interfaces/msg/RobotState'](
                name=name, x=float(poses[k, i, 0]), y=float(poses[k, i, 1]),
                yaw=float(poses[k, i, 2]), colour=int(colours[k, i]), fault=False)
                for i, name in enumerate(names)]
            prey = result.prey or (0.0, 0.0)
            bag.write('/sim/swarm_state', stamp_ns, m['swarm_interfaces/msg/SwarmState'](
                header=header, step=int(step), robots=robots,
                nest=Point(x=result.nest[0], y=result.nest[1], z=0.0),
                has_prey=result.prey is not None, prey=Point(x=prey[0], y=prey[1], z=0.0)))
            bag.write('/clock', stamp_ns, m['rosgraph_msgs/msg/Clock'](clock=stamp))
            count += 2
            for i, name in enumerate(names):
                bag.write(f'/{name}/led', stamp_ns, m['swarm_interfaces/msg/LedColour'](
                    header=header, step=int(step), colour=int(colours[k, i])))
                bag.write(f'/{name}/wheel_speeds', stamp_ns, m['swarm_interfaces/msg/'
                          'WheelSpeeds'](header=header, step=int(step), left=0.05, right=0.07))
                bag.write(f'/{name}/status', stamp_ns, m['swarm_interfaces/msg/'
                          'ControllerStatus'](header=header, step=int(step), state=0,
                                              colour=int(colours[k, i]), condition=0,
                                              input_ok=True, fault=''))
                count += 3
    return result, count


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--seed', type=int, default=3)
    parser.add_argument('--repeat', type=int, default=5)
    args = parser.parse_args()
    spec = TrialSpec(strategy='moving', robots=10, prey_distance=2.7, seed=args.seed)
    with tempfile.TemporaryDirectory(prefix='bench_bag_') as tmp:
        bag = Path(tmp) / 'trial'
        print('writing a 10-robot, 1000 s bag from a headless trial ...', flush=True)
        result, count = write_trial_bag(bag, spec)
        size = sum(f.stat().st_size for f in bag.iterdir()) / 2**20
        times = []
        for _ in range(args.repeat):
            started = time.perf_counter()
            score = score_bag(bag)
            times.append(time.perf_counter() - started)
    best, median = min(times), sorted(times)[len(times) // 2]
    same = score == result.score
    print(f'bag: {count} messages ({size:.1f} MiB), 10,001 SwarmState')
    print(f'score_bag: best {best:.3f} s, median {median:.3f} s over {args.repeat} runs; '
          f'{10_001 / best:,.0f} SwarmState/s, {count / best:,.0f} bag messages/s')
    print(f'score equals the headless trial: {same}')
    passed = best <= TARGET_S and same
    print(f'   {"PASS" if passed else "FAIL"}  scored in <= {TARGET_S} s, same score')
    return 0 if passed else 1


if __name__ == '__main__':
    sys.exit(main())
