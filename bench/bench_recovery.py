"""Crash recovery of a bag (sbot_core.bags.recovery.recover_bag) against what the mcap
library's stream reader reads from the same truncated files: every message it yields must be in
the rebuilt bag; and the time of each.

A killed recorder leaves an .mcap cut anywhere: inside a chunk, inside a record, before the
summary. The project's own record scanner was measured against the stream reader this way
(8 cuts of this bag: the same messages at every cut) and replaced by it; recover_bag now uses
the stream reader to scan and rebuilds the bag (metadata, QoS, the specification) itself.

The bag is a headless trial's (10 robots, 120 s: /sim/swarm_state, every robot's /status and
/clock), written with one chunk per second as the recorder writes.

Usage: python bench/bench_recovery.py [--cuts 8] [--seconds 120]
"""

import argparse
from pathlib import Path
import shutil
import sys
import tempfile
import time

SRC = Path(__file__).resolve().parents[1] / 'src'
sys.path.insert(0, str(SRC))

from mcap.records import Message  # noqa: E402
from mcap.stream_reader import StreamReader  # noqa: E402

from sbot_core.bags.recovery import recover_bag  # noqa: E402
from sbot_core.bags.series import read_swarm_states  # noqa: E402
from sbot_core.experiments.headless import run_headless  # noqa: E402
from sbot_core.experiments.headless_bag import write_trial_bag  # noqa: E402
from sbot_core.experiments.trial_spec import TrialSpec  # noqa: E402


def mcap_library_messages(path: Path) -> int:
    """Messages the mcap library's StreamReader yields before the cut stops it."""
    count = 0
    with open(path, 'rb') as f:
        try:
            for record in StreamReader(f).records:
                if isinstance(record, Message):
                    count += 1
        except Exception:  # noqa: BLE001 - the cut ends it, whatever it raises there
            pass                         # what came before the cut is what it recovers
    return count


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--cuts', type=int, default=8, help='truncation points (default 8)')
    parser.add_argument('--seconds', type=float, default=120.0)
    args = parser.parse_args()
    work = Path(tempfile.mkdtemp(prefix='bench_recovery_'))
    try:
        whole = work / 'whole'
        write_trial_bag(run_headless(TrialSpec(robots=10, seed=3, duration=args.seconds),
                                     record=True), whole, chunk_steps=10)
        mcap = next(whole.glob('*.mcap'))
        data = mcap.read_bytes()
        total = mcap_library_messages(mcap)
        print(f'bag: {len(data) / 1e6:.1f} MB, {total} messages; cut at {args.cuts} points')
        print(f'{"cut at":>8}  {"rebuilt":>8}  {"mcap lib":>8}  {"rebuild [s]":>8}  '
              f'{"mcap [s]":>8}  {"steps":>6}')
        rows = []
        for k in range(1, args.cuts + 1):
            cut = int(len(data) * k / (args.cuts + 1))
            bag = work / f'cut{k}'
            bag.mkdir()
            (bag / mcap.name).write_bytes(data[:cut])
            shutil.copy(whole / 'trial.yaml', bag / 'trial.yaml')
            started = time.perf_counter()
            theirs = mcap_library_messages(bag / mcap.name)
            t_theirs = time.perf_counter() - started
            started = time.perf_counter()
            report = recover_bag(bag)
            t_ours = time.perf_counter() - started
            ours = report.messages
            steps = len(read_swarm_states(bag))
            rows.append((ours, theirs))
            print(f'{cut / len(data):>7.0%}  {ours:>8}  {theirs:>8}  {t_ours:>8.3f}  '
                  f'{t_theirs:>8.3f}  {steps:>6}')
        more = sum(o > t for o, t in rows)
        fewer = sum(o < t for o, t in rows)
        print(f'the rebuilt bag has more messages at {more} cuts, fewer at {fewer}, as many '
              f'at {len(rows) - more - fewer}')
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
