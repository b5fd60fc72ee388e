"""`experiment inspect BAG`: what a trial did, from its bag.

    experiment inspect bags/t7                      # the timeline summary
    experiment inspect bags/t7 --events             # and every transition, with its condition
    experiment inspect bags/t7 --picture t7.png     # and a picture of the timeline
    experiment inspect bags/t7 --json

It reads /sim/swarm_state and, when recorded (the default), every robot's /status: per robot
its state and LED colour over time and the condition of each transition (ControllerStatus
.condition); per step the chain graph, its fragments (lit members no path joins to the nest),
branches and loops (sbot_core.inspection). A bag without /status still gives the fragments and
the joins and releases seen in the LED colours.
"""

import argparse
import json
from pathlib import Path
import sys

import numpy as np

from sbot_core import colours as C
from sbot_core.bags.errors import BagError
from sbot_core.bags.series import read_timeline
from sbot_core.experiments.inspection import EVENT_KINDS, inspect, Inspection, format_report
from sbot_core.controller.states import Condition

#: LED colour of each robot's bar; explorers and lost robots (WHITE) in light grey.
BAR_COLOURS = {C.BLUE: '#2050ff', C.GREEN: '#20a040', C.RED: '#d02020', C.WHITE: '#dddddd'}
STRAY_COLOUR = '#a0522d'           # sienna: a robot out of reach of every chain
#: Markers of the transitions drawn on the bars (the others are not drawn).
MARKERS = {Condition.JOINED: ('^', 'black'), Condition.LEFT: ('v', 'black'),
           Condition.MERGED: ('x', 'black'), Condition.LINK_LOST: ('X', 'magenta'),
           Condition.LOST_CHAIN: ('.', 'orange'), Condition.LOST_ROBOTS: ('o', 'orange'),
           Condition.NEST_SEEN: ('|', 'grey')}


def main(args: argparse.Namespace) -> int:
    try:
        timeline = read_timeline(args.bag)
    except BagError as exc:
        print(f'experiment inspect: {exc}', file=sys.stderr)
        return 2
    result = inspect(timeline)
    if args.json:
        out = {'bag': str(args.bag), **result.summary()}
        if args.events:
            out['events'] = [e.__dict__ for e in result.events]
        out['fragment_list'] = [{'start': f.first_step * timeline.t_control,
                                 'duration': f.duration, 'members': list(f.members),
                                 'largest': f.largest} for f in result.fragments]
        print(json.dumps(out))
    else:
        print(f'{args.bag}: {format_report(result, with_events=args.events, limit=args.limit)}')
    if args.picture:
        draw(result, Path(args.picture), title=str(args.bag))
        if not args.json:
            print(f'picture: {args.picture}')
    return 0


def draw(result: Inspection, path: Path, title: str = '') -> None:
    """Per robot a bar in its LED colour over time, black where it was an orphan and brown
    where it was a stray, with the transitions marked; below, chains, orphans and strays over
    time, and the cuts from the nest."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    t = result.timeline
    times = t.times
    n = t.robot_count
    fig, (bars, counts) = plt.subplots(2, 1, figsize=(11, 2.2 + 0.32 * n + 2.2), sharex=True,
                                       gridspec_kw={'height_ratios': [max(n, 3), 3]})
    dt = t.t_control
    for i in range(n):
        col = t.colours[:, i]
        change = np.flatnonzero(np.diff(col.astype(np.int16))) + 1
        starts = np.concatenate([[0], change])
        ends = np.concatenate([change, [len(col)]])
        for a, b in zip(starts.tolist(), ends.tolist()):
            bars.broken_barh([(times[a], (b - a) * dt)], (i - 0.4, 0.8),
                             facecolors=BAR_COLOURS.get(int(col[a]), 'white'))
        for mask, colour in ((result.structure.orphan, 'black'),
                             (result.structure.stray, STRAY_COLOUR)):
            if mask is not None:
                bars.broken_barh([(times[a], (b - a) * dt) for a, b in _runs(mask[:, i])],
                                 (i - 0.12, 0.24), facecolors=colour)
    if t.conditions is not None:
        for condition, (marker, colour) in MARKERS.items():
            k, robots = np.nonzero(t.conditions == condition)
            if len(k):
                bars.scatter(times[k], robots, marker=marker, color=colour, s=28, zorder=3)
    bars.set_yticks(range(n), t.names)
    bars.set_ylim(-0.7, n - 0.3)
    bars.invert_yaxis()
    legend = [Line2D([], [], color='black', lw=4, label='orphan (cut off from the nest)'),
              Line2D([], [], color=STRAY_COLOUR, lw=4, label='stray (no chain in reach)')]
    if t.conditions is not None:
        legend += [Line2D([], [], ls='', marker=m, color=c, label=EVENT_KINDS[cond])
                   for cond, (m, c) in MARKERS.items()]
    bars.legend(handles=legend, loc='upper left', bbox_to_anchor=(1.0, 1.0), fontsize=8)
    bars.set_title(title)
    counts.step(times, result.structure.chains, where='post', label='chains', color='#2050ff')
    orphans = result.structure.orphan.sum(axis=1)
    counts.step(times, orphans, where='post', label='orphans', color='black')
    if result.structure.stray is not None:
        counts.step(times, result.structure.stray.sum(axis=1), where='post', label='strays',
                    color=STRAY_COLOUR)
    for number, cut in enumerate(result.cuts):
        counts.axvline(cut.step * dt, color='red', lw=0.8, ls=':',
                       label='a cut from the nest' if number == 0 else None)
    counts.fill_between(times, 0, result.structure.loop * max(1, int(orphans.max(initial=1))),
                        step='post', color='magenta', alpha=0.2, label='a loop')
    counts.set_xlabel('time [s]')
    counts.set_ylabel('robots')
    counts.legend(loc='upper left', bbox_to_anchor=(1.0, 1.0), fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(first, end) step index of every run of True in a 1-D mask."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(np.int8), [0]])))
    return list(zip(edges[::2].tolist(), edges[1::2].tolist()))
