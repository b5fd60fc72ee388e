"""Perception of one camera scan (perception.perceive): at most 100 us per scan.

Why: every robot perceives one scan per control step; this was a wall-clock limit inside the
unit tests, where a loaded machine made it flake. Five painted objects, one wrapping through
bearing 0, as a robot near the nest sees them.

    python bench/bench_perception.py [--scans 2000] [--repeat 5]
"""

import argparse
from pathlib import Path
import sys
import timeit

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'src'))

from sbot_core import colours as C  # noqa: E402
from sbot_core.controller.perception import perceive  # noqa: E402
from sbot_core.controller.readings import CameraReading  # noqa: E402

TARGET_S = 100e-6


def scene() -> CameraReading:
    ranges = np.full(360, np.inf, dtype=np.float32)
    cols = np.zeros(360, dtype=np.uint8)
    for start, width, colour, distance in ((350, 20, C.NEST, 0.2), (40, 15, C.BLUE, 0.3),
                                           (100, 10, C.WHITE, 0.25), (200, 8, C.GREEN, 0.45),
                                           (210, 3, C.WHITE, 0.1)):
        idx = np.arange(start, start + width) % 360
        ranges[idx] = distance
        cols[idx] = colour
    return CameraReading(ranges, cols)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--scans', type=int, default=2000)
    parser.add_argument('--repeat', type=int, default=5)
    args = parser.parse_args()
    camera = scene()
    assert len(perceive(camera)) == 5
    per_scan = min(timeit.repeat(lambda: perceive(camera), number=args.scans,
                                 repeat=args.repeat)) / args.scans
    met = per_scan <= TARGET_S
    print(f'perceive: {per_scan * 1e6:.1f} us per scan (target <= {TARGET_S * 1e6:.0f} us): '
          f'{"met" if met else "NOT met"}')
    return 0 if met else 1


if __name__ == '__main__':
    sys.exit(main())
