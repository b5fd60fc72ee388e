"""`experiment <verb>`: trials, scoring, sweeps, plots, replay and animation.

    experiment trial --strategy moving --robots 10 --prey-distance 1.8 --seed 7 --bag bags/t7
    experiment score bags/t7 bags/t8 --json
    experiment inspect bags/t7 --events --picture t7_timeline.png
    experiment sweep experiment_manager/config/sweeps/goal_search_small.yaml
    experiment plot results/goal_search_small.csv
    experiment replay bags/t7 --rate 10
    experiment animate bags/t7 t7.gif
"""

import argparse
import os
import signal
import sys

#: `experiment trial`'s exit status when some node other than a robot's controller published
#: its commands (kept in experiment_manager.trial_cmd too; no import of it here, for speed).
EXIT_INTRUDERS = 3


class Terminated(KeyboardInterrupt):
    """SIGTERM, turned into an exception so every `finally` runs: child processes are stopped
    and bags closed, as on Ctrl-C."""


def _on_sigterm(signum, frame) -> None:
    raise Terminated()


def add_spec_options(parser: argparse.ArgumentParser) -> None:
    """One option per TrialSpec field that has one, with the field's help, unit and bounds
    (sbot_core.fields): the options cannot disagree with the specification."""
    from sbot_core.experiments.trial_spec import TrialSpec
    from sbot_core.fields import field_type, settings
    for f, meta in settings(TrialSpec):
        if meta.option is None:
            continue
        kind = field_type(f)
        text = f'{meta.help}{" " + meta.unit if meta.unit else ""}'
        if kind is bool:
            parser.add_argument(f'--{meta.option}', dest=f.name, action='store_const',
                                const=meta.flag_value, default=None, help=text)
        elif meta.choices:
            parser.add_argument(f'--{meta.option}', dest=f.name, choices=meta.choices,
                                help=text)
        else:
            parser.add_argument(f'--{meta.option}', dest=f.name, type=kind,
                                metavar=f.name.upper(),
                                help=f'{text}, in {meta.bounds_text()} (default {f.default})')


def _add_trial(sub) -> None:
    p = sub.add_parser('trial', help='run one trial (ROS graph by default, or --headless)',
                       description='Run one trial and print its score.')
    p.add_argument('--config', help='YAML trial specification; options below override it')
    add_spec_options(p)
    p.add_argument('--bag', help='bag folder to write (the ROS graph always writes one, by '
                   'default bags/<name>; --headless only with this)')
    p.add_argument('--overwrite', action='store_true', help='replace an existing --bag')
    p.add_argument('--headless', action='store_true',
                   help='no ROS: the same trial in one process')
    p.add_argument('--json', action='store_true', help='print one JSON object')
    p.add_argument('--progress', action='store_true', help='show a progress bar')
    p.add_argument('--picture', action='store_true',
                   help='write a PNG of the final state next to the bag')
    p.add_argument('--allow-intruders', action='store_true',
                   help='exit 0 even when a node other than a robot\'s controller published '
                   'its commands (they are still listed under intruders); otherwise such a '
                   f'trial exits {EXIT_INTRUDERS}')
    p.epilog = (f'exit status: 0 done, 1 the trial failed, 2 bad input, {EXIT_INTRUDERS} '
                'intruders on the robots\' command topics (see --allow-intruders)')
    p.set_defaults(func=lambda a: __import__('experiment_manager.trial_cmd',
                                             fromlist=['main']).main(a))


def _add_score(sub) -> None:
    p = sub.add_parser('score', help='score recorded bags',
                       description='Score bags from their /sim/swarm_state '
                                   '(docs/design.md#scoring).')
    p.add_argument('bags', nargs='+', help='bag folders')
    p.add_argument('--json', action='store_true', help='one JSON object per bag')
    p.add_argument('--recover', action='store_true',
                   help='rebuild bags whose recording was killed (keeps the damaged file)')
    p.set_defaults(func=lambda a: __import__('experiment_manager.score_cmd',
                                             fromlist=['main']).main(a))


def _add_sweep(sub) -> None:
    p = sub.add_parser('sweep', help='run a parameter sweep on Dask',
                       description='Run a grid of trials on a Dask cluster, resumably.')
    p.add_argument('config', help='sweep YAML file')
    p.add_argument('--results', help='results file (CSV), appended to and resumed from; '
                   'default results/<sweep name>.csv (with --ros: <sweep name>_ros.csv, the '
                   'bags in <sweep name>_ros_bags/)')
    p.add_argument('--scheduler', help='address of an existing Dask scheduler (tcp://...)')
    p.add_argument('--workers', type=int, help='local cluster: worker processes (default: '
                   'one per core)')
    p.add_argument('--threads', type=int, default=1, help='local cluster: threads per worker')
    p.add_argument('--memory-limit', default='auto', help="local cluster: per worker, e.g. '2GiB'")
    p.add_argument('--ros', action='store_true', help='ROS-graph trials instead of headless '
                   '(each in its own ROS domain, a bag per trial)')
    p.add_argument('--limit', type=int, help='only the first N trials of the grid (in its '
                   'seed-major order)')
    p.add_argument('--retry-errors', action='store_true',
                   help='run again the trials recorded with status=error')
    p.add_argument('--dry-run', action='store_true',
                   help='print how many trials there are and would run, run none')
    p.add_argument('--no-progress', action='store_true')
    p.set_defaults(func=lambda a: __import__('experiment_manager.sweep_cmd',
                                             fromlist=['main']).main(a))


def _add_plot(sub) -> None:
    p = sub.add_parser('plot', help='heat maps and summary tables from a results file')
    p.add_argument('results', help='results file written by sweep')
    p.add_argument('--out', help='output folder (default: beside the results file)')
    p.set_defaults(func=lambda a: __import__('experiment_manager.plot_cmd',
                                             fromlist=['main']).main(a))


def _add_replay(sub) -> None:
    p = sub.add_parser('replay', help="publish a bag's topics with /clock",
                       description="Publish a bag's messages as recorded, paced by their "
                       'timestamps, with /clock (recorded, or made from the timestamps).')
    p.add_argument('bag')
    p.add_argument('--rate', type=float, default=1.0, help='speed factor (default 1: as '
                   'recorded)')
    p.add_argument('--topics', nargs='*', help='only these topics')
    p.add_argument('--domain-id', type=int, help='ROS domain to publish in (default: '
                   'ROS_DOMAIN_ID)')
    p.add_argument('--delay', type=float, default=1.0,
                   help='seconds to wait before the first message, so subscribers match')
    p.add_argument('--no-clock', action='store_true', help='do not publish /clock')
    p.add_argument('--wait-for-subscribers', action='store_true',
                   help='before the first message, wait until every replayed topic (and '
                   '/clock) has a subscriber; then --delay')
    p.set_defaults(func=lambda a: __import__('experiment_manager.replay_cmd',
                                             fromlist=['main']).main(a))


def _add_animate(sub) -> None:
    p = sub.add_parser('animate', help='a bag to GIF or MP4',
                       description='Animate a trial from its /sim/swarm_state (and the '
                       "robots' /status when recorded). MP4 needs ffmpeg.")
    p.add_argument('bag')
    p.add_argument('out', help='output file, .gif or .mp4')
    p.add_argument('--every', type=int, default=20,
                   help='one frame every N steps (and the last step)')
    p.add_argument('--fps', type=int, default=15)
    p.add_argument('--trail', type=float, default=30.0,
                   help='simulated seconds of track drawn behind each robot (0: none, '
                   '-1: the whole track)')
    p.set_defaults(func=lambda a: __import__('experiment_manager.animate_cmd',
                                             fromlist=['main']).main(a))


def _add_inspect(sub) -> None:
    p = sub.add_parser('inspect', help='what a trial did: transitions, fragments, branches',
                       description="A bag's timeline: every robot's transitions by condition, "
                       'the chain fragments cut off from the nest, branches and loops.')
    p.add_argument('bag')
    p.add_argument('--events', action='store_true', help='list every transition')
    p.add_argument('--limit', type=int, help='at most this many events and fragments listed')
    p.add_argument('--picture', help='write the timeline as a PNG here')
    p.add_argument('--json', action='store_true', help='one JSON object')
    p.set_defaults(func=lambda a: __import__('experiment_manager.inspect_cmd',
                                             fromlist=['main']).main(a))


def _add_check_driver(sub) -> None:
    p = sub.add_parser('check-driver', help="check a running s-bot driver against the "
                       "controller's contract",
                       description="Listen to a robot's camera_scan, proximity and (if a "
                       "controller runs) wheel_speeds, and check rates, sizes, units, angles, "
                       'frames, stamps, step pairing and the answers against the contract.')
    p.add_argument('--namespace', required=True, help="the robot's namespace, e.g. /sbot_3")
    p.add_argument('--duration', type=float, default=5.0, help='seconds to listen (default 5)')
    p.add_argument('--wait', type=float, default=10.0,
                   help="seconds to wait for the driver's first message before the listening "
                   'window opens (default 10)')
    p.add_argument('--json', action='store_true', help='one JSON object')
    p.set_defaults(func=lambda a: __import__('experiment_manager.check_driver_cmd',
                                             fromlist=['main']).main(a))


SWEEPS = 'experiment_manager/config/sweeps'


def _add_results(sub) -> None:
    p = sub.add_parser('results', help='docs/results.md from the reproduction results files')
    p.add_argument('--chain-formation', default='docs/results/chain_formation.csv',
                   help='chain-formation results file (default: %(default)s)')
    p.add_argument('--goal-search', default='docs/results/goal_search.csv',
                   help='goal-search results file (default: %(default)s)')
    p.add_argument('--chain-formation-sweep',
                   default=f'{SWEEPS}/reproduction_chain_formation.yaml')
    p.add_argument('--goal-search-sweep',
                   default=f'{SWEEPS}/reproduction_goal_search.yaml')
    p.add_argument('--template', default='docs/results/template.md')
    p.add_argument('--out', default='docs/results.md')
    p.add_argument('--figures', default='docs/results/figures')
    p.add_argument('--no-figures', action='store_true', help='tables only (no matplotlib)')
    p.add_argument('--check', action='store_true',
                   help='write nothing; exit 1 if the document differs from what the files give')
    p.set_defaults(func=lambda a: __import__('experiment_manager.results_cmd',
                                             fromlist=['main']).main(a))


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog='experiment', description='s-bot chain-formation experiments on ROS 2.',
        epilog=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest='verb', required=True, metavar='VERB')
    for add in (_add_trial, _add_score, _add_inspect, _add_sweep, _add_plot, _add_replay,
                _add_animate, _add_check_driver, _add_results):
        add(sub)
    return parser


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if '--ros-args' in argv:   # `ros2 run ... --ros-args ...`: ROS arguments are not ours
        argv = argv[:argv.index('--ros-args')]
    args = build_parser().parse_args(argv)
    signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        return int(args.func(args) or 0)
    except Terminated:
        print('experiment: terminated', file=sys.stderr)
        return 143
    except KeyboardInterrupt:
        print('experiment: interrupted', file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader left (`experiment inspect BAG --events | head`): what it read was
        # written; stdout goes to /dev/null so that the interpreter's final flush is quiet.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141      # 128 + SIGPIPE, what a shell reports for a killed writer


if __name__ == '__main__':
    sys.exit(main())
