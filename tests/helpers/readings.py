"""Constructed sensor readings for tests: paint runs of bearings onto an empty scan."""

import numpy as np

from sbot_core.controller.readings import CameraReading


def painted_scan(*runs: tuple[int, int, int, float], angle_min: float = 0.0) -> CameraReading:
    """A 360-bearing scan; each run (first bearing index, width, colour, range [m]) is painted
    over what is there, wrapping past index 359."""
    ranges = np.full(360, np.inf, dtype=np.float32)
    cols = np.zeros(360, dtype=np.uint8)
    for start, width, colour, distance in runs:
        idx = np.arange(start, start + width) % 360
        ranges[idx] = distance
        cols[idx] = colour
    return CameraReading(ranges, cols, angle_min=angle_min)
