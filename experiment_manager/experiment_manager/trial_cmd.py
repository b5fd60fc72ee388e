"""`experiment trial`: one trial, through the ROS graph or headless, scored and printed."""

import argparse
from dataclasses import fields
import datetime
import json
import os
from pathlib import Path
import shutil
import sys

from experiment_manager.cli import EXIT_INTRUDERS
from sbot_core.experiments.trial_spec import SpecError, TrialSpec
from sbot_core.world.placement import PlacementError


def spec_from_args(args: argparse.Namespace) -> TrialSpec:
    """--config's specification (or the default one) with the options given on top."""
    spec = TrialSpec.from_yaml(args.config) if args.config else TrialSpec()
    changes = {f.name: getattr(args, f.name) for f in fields(TrialSpec)
               if getattr(args, f.name, None) is not None}
    return spec.with_(**changes) if changes else spec


def check_start(spec: TrialSpec) -> None:
    """PlacementError now, not from a running trial, when the robots do not fit r_init."""
    from sbot_core.world.placement import initial_placement
    initial_placement(spec.world_params(), spec.robots, spec.seed, spec.prey_distance)


def check_bag_path(bag: Path) -> None:
    """SpecError when a bag cannot be written there (its folder is not a folder we can write)."""
    parent = bag.parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir() or not os.access(parent, os.W_OK | os.X_OK):
        raise SpecError(f'--bag {bag}: cannot write there ({parent} is not a writable folder)')


#: What the result says of each intruder (the sim's report has these and the endpoint's gid).
INTRUDER_KEYS = ('node', 'namespace', 'topic', 'reason', 'step', 'gid')


def default_bag(spec: TrialSpec) -> Path:
    stamp = datetime.datetime.now().strftime('%Y%m%d-%H%M%S')
    kind = f'prey{spec.prey_distance:.2f}' if spec.has_prey else 'chains'
    return Path('bags') / f'{spec.strategy}_{kind}_seed{spec.seed}_{stamp}'


class _Progress:
    """A tqdm bar over simulated steps, with the live score in its postfix."""

    def __init__(self, total: int, enabled: bool) -> None:
        self.bar = None
        if enabled:
            from tqdm import tqdm
            self.bar = tqdm(total=total, unit='step', dynamic_ncols=True, file=sys.stderr,
                            mininterval=0.5)

    def __call__(self, step: int, total: int, score) -> None:
        if self.bar is None:
            return
        self.bar.n = min(step, total)
        if step % 50 == 0:
            self.bar.set_postfix(t=f'{step * 0.1:.0f}s', chains=score.chains,
                                 reach=f'{score.max_distance:.2f}m',
                                 prey='found' if score.prey_reached else '-', refresh=False)
        self.bar.update(0)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def print_score(score, spec: TrialSpec, as_json: bool, extra: dict) -> None:
    row = score.to_json_dict()
    row.update(extra)
    row.update({'p_expl_to_chain': spec.p_expl_to_chain,
                'p_chain_to_expl': spec.p_chain_to_expl,
                'prey_distance': spec.prey_distance})
    if as_json:
        print(json.dumps(row), flush=True)
        return
    width = max(len(k) for k in row)
    for key, value in row.items():
        if key == 'intruders':
            value = ', '.join(intruder_text(i) for i in value) or 'none'
        print(f'{key:<{width}}  {value}')


def intruder_text(intruder: dict) -> str:
    """`/ns/node on /topic` of one intruder report."""
    who = f'{intruder.get("namespace", "").rstrip("/")}/{intruder.get("node", "")}'
    return f'{who} on {intruder.get("topic", "")}'


def main(args: argparse.Namespace) -> int:
    try:
        spec = spec_from_args(args)
        check_start(spec)
        if args.bag:
            check_bag_path(Path(args.bag))
    except (SpecError, PlacementError) as exc:
        print(f'experiment trial: {exc}', file=sys.stderr)
        return 2
    progress = _Progress(spec.steps, args.progress)
    try:
        if args.headless:
            return _headless(spec, args, progress)
        return _ros(spec, args, progress)
    finally:
        progress.close()


def _headless(spec: TrialSpec, args, progress) -> int:
    from sbot_core.experiments.headless import run_headless
    bag = Path(args.bag) if args.bag else None
    if bag is not None and not _clear(bag, args.overwrite):
        return 2
    result = run_headless(spec, record=bool(args.picture or bag),
                          on_step=(lambda k, s: progress(k, spec.steps, s))
                          if args.progress else None)
    progress.close()
    extra = {'mode': 'headless', 'wall_time': round(result.wall_time, 3)}
    if bag is not None:
        from sbot_core.experiments.headless_bag import write_trial_bag
        write_trial_bag(result, bag)
        extra['bag'] = str(bag)
    if args.picture:
        from experiment_manager.picture import write_picture
        assert result.record is not None      # recorded for the picture
        steps, poses, colours = result.record.arrays()
        out = bag.with_name(bag.name + '.png') if bag else Path(f'headless_seed{spec.seed}.png')
        write_picture(out, poses[:, :, :2], poses[:, :, 2], colours, result.nest,
                      result.prey, result.score, _title(spec, 'headless'))
        extra['picture'] = str(out)
    print_score(result.score, spec, args.json, extra)
    return 0


def _ros(spec: TrialSpec, args, progress) -> int:
    from experiment_manager.graph import run_ros_trial, TrialFailed
    bag = Path(args.bag) if args.bag else default_bag(spec)
    if not _clear(bag, args.overwrite):
        return 2
    if not args.json:
        print(f'trial: {spec.robots} s-bots, {spec.strategy}, '
              f'prey {spec.prey_distance:.2f} m' if spec.has_prey else
              f'trial: {spec.robots} s-bots, {spec.strategy}, no prey', file=sys.stderr)
        print(f'bag:   {bag}', file=sys.stderr)
    try:
        result = run_ros_trial(spec, bag, progress=progress)
    except TrialFailed as exc:
        progress.close()
        print(f'experiment trial: {exc}', file=sys.stderr)
        return 1
    progress.close()
    extra = {'mode': 'ros', 'bag': str(bag), 'wall_time': round(result.wall_time, 3),
             'steps_seen': result.steps, 'command_faults': result.faults,
             'intruders': [{k: i.get(k) for k in INTRUDER_KEYS} for i in result.intruders]}
    if args.picture:
        from experiment_manager.picture import write_picture
        from sbot_core.bags.series import read_swarm_states
        series = read_swarm_states(bag)
        prey = series.prey[-1] if series.trial_has_prey else None
        out = bag.with_name(bag.name + '.png')
        write_picture(out, series.positions, series.yaws, series.colours, series.nest[-1],
                      prey, result.score, _title(spec, str(bag.name)))
        extra['picture'] = str(out)
    print_score(result.score, spec, args.json, extra)
    if result.intruders:
        # The score is printed (the trial ran), but it is not one to trust as it is: some node
        # other than a robot's controller commanded it.
        for intruder in result.intruders:
            print(f'experiment trial: intruder: {intruder_text(intruder)} '
                  f'({intruder.get("reason")})', file=sys.stderr)
        if not getattr(args, 'allow_intruders', False):
            print(f'experiment trial: {len(result.intruders)} intruder(s) on the robots\' '
                  f'command topics; exit {EXIT_INTRUDERS} (--allow-intruders to go on)',
                  file=sys.stderr)
            return EXIT_INTRUDERS
    return 0


def _clear(bag: Path, overwrite: bool) -> bool:
    """Make room for a new bag (and its picture and logs); False when it exists and may not
    be replaced."""
    if bag.exists():
        if not overwrite:
            print(f'experiment trial: {bag} exists; pass --overwrite or another --bag',
                  file=sys.stderr)
            return False
        shutil.rmtree(bag)
    bag.with_name(bag.name + '.png').unlink(missing_ok=True)
    shutil.rmtree(bag.with_name(bag.name + '_logs'), ignore_errors=True)
    return True


def _title(spec: TrialSpec, what: str) -> str:
    prey = f'prey at {spec.prey_distance:.2f} m' if spec.has_prey else 'no prey'
    return (f'{what}: {spec.robots} s-bots, {spec.strategy}, {prey}, '
            f'P_e→c={spec.p_expl_to_chain}, P_c→e={spec.p_chain_to_expl}, seed {spec.seed}')
