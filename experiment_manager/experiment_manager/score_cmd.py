"""`experiment score BAG...`: score recorded bags; a bad bag is reported, the rest still scored.

A partial bag (its trial stopped before the end its specification plans, and not at success)
says so: `complete` false, the last recorded step, and no completion time, which would claim a
whole failed trial.
"""

import argparse
import json
import sys

from sbot_core.bags.errors import BagError
from sbot_core.bags.recovery import recover_bag
from sbot_core.bags.series import read_swarm_states
from sbot_core.experiments.bag_scoring import recorded_steps, score_series

COLUMNS = ('bag', 'strategy', 'seed', 'robots', 'success', 'completion_time', 'chains',
           'max_distance', 'steps', 'complete')


def main(args: argparse.Namespace) -> int:
    rows, failed = [], 0
    for bag in args.bags:
        try:
            if args.recover:
                recover_bag(bag)
            series = read_swarm_states(bag)
            score = score_series(series)
            complete, last, planned = recorded_steps(series)
        except BagError as exc:
            failed += 1
            print(f'experiment score: {exc}', file=sys.stderr)
            continue
        row = {'bag': bag, **score.to_json_dict(), 'complete': complete, 'last_step': last}
        if not complete:
            row['completion_time'] = None
            print(f'experiment score: {bag} is partial: recorded up to step {last} of '
                  f'{planned}', file=sys.stderr)
        if args.json:
            print(json.dumps(row), flush=True)
        rows.append(row)
    if not args.json and rows:
        cells = [[_fmt(r.get(c)) for c in COLUMNS] for r in rows]
        widths = [max(len(c), *(len(r[i]) for r in cells)) for i, c in enumerate(COLUMNS)]
        print('  '.join(c.ljust(w) for c, w in zip(COLUMNS, widths)))
        for r in cells:
            print('  '.join(v.ljust(w) for v, w in zip(r, widths)))
    return 2 if failed else 0


def _fmt(value) -> str:
    if isinstance(value, float):
        return f'{value:.3f}'
    return '-' if value is None else str(value)
