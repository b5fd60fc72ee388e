#!/usr/bin/env python3
"""How long a lone moving chain of n members stays joined to the nest, and how far it turns.

    source scripts/env.sh
    python tools/lone_chain_sweep.py                       # n = 2..8, the source's g_mp = 0.7
    python tools/lone_chain_sweep.py --members 4 5 6 --g-mp 0.7 0.35 --seconds 600
    python tools/lone_chain_sweep.py --no-noise             # exact camera and proximity
    python tools/lone_chain_sweep.py --axle 0.05            # robots that turn twice as fast

A straight chain is placed by hand with no explorer, so its tail moves all the time
(sbot_core/experiments/lone_chain.py). Other --g-mp values than 0.7, --no-noise and --axle
are a diagnosis (what the tail's speed, the sensor noise and the turning rate do), not a
setting of any trial. docs/results.md quotes the table it prints.
"""

import argparse
import sys

from sbot_core.experiments.lone_chain import lone_chain_sweep


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--members', type=int, nargs='+', default=list(range(2, 9)),
                        help='chain lengths to run (default 2..8)')
    parser.add_argument('--g-mp', type=float, nargs='+', default=[0.7],
                        help="the tail's move perpendicular gain (default the source's 0.7)")
    parser.add_argument('--seconds', type=float, default=300.0,
                        help='simulated time per chain [s] (default 300)')
    parser.add_argument('--no-noise', action='store_true',
                        help='exact camera and proximity readings (a diagnosis)')
    parser.add_argument('--axle', type=float, default=None,
                        help='distance between the wheels [m] (a diagnosis; default 0.10)')
    args = parser.parse_args(argv)
    if min(args.members) < 1 or args.seconds <= 0.0:
        parser.error('--members must be at least 1 and --seconds positive')
    print(f'{"g_mp":>5} {"members":>7} {"intact [s]":>10} {"base turn":>10} {"tail turn":>10} '
          f'{"max bend":>9}')
    for g_mp in args.g_mp:
        for n in args.members:
            s = lone_chain_sweep(n, args.seconds, g_mp_moving=g_mp, noise=not args.no_noise,
                                 axle_length=args.axle)
            intact = f'{s.intact:.0f}' + ('+' if s.stayed_intact else '')
            print(f'{g_mp:5.2f} {n:7d} {intact:>10} {s.base_turn:9.0f}° {s.tail_turn:9.0f}° '
                  f'{s.max_bend:8.0f}°', flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
