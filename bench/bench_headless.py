"""Headless trial speed and memory (docs/performance.md#headless-trials, targets 1, 5, 6).

For 10, 50 and 100 robots (moving strategy, prey at 2.70 m, seed 1, no early stop) it runs the
full trial through the real `run_headless`, each run in a fresh subprocess, and prints wall
time, CPU time, x real time, steps/s and the peak resident memory of that subprocess. Every
timed run's score is compared with the value stored below (EXPECTED), so a fast wrong answer
fails. A second, in-process run of the same `run_headless` (as long, unless --split-steps) with
timing wrappers around the world's and controllers' functions gives the split of a step's cost:
physics, camera, proximity, controllers, bookkeeping (readings, scoring, the loop with LEDs and
wheels); its score is checked too.

More than 10 robots do not fit the default start area (r_init 0.5 m); as in bench_sim_step.py,
r_init grows so that the start density equals that of 10 robots within 0.5 m.

The machine is shared: CPU time (time.process_time of the trial's process) is the figure other
processes disturb least; wall time is printed too, and the targets are checked against both.

Usage: python bench/bench_headless.py [--robots 10 50 100] [--steps 10000] [--repeat 3]
                                      [--repeat-large 1] [--split-steps STEPS]
                                      [--print-expected]
The default (every figure, all runs full 1000 s trials) takes about 5 minutes here.
"""

import argparse
from dataclasses import replace
import hashlib
import json
import math
from pathlib import Path
import subprocess
import sys
import time

import numpy as np

SRC = Path(__file__).resolve().parents[1] / 'src'
sys.path.insert(0, str(SRC))

from sbot_core.experiments import headless  # noqa: E402
from sbot_core.world import camera, proximity  # noqa: E402
from sbot_core.controller.controller import Controller  # noqa: E402
from sbot_core.world.params import WorldParams  # noqa: E402
from sbot_core.experiments.trial_spec import TrialSpec  # noqa: E402
from sbot_core.world.world import World  # noqa: E402

SEED = 1
PREY_DISTANCE = 2.70     # [m]
T_CONTROL = 0.1          # [s]
TARGET_10_WALL = 5.0     # [s] 10 robots, 10,000 steps (target 1)
TARGET_100_RTF = 20.0    # [x real time] 100 robots (target 1)
TARGET_RSS_MIB = 300.0   # [MiB] a headless trial (target 5)

#: run_headless scores (TrialScore.to_json_dict() and a digest of the per-step series) for
#: (robots, steps) with the spec above. Update them only when the simulation model changes on
#: purpose (print new ones with --print-expected), never to make a benchmark pass. Last
#: changed when condition 10 came to apply to members that see the prey: the 50- and 100-robot
#: trials, which run on after their success, end otherwise (the same completion times).
EXPECTED = {
    '10x10000': {
        'success': True,
        'completion_time': 168.5,
        'chains': 1,
        'max_distance': 4.263729930428219,
        'seed': 1,
        'strategy': 'moving',
        'has_prey': True,
        'robots': 10,
        't_exp': 1000.0,
        'steps': 10001,
        'series_sha256': '22b507be4171b3cac257ad5c922dee55b75c78585c6ddf9a698bdcefd0bbf945',
    },
    '50x10000': {
        'success': True,
        'completion_time': 121.30000000000001,
        'chains': 1,
        'max_distance': 1.4660779015899181,
        'seed': 1,
        'strategy': 'moving',
        'has_prey': True,
        'robots': 50,
        't_exp': 1000.0,
        'steps': 10001,
        'series_sha256': '82c3c3e3c241923614dc2d896245ffc07433b35606e086fb7aff4aab89acc9b7',
    },
    '100x10000': {
        'success': True,
        'completion_time': 336.3,
        'chains': 1,
        'max_distance': 1.0167980113673631,
        'seed': 1,
        'strategy': 'moving',
        'has_prey': True,
        'robots': 100,
        't_exp': 1000.0,
        'steps': 10001,
        'series_sha256': '604e8c6303894ffc167531405eac10a7ed258f7e43ed4da5e7f01d8c5bf165a6',
    },
    '10x100': {
        'success': False,
        'completion_time': 10.0,
        'chains': 2,
        'max_distance': 0.5217135707262689,
        'seed': 1,
        'strategy': 'moving',
        'has_prey': True,
        'robots': 10,
        't_exp': 10.0,
        'steps': 101,
        'series_sha256': '5a5c8a90f964b7ce893b5422f69a70132d6a67baeffac4aa493dd3f938f6d56f',
    },
    '50x100': {
        'success': False,
        'completion_time': 10.0,
        'chains': 2,
        'max_distance': 0.94590834281326,
        'seed': 1,
        'strategy': 'moving',
        'has_prey': True,
        'robots': 50,
        't_exp': 10.0,
        'steps': 101,
        'series_sha256': '3d8782abd4a45c624da3297e39bd3dd996b0a218fefa5786535e5fc58f590bc0',
    },
    '100x100': {
        'success': False,
        'completion_time': 10.0,
        'chains': 2,
        'max_distance': 0.8627298294542283,
        'seed': 1,
        'strategy': 'moving',
        'has_prey': True,
        'robots': 100,
        't_exp': 10.0,
        'steps': 101,
        'series_sha256': 'd725cfe8fbc7333e3f0cbb341e9762dffcaad1df8e54109fc8a24d92954bbd6d',
    },
}


def spec_for(robots: int, steps: int) -> TrialSpec:
    return TrialSpec(strategy='moving', robots=robots, prey_distance=PREY_DISTANCE, seed=SEED,
                     duration=steps * T_CONTROL)


def world_params_for(spec: TrialSpec) -> WorldParams | None:
    """The spec's world, with r_init grown beyond 10 robots (same start density)."""
    if spec.robots <= 10:
        return None
    params = spec.world_params()
    r_min = params.r_nest + params.r_sbot
    area_per_robot = (params.r_init ** 2 - r_min ** 2) / 10
    return replace(params, r_init=math.sqrt(spec.robots * area_per_robot + r_min ** 2))


def score_summary(score) -> dict:
    """What a run is checked on: the trial result and a digest of its per-step series."""
    digest = hashlib.sha256()
    for series in (score.time, score.chains_series, score.max_distance_series,
                   score.prey_reached_series):
        digest.update(np.ascontiguousarray(series).tobytes())
    return dict(score.to_json_dict(), series_sha256=digest.hexdigest())


UNCHECKED = 'UNCHECKED (no stored score for this length)'


def check(robots: int, steps: int, summary: dict) -> str:
    expected = EXPECTED.get(f'{robots}x{steps}')
    if expected is None:
        return UNCHECKED
    if summary == expected:
        return 'score OK'
    diff = {k: (summary.get(k), v) for k, v in expected.items() if summary.get(k) != v}
    return f'SCORE MISMATCH (got, expected): {diff}'


# --- timed runs, one subprocess each -------------------------------------------------------

def _child(robots: int, steps: int) -> None:
    """Run one trial and print its figures as JSON (the subprocess side of timed_run)."""
    import resource
    spec = spec_for(robots, steps)
    world_params = world_params_for(spec)
    wall, cpu = time.perf_counter(), time.process_time()
    result = headless.run_headless(spec, world_params=world_params)
    cpu, wall = time.process_time() - cpu, time.perf_counter() - wall
    rss_kib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss   # Linux: KiB
    print(json.dumps(dict(wall=wall, cpu=cpu, rss_mib=rss_kib / 1024,
                          summary=score_summary(result.score))))


def timed_run(robots: int, steps: int) -> dict:
    out = subprocess.run([sys.executable, __file__, '--child', str(robots), str(steps)],
                         capture_output=True, text=True, check=False)
    if out.returncode:
        raise RuntimeError(f'benchmark subprocess failed:\n{out.stderr}')
    return json.loads(out.stdout.strip().splitlines()[-1])


# --- the split of a step's cost ------------------------------------------------------------

class Split:
    """Wraps functions with CPU-time accumulators (thread time) for one instrumented run."""

    def __init__(self) -> None:
        self.totals: dict[str, int] = {}
        self._undo: list = []

    def wrap(self, owner, name: str, part: str) -> None:
        original = getattr(owner, name)
        totals = self.totals
        totals.setdefault(part, 0)
        clock = time.thread_time_ns

        def timed(*args, **kwargs):
            t0 = clock()
            try:
                return original(*args, **kwargs)
            finally:
                totals[part] += clock() - t0

        setattr(owner, name, timed)
        self._undo.append((owner, name, original))

    def restore(self) -> None:
        for owner, name, original in reversed(self._undo):
            setattr(owner, name, original)
        self._undo.clear()


def split_run(robots: int, steps: int) -> tuple[dict, float, dict]:
    """Per-step CPU cost [us] of each part, from one instrumented run_headless."""
    split = Split()
    split.wrap(World, 'step', 'physics')
    split.wrap(World, 'sense', 'sense')
    split.wrap(camera, 'cast_all', 'camera')
    split.wrap(camera, 'add_noise', 'camera')
    split.wrap(proximity, 'activations_from_ranges', 'proximity')
    split.wrap(proximity, 'add_noise', 'proximity')
    split.wrap(Controller, 'step', 'controllers')
    split.wrap(headless, 'score_trial', 'scoring')
    split.wrap(headless, 'score_step', 'scoring')
    split.wrap(headless, 'prey_in_reach', 'scoring')
    spec = spec_for(robots, steps)
    try:
        t0 = time.thread_time_ns()
        result = headless.run_headless(spec, world_params=world_params_for(spec))
        total = time.thread_time_ns() - t0
    finally:
        split.restore()
    t = split.totals
    parts = {
        'physics': t['physics'],
        'camera': t['camera'],
        'proximity': t['proximity'],
        'controllers': t['controllers'],
        'bookkeeping': total - t['physics'] - t['sense'] - t['controllers'],
        '  readings': t['sense'] - t['camera'] - t['proximity'],
        '  scoring': t['scoring'],
    }
    parts['  set-up, loop, LEDs, wheels'] = parts['bookkeeping'] - parts['  scoring']
    parts['bookkeeping'] += parts['  readings']
    per_step = {name: ns / steps / 1e3 for name, ns in parts.items()}
    return per_step, total / steps / 1e3, score_summary(result.score)


# --- report --------------------------------------------------------------------------------

def verdict(ok: bool) -> str:
    return 'PASS' if ok else 'FAIL'


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--robots', type=int, nargs='+', default=[10, 50, 100])
    parser.add_argument('--steps', type=int, default=10_000,
                        help='control steps of each timed trial (10,000 = 1000 s)')
    parser.add_argument('--repeat', type=int, default=3,
                        help='timed runs of up to 10 robots; the fastest is reported')
    parser.add_argument('--repeat-large', type=int, default=1,
                        help='timed runs of more than 10 robots')
    parser.add_argument('--split-steps', type=int, default=None,
                        help='steps of the instrumented run that gives the split (default: '
                             '--steps; 0: no split)')
    parser.add_argument('--print-expected', action='store_true',
                        help='print the EXPECTED entries of these runs (after a deliberate '
                             'model change)')
    parser.add_argument('--child', type=int, nargs=2, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.split_steps is None:
        args.split_steps = args.steps
    if args.child:
        _child(*args.child)
        return 0

    failures = unchecked = 0
    new_expected = {}
    sim_time = args.steps * T_CONTROL
    print(f'headless trial: moving strategy, prey {PREY_DISTANCE} m, seed {SEED}, '
          f'{args.steps} steps ({sim_time:g} s simulated), no early stop; best of '
          f'{args.repeat} runs (more than 10 robots: {args.repeat_large}), each in its own '
          f'process')
    header = (f'{"robots":>6} {"wall [s]":>9} {"cpu [s]":>8} {"x real":>7} {"steps/s":>8} '
              f'{"ms/step":>8} {"peak RSS":>9}  check')
    print(header)
    print('-' * len(header))
    results = {}
    for robots in args.robots:
        repeat = args.repeat if robots <= 10 else args.repeat_large
        runs = [timed_run(robots, args.steps) for _ in range(max(1, repeat))]
        best = min(runs, key=lambda r: r['cpu'])
        best_wall = min(r['wall'] for r in runs)
        rss = max(r['rss_mib'] for r in runs)
        checks = {check(robots, args.steps, r['summary']) for r in runs}
        failures += sum(c not in ('score OK', UNCHECKED) for c in checks)
        unchecked += UNCHECKED in checks
        new_expected[f'{robots}x{args.steps}'] = runs[0]['summary']
        results[robots] = dict(cpu=best['cpu'], wall=best_wall, rss=rss)
        print(f'{robots:>6} {best_wall:>9.2f} {best["cpu"]:>8.2f} '
              f'{sim_time / best["cpu"]:>7.0f} {args.steps / best["cpu"]:>8.0f} '
              f'{best["cpu"] / args.steps * 1e3:>8.3f} {rss:>5.0f} MiB  {"; ".join(checks)}')
    print('(x real, steps/s and ms/step from CPU time; wall time is the best of the runs)')

    if args.split_steps:
        print(f'\nsplit of a step [us of CPU time per step], instrumented run_headless of '
              f'{args.split_steps} steps (timing wrappers add about 1 us per wrapped call)')
        names = None
        rows = []
        for robots in args.robots:
            per_step, total, summary = split_run(robots, args.split_steps)
            result = check(robots, args.split_steps, summary)
            failures += result not in ('score OK', UNCHECKED)
            unchecked += result == UNCHECKED
            new_expected[f'{robots}x{args.split_steps}'] = summary
            names = list(per_step)
            rows.append((robots, per_step, total, result))
        print(f'{"part":<30}' + ''.join(f'{f"{r} robots":>17}' for r, *_ in rows))
        for name in names:
            print(f'{name:<30}' + ''.join(
                f'{p[name]:>9.1f} {100 * p[name] / total:>5.1f} %' for _, p, total, _ in rows))
        print(f'{"total":<30}'
              + ''.join(f'{total:>9.1f} {100:>5.0f} %' for _, _, total, _ in rows))
        print(f'{"controllers per robot":<30}' + ''.join(
            f'{p["controllers"] / r:>9.1f}        ' for r, p, _, _ in rows))
        for robots, _, _, result in rows:
            print(f'{robots} robots, {args.split_steps} steps: {result}')

    print('\ntargets (the verdict on wall time, as the targets are stated; CPU time, which other '
          'processes disturb less, in brackets)')
    verdicts = []

    def report(text: str, ok: bool, cpu_ok: bool | None = None) -> None:
        verdicts.append(ok)
        extra = '' if cpu_ok is None else f' [CPU: {verdict(cpu_ok)}]'
        print(f'  {text}: {verdict(ok)}{extra}')

    if 10 in results and args.steps == 10_000:
        r = results[10]
        report(f'10 robots, 1000 s in <= {TARGET_10_WALL:g} s: wall {r["wall"]:.2f} s, CPU '
               f'{r["cpu"]:.2f} s', r['wall'] <= TARGET_10_WALL, r['cpu'] <= TARGET_10_WALL)
    if 100 in results:
        r = results[100]
        report(f'100 robots >= {TARGET_100_RTF:g}x real time: wall {sim_time / r["wall"]:.1f}x, '
               f'CPU {sim_time / r["cpu"]:.1f}x', sim_time / r['wall'] >= TARGET_100_RTF,
               sim_time / r['cpu'] >= TARGET_100_RTF)
    if 10 in results:
        report(f'headless trial (10 robots) <= {TARGET_RSS_MIB:g} MiB resident: '
               f'{results[10]["rss"]:.0f} MiB', results[10]['rss'] <= TARGET_RSS_MIB)
    report('every timed run produced its stored score'
           + (f' ({unchecked} with no stored score to check)' if unchecked else ''),
           failures == 0)
    if args.print_expected:
        print('\nEXPECTED = ' + json.dumps(new_expected, indent=4))
    return 0 if all(verdicts) else 1


if __name__ == '__main__':
    sys.exit(main())
